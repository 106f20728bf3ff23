/* Compiled by ctest with -std=c99 -pedantic -Werror (and as C++): the public header stands alone. */
#include "sonovox/sonovox.h"

int svx_header_check(void);
int svx_header_check(void) {
  svx_probe_desc probe;
  probe.struct_size = (uint32_t)sizeof probe;
  return (int)SVX_VERSION_MAJOR(SVX_HEADER_VERSION) + (int)probe.struct_size + (int)SVX_OK;
}
