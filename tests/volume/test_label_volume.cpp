// LabelVolume built from slices: sparse storage (tiles for uniform blocks), counts, bbox, errors; the
// OpenVDB-free leaf/tile views other stages walk.
#include <cmath>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "sonovox/volume/label_volume.h"
#include "sonovox/volume/phantom.h"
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
  for (auto it = volume_internal::GridAccess::of(*v).grid->tree().cbeginValueOn(); it; ++it) tiles += it.isTileValue();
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
  volume_internal::GridAccess::of(c).grid->tree().setValueOn(openvdb::Coord(20, 20, 20), 136);
  CHECK(v->label_at({20, 20, 20}) == 84);
  CHECK(c.label_at({20, 20, 20}) == 136);
}

namespace {
// Per-label voxel counts from leaves() and tiles() alone, and a check of every view against label_at
// (an independent path: OpenVDB's own point lookup). Tiles: their corners and a random inside voxel.
std::array<uint64_t, 256> histogram_from_views(const LabelVolume& v, uint32_t seed) {
  std::array<uint64_t, 256> hist{};
  uint64_t state = seed;
  auto next = [&](int n) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return int((state >> 33) % uint64_t(n));
  };
  for (const LabelLeafView& leaf : v.leaves()) {
    REQUIRE((leaf.origin.x % 8 == 0 && leaf.origin.y % 8 == 0 && leaf.origin.z % 8 == 0));
    for (int x = 0; x < 8; ++x)
      for (int y = 0; y < 8; ++y)
        for (int z = 0; z < 8; ++z) {
          const uint8_t l = leaf.at(LabelLeafView::offset(x, y, z));
          REQUIRE(int(l) == int(v.label_at(leaf.origin + glm::ivec3(x, y, z))));
          if (l != 0) ++hist[l];
        }
  }
  for (const LabelTileView& t : v.tiles()) {
    REQUIRE((t.size == 8 || t.size == 128 || t.size == 4096));
    const glm::ivec3 hi = t.min + (t.size - 1);
    CHECK(int(v.label_at(t.min)) == int(t.label));
    CHECK(int(v.label_at(hi)) == int(t.label));
    CHECK(int(v.label_at(t.min + glm::ivec3(next(t.size), next(t.size), next(t.size)))) == int(t.label));
    hist[t.label] += uint64_t(t.size) * uint64_t(t.size) * uint64_t(t.size);
  }
  return hist;
}
}  // namespace

TEST_CASE("leaves() and tiles() hold every non-zero voxel once, as label_at reads it") {
  auto box = make_box();
  REQUIRE(box.ok());
  CHECK(box->tiles().size() > 0);  // the uniform 8^3 blocks of muscle
  CHECK(histogram_from_views(*box, 1) == box->label_histogram());
  CHECK(box->leaves().size() == box->leaf_count());

  // Real anatomy at a voxel size that does not divide the phantom's features (tiles and partial leaves).
  PhantomDesc desc;
  desc.voxel_mm = 7.3;
  auto phantom = make_phantom(desc);
  REQUIRE(phantom.ok());
  const auto hist = histogram_from_views(*phantom, 2);
  CHECK(hist == phantom->label_histogram());
  uint64_t total = 0;
  for (uint64_t c : hist) total += c;
  CHECK(total == phantom->active_voxels());
}

TEST_CASE("Reader::at and leaf views read an inactive voxel as air, whatever value it stores") {
  auto v = make_box();
  REQUIRE(v.ok());
  LabelVolume c = v->clone();
  volume_internal::GridAccess::of(c).grid->tree().setValueOff(openvdb::Coord(20, 20, 20), 99);
  LabelVolume::Reader reader(c);
  CHECK(reader.at({20, 20, 20}) == 0);
  CHECK(reader.at({21, 20, 20}) == 84);
  bool seen = false;
  for (const LabelLeafView& leaf : c.leaves()) {
    const glm::ivec3 d = glm::ivec3(20, 20, 20) - leaf.origin;
    if (d.x < 0 || d.y < 0 || d.z < 0 || d.x >= 8 || d.y >= 8 || d.z >= 8) continue;
    const int off = LabelLeafView::offset(d.x, d.y, d.z);
    CHECK(leaf.labels[off] == 99);
    CHECK_FALSE(leaf.is_active(off));
    CHECK(leaf.at(off) == 0);
    CHECK_FALSE(leaf.all_active());
    seen = true;
  }
  CHECK(seen);
}
