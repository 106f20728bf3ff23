// Cube and greedy voxel meshes: exposed faces counted independently on a dense copy, areas, same
// covered surface, and the sparse traversal over leaves and tiles.
#include <set>
#include <tuple>

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <glm/geometric.hpp>

#include "mesh/mesh_internal.h"
#include "mesh_test_util.h"
#include "sonovox/mesh/voxel_mesh.h"

using namespace sonovox;

namespace {

// Brute force over the bounding box grown by one: the independent count of the definition.
std::array<uint64_t, 256> dense_count(const LabelVolume& v, bool skin) {
  std::array<uint64_t, 256> c{};
  const IndexBox b = v.active_bbox();
  for (int z = b.min.z - 1; z <= b.max.z + 1; ++z)
    for (int y = b.min.y - 1; y <= b.max.y + 1; ++y)
      for (int x = b.min.x - 1; x <= b.max.x + 1; ++x) {
        const uint8_t l = v.label_at({x, y, z});
        if (!l) continue;
        const glm::ivec3 d[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        for (const auto& o : d) {
          const uint8_t n = v.label_at(glm::ivec3(x, y, z) + o);
          if (skin ? n == 0 : n != l) ++c[skin ? 0 : l];
        }
      }
  return c;
}

using UnitFace = std::tuple<int, int, int, int, int>;  // voxel, dir, layer
std::set<UnitFace> unit_faces(const std::vector<mesh_internal::FaceRect>& rects) {
  std::set<UnitFace> s;
  for (const auto& r : rects) {
    const int a = r.dir / 2, p = a == 0 ? 1 : 0, q = a == 2 ? 1 : 2;
    for (int j = 0; j < r.size_v; ++j)
      for (int i = 0; i < r.size_u; ++i) {
        glm::ivec3 v = r.min;
        v[p] += i;
        v[q] += j;
        REQUIRE(s.insert({v.x, v.y, v.z, r.dir, r.layer}).second);  // no face covered twice
      }
  }
  return s;
}

double area(const MeshSet& m) { return mesh_stats(m).area_mm2; }

}  // namespace

TEST_CASE("exposed-face counts equal a dense brute-force count (skin and every label)") {
  const LabelVolume v = mesh_test::make_random({45, 38, 41}, 3, {180, 84, 136, 92}, 2, 0.15);
  const auto skin = count_exposed_faces(v, LayerSelection::skin_only());
  const auto all = count_exposed_faces(v, LayerSelection::all_labels());
  CHECK(skin == dense_count(v, true));
  CHECK(all == dense_count(v, false));
  CHECK(skin[0] > 1000);
  const auto only84 = count_exposed_faces(v, {false, {84}});
  CHECK(only84[84] == all[84]);
  CHECK(only84[180] == 0);
}

TEST_CASE("cube mesh area equals the exposed-face count times the voxel face area") {
  const double s = 0.5;
  const LabelVolume v = mesh_test::make_ball(40, {19.3, 20.1, 18.7}, 13.2, 180, s);
  const auto count = count_exposed_faces(v, LayerSelection::skin_only());
  auto cubes = mesh_voxels(v, {VoxelMethod::Cubes, LayerSelection::skin_only()});
  REQUIRE(cubes.ok());
  REQUIRE(cubes->layers.size() == 1);
  CHECK(cubes->layers[0].triangle_count() == 2 * count[0]);
  CHECK(area(*cubes) == Catch::Approx(double(count[0]) * s * s).epsilon(1e-9));
  CHECK(cubes->layers[0].name == "skin");
}

TEST_CASE("greedy rectangles cover exactly the unit faces of the raw cubes, with the same area") {
  const LabelVolume v = mesh_test::make_random({50, 42, 47}, 11, {180, 84, 136}, 2, 0.1);
  for (bool skin : {true, false}) {
    const mesh_internal::McMode mode = mesh_internal::make_mode(skin ? LayerSelection::skin_only() : LayerSelection::all_labels());
    const auto raw = mesh_internal::exposed_faces(v, mode, false);
    const auto merged = mesh_internal::exposed_faces(v, mode, true);
    CHECK(merged.size() < raw.size());
    CHECK(unit_faces(raw) == unit_faces(merged));
  }
  auto cubes = mesh_voxels(v, {VoxelMethod::Cubes, LayerSelection::all_labels()});
  auto greedy = mesh_voxels(v, {VoxelMethod::Greedy, LayerSelection::all_labels()});
  REQUIRE(cubes.ok());
  REQUIRE(greedy.ok());
  REQUIRE(cubes->layers.size() == greedy->layers.size());
  for (size_t i = 0; i < cubes->layers.size(); ++i) {
    CHECK(cubes->layers[i].label == greedy->layers[i].label);
    CHECK(mesh_stats(greedy->layers[i]).area_mm2 == Catch::Approx(mesh_stats(cubes->layers[i]).area_mm2).epsilon(1e-9));
  }
  CHECK(greedy->triangle_count() < cubes->triangle_count());
}

TEST_CASE("quads face outwards: the cube mesh of a closed body has positive enclosed volume per layer") {
  const LabelVolume v = mesh_test::make_ball(32, {15.5, 16.2, 15.9}, 10.0);
  auto m = mesh_voxels(v, {VoxelMethod::Greedy, LayerSelection::skin_only()});
  REQUIRE(m.ok());
  const auto& l = m->layers[0];
  double vol = 0;
  for (size_t t = 0; t < l.triangle_count(); ++t) {
    const glm::dvec3 a(l.positions_mm[l.indices[t * 3]]), b(l.positions_mm[l.indices[t * 3 + 1]]),
        c(l.positions_mm[l.indices[t * 3 + 2]]);
    vol += glm::dot(a, glm::cross(b, c)) / 6.0;
    const glm::dvec3 n = glm::cross(b - a, c - a);
    CHECK(glm::dot(glm::normalize(n), glm::dvec3(l.normals[l.indices[t * 3]])) == Catch::Approx(1.0));
  }
  CHECK(vol == Catch::Approx(double(v.active_voxels())).epsilon(1e-9));
}

TEST_CASE("greedy_rectangles merges a full mask into one rectangle and leaves holes alone") {
  std::vector<uint16_t> mask(64, 7);
  int n = 0;
  mesh_internal::greedy_rectangles(mask, 8, [&](int i, int j, int w, int h, uint16_t id) {
    CHECK(i == 0);
    CHECK(j == 0);
    CHECK(w == 8);
    CHECK(h == 8);
    CHECK(id == 7);
    ++n;
  });
  CHECK(n == 1);
  std::vector<uint16_t> holes(16, 0xFFFF);
  holes[5] = 3;
  holes[6] = 3;
  holes[10] = 4;
  int cells = 0;
  mesh_internal::greedy_rectangles(holes, 4, [&](int, int, int w, int h, uint16_t) { cells += w * h; });
  CHECK(cells == 3);
}
