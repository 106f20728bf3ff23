// Tissue labels from the NanoVDB grid (engine/volume/nano_grid.h: an Int16 NanoVDB grid, since NanoVDB 10
// has no uint8 grid), read through PNanoVDB. Two ways to reach the grid's words:
//  - a storage-buffer binding (grids up to maxStorageBufferRange, 128 MiB on lavapipe). The includer declares,
//    before including this file:
//      layout(std430, binding = N) readonly buffer NanoGrid { uint pnanovdb_buf_data[]; };
//  - a buffer device address, for any size (the 1 mm AustinMan grid is ~200 MB): define SVX_NANO_BDA before
//    including, and set `svx_nano_words = SvxNanoWords(address_uvec2);` before the first lookup.
#ifndef SONOVOX_NANO_LABELS_GLSL
#define SONOVOX_NANO_LABELS_GLSL

#define PNANOVDB_GLSL
#ifdef SVX_NANO_BDA
#extension GL_EXT_buffer_reference : require
#extension GL_EXT_buffer_reference_uvec2 : require
layout(buffer_reference, std430, buffer_reference_align = 4) readonly buffer SvxNanoWords { uint w[]; };
SvxNanoWords svx_nano_words;
// PNanoVDB's buffer interface, on the device address (PNanoVDB's GLSL default reads pnanovdb_buf_data[]).
#define PNANOVDB_BUF_CUSTOM
struct pnanovdb_buf_t {
  uint unused;
};
uint pnanovdb_buf_read_uint32(pnanovdb_buf_t buf, uint byte_offset) { return svx_nano_words.w[byte_offset >> 2u]; }
uvec2 pnanovdb_buf_read_uint64(pnanovdb_buf_t buf, uint byte_offset) {
  return uvec2(pnanovdb_buf_read_uint32(buf, byte_offset), pnanovdb_buf_read_uint32(buf, byte_offset + 4u));
}
#define pnanovdb_grid_type_t uint
#define PNANOVDB_GRID_TYPE_GET(grid_typeIn, nameIn) pnanovdb_grid_type_constants[grid_typeIn].nameIn
#endif
#include "nanovdb/PNanoVDB.h"

// A read accessor on the grid at byte 0 of the buffer; keep one per invocation and reuse it for nearby
// lookups (it caches the leaf and internal nodes last visited).
pnanovdb_readaccessor_t svx_labels_accessor() {
  pnanovdb_buf_t buf;
  pnanovdb_grid_handle_t grid;
  grid.address.byte_offset = 0u;
  pnanovdb_tree_handle_t tree = pnanovdb_grid_get_tree(buf, grid);
  pnanovdb_root_handle_t root = pnanovdb_tree_get_root(buf, tree);
  pnanovdb_readaccessor_t acc;
  pnanovdb_readaccessor_init(acc, root);
  return acc;
}

// The label at integer index coordinates (0 = background, external air).
uint svx_label_at(inout pnanovdb_readaccessor_t acc, ivec3 ijk) {
  pnanovdb_buf_t buf;
  pnanovdb_address_t addr = pnanovdb_readaccessor_get_value_address(PNANOVDB_GRID_TYPE_INT16, buf, acc, ijk);
  uint word = pnanovdb_read_uint32(buf, pnanovdb_address_t((addr.byte_offset & ~3u)));
  return (word >> ((addr.byte_offset & 2u) * 8u)) & 0xFFu;
}

#endif
