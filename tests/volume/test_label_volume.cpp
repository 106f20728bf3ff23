// LabelVolume built from slices: sparse storage (tiles for uniform blocks), counts, bbox, errors.
#include <cmath>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "sonovox/volume/label_volume.h"
#include "volume/label_grid.h"

using namespace sonovox;

namespace {
// A 40^3 box of 180 (muscle) with a 10^3 cube of 84 (bone) and a plane of 136 (fat) at z = 30.
uint8_t box_label(int x, int y, int z) {
  if (x < 4 || y < 4 || z < 4 || x >= 44 || y >= 44 || z >= 44) return 0;
  if (x >= 16 && x < 26 && y >= 16 && y < 26 && z >= 16 && z < 26) return 84;
  if (z == 30) return 136;
  return 180;
}
Result<LabelVolume> make_box() {
  SliceStackGeometry g{50, 48, 47, 0.5, {10, 20, 30}};
  return LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) out[y * g.width + x] = box_label(x, y, k);
    return ok_status();
  });
}
}  // namespace

TEST_CASE("from_slices stores exactly the labels it was given, with uniform blocks as tiles") {
  auto v = make_box();
  REQUIRE(v.ok());
  uint64_t active = 0;
  std::array<uint64_t, 256> hist{};
  for (int z = 0; z < 47; ++z)
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 50; ++x) {
        const uint8_t want = box_label(x, y, z);
        REQUIRE(int(v->label_at({x, y, z})) == int(want));
        active += want != 0;
        if (want) ++hist[want];
      }
  CHECK(v->active_voxels() == active);
  CHECK(v->label_histogram() == hist);
  CHECK(v->active_bbox().min == glm::ivec3(4));
  CHECK(v->active_bbox().max == glm::ivec3(43));
  // Interior 8^3 blocks of pure muscle are tiles, not leaves: fewer leaves than blocks touched.
  const uint64_t blocks_touched = 6 * 6 * 6;
  CHECK(v->leaf_count() < blocks_touched);
  uint64_t tiles = 0;
  for (auto it = v->impl().grid->tree().cbeginValueOn(); it; ++it) tiles += it.isTileValue();
  CHECK(tiles > 0);
  CHECK(v->voxel_mm() == 0.5);
  CHECK(v->origin_mm() == glm::dvec3(10, 20, 30));
  CHECK(v->label_at_world({10 + 0.5 * 20, 20 + 0.5 * 20, 30 + 0.5 * 20.2}) == 84);
  // Far outside (beyond int indices) and non-finite points are air, not undefined behaviour (fuzz_capi).
  CHECK(v->label_at_world({6.9e178, 20, 30}) == 0);
  CHECK(v->label_at_world({10, -1e12, 30}) == 0);
  CHECK(v->label_at_world({10, 20, std::nan("")}) == 0);
}

TEST_CASE("from_slices returns the first error and keeps nothing") {
  SliceStackGeometry g{16, 16, 64, 1.0, {0, 0, 0}};
  auto v = LabelVolume::from_slices(g, [](int k, uint8_t* out) -> Status {
    std::fill(out, out + 256, uint8_t(180));
    if (k == 37 || k == 50) return fail(ErrorCode::InvalidArgument, "bad slice ", k);
    return ok_status();
  });
  REQUIRE_FALSE(v.ok());
  CHECK(v.error().message == "bad slice 37");
}

TEST_CASE("from_slices rejects empty geometry and bad voxel sizes") {
  auto noop = [](int, uint8_t*) { return ok_status(); };
  CHECK_FALSE(LabelVolume::from_slices({0, 10, 10, 1.0, {}}, noop).ok());
  CHECK_FALSE(LabelVolume::from_slices({10, 10, 10, 0.0, {}}, noop).ok());
  CHECK_FALSE(LabelVolume::from_slices({10, 10, 10, std::nan(""), {}}, noop).ok());
}

TEST_CASE("clone is a deep copy") {
  auto v = make_box();
  REQUIRE(v.ok());
  LabelVolume c = v->clone();
  c.impl().grid->tree().setValueOn(openvdb::Coord(20, 20, 20), 136);
  CHECK(v->label_at({20, 20, 20}) == 84);
  CHECK(c.label_at({20, 20, 20}) == 136);
}
