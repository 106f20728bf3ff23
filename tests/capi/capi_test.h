/* Helpers shared by the C hosts of the C ABI tests (plain C99). */
#ifndef SONOVOX_CAPI_TEST_H
#define SONOVOX_CAPI_TEST_H

#include <stdio.h>
#include <stdlib.h>

#include "sonovox/sonovox.h"

static int g_failures = 0;

#define CHECK(cond)                                                          \
  do {                                                                       \
    if (!(cond)) {                                                           \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      ++g_failures;                                                          \
    }                                                                        \
  } while (0)

/* A call that must succeed; on failure prints the status and the last error, and ends the test. */
#define REQUIRE_OK(ctx, call)                                                                      \
  do {                                                                                             \
    svx_status st_ = (call);                                                                       \
    if (st_ != SVX_OK) {                                                                           \
      fprintf(stderr, "%s:%d: %s -> %s: %s\n", __FILE__, __LINE__, #call, svx_status_string(st_), \
              svx_last_error(ctx));                                                                \
      exit(1);                                                                                     \
    }                                                                                              \
  } while (0)

/* The liver view of scripts/demo: convex probe on the right upper quadrant, snapped to the skin. */
static void liver_view(svx_probe_desc* probe, svx_placement* at) {
  probe->struct_size = sizeof *probe;
  svx_probe_preset(SVX_PROBE_CONVEX, probe);
  probe->depth_mm = 180.0;
  probe->seed = 7;
  svx_placement_init(at);
  at->flags = SVX_PLACEMENT_SNAP_TO_SKIN;
  at->position_mm[0] = 250.0; at->position_mm[1] = -70.0; at->position_mm[2] = 1150.0;
  at->beam[0] = -1.0; at->beam[1] = 0.0; at->beam[2] = 0.0;
  at->lateral[0] = 0.0; at->lateral[1] = 0.0; at->lateral[2] = 1.0;
}

#endif
