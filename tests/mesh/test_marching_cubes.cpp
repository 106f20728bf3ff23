// Marching cubes (CPU reference): the case table, an analytic ball (area, Euler characteristic,
// watertightness, outward normals), random grids (no holes in any case combination), tissue layers.
#include <numbers>

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <glm/geometric.hpp>

#include "mesh/mesh_internal.h"
#include "mesh_test_util.h"
#include "sonovox/mesh/marching_cubes.h"

using namespace sonovox;

namespace {

double signed_volume(const SurfaceMesh& l) {
  double vol = 0;
  for (size_t t = 0; t < l.triangle_count(); ++t) {
    const glm::dvec3 a(l.positions_mm[l.indices[t * 3]]), b(l.positions_mm[l.indices[t * 3 + 1]]),
        c(l.positions_mm[l.indices[t * 3 + 2]]);
    vol += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return vol;
}

void require_closed(const SurfaceMesh& l) {
  const MeshStats s = mesh_stats(l);
  INFO("layer " << int(l.label) << ": " << s.boundary_edges << " boundary, " << s.nonmanifold_edges
                << " non-manifold, " << s.misoriented_edges << " misoriented edges of " << s.edges);
  CHECK(s.watertight);
  CHECK(signed_volume(l) > 0);  // outward
}

}  // namespace

TEST_CASE("case table: empty and full cubes have no triangles; triangles use only crossed edges") {
  const auto& t = mesh_internal::case_table();
  CHECK(t.triangle_count[0] == 0);
  CHECK(t.triangle_count[255] == 0);
  for (int m = 1; m < 255; ++m) {
    INFO("case " << m);
    CHECK(t.triangle_count[size_t(m)] > 0);
    for (int k = 0; k < t.triangle_count[size_t(m)] * 3; ++k) {
      const int e = t.edges[size_t(m)][size_t(k)];
      const bool a = (m >> mesh_internal::edge_corner(e, 0)) & 1, b = (m >> mesh_internal::edge_corner(e, 1)) & 1;
      CHECK(a != b);
    }
  }
  // One corner inside: one triangle; the tunnel-free "separated" ambiguous face: two triangles.
  CHECK(t.triangle_count[1] == 1);
  CHECK(t.triangle_count[1 | 8] == 2);
}

TEST_CASE("a marching-cubes ball: area within 1 % of 4 pi r^2, Euler characteristic 2, watertight") {
  const double r = 30.0, s = 0.5;  // 30 voxels
  const LabelVolume v = mesh_test::make_ball(72, {35.3, 36.1, 35.7}, r, 180, s);
  auto m = marching_cubes_cpu(v, {LayerSelection::skin_only()});
  REQUIRE(m.ok());
  REQUIRE(m->layers.size() == 1);
  const SurfaceMesh& l = m->layers[0];
  const MeshStats st = mesh_stats(l);
  const double expect = 4.0 * std::numbers::pi * (r * s) * (r * s);
  INFO("area " << st.area_mm2 << " mm^2, 4 pi r^2 = " << expect);
  CHECK(std::abs(st.area_mm2 - expect) < 0.01 * expect);
  CHECK(st.euler_characteristic == 2);
  require_closed(l);
  CHECK(st.vertices == l.vertex_count());  // every vertex is used: welded, nothing dangling
  // Vertices sit on cube edges (mid-points) and normals point away from the centre.
  const glm::dvec3 centre = v.index_to_world({35.3, 36.1, 35.7});
  size_t outward = 0;
  for (size_t i = 0; i < l.vertex_count(); ++i) {
    outward += glm::dot(glm::dvec3(l.normals[i]), glm::dvec3(l.positions_mm[i]) - centre) > 0;
    CHECK(glm::length(l.normals[i]) == Catch::Approx(1.0).epsilon(1e-5));
  }
  CHECK(outward == l.vertex_count());
  // The same ball as a tissue layer gives the same surface.
  auto t = marching_cubes_cpu(v, {LayerSelection::all_labels()});
  REQUIRE(t.ok());
  REQUIRE(t->layers.size() == 1);
  CHECK(t->layers[0].label == 180);
  CHECK(t->layers[0].triangle_count() == l.triangle_count());
}

TEST_CASE("random binary grids: the skin has no holes whatever the ambiguous cases") {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const LabelVolume v = mesh_test::make_random({37, 29, 33}, seed, {180}, 2, 0.5);
    auto m = marching_cubes_cpu(v, {LayerSelection::skin_only()});
    REQUIRE(m.ok());
    REQUIRE(m->layers.size() == 1);
    require_closed(m->layers[0]);
  }
}

TEST_CASE("random label grids: every tissue surface is closed, all in one pass") {
  const LabelVolume v = mesh_test::make_random({41, 35, 38}, 9, {180, 84, 136, 92, 108}, 2, 0.2);
  auto m = marching_cubes_cpu(v, {LayerSelection::all_labels()});
  REQUIRE(m.ok());
  CHECK(m->layers.size() == 5);
  for (const auto& l : m->layers) require_closed(l);
  // A selection meshes only what it names, identically.
  auto one = marching_cubes_cpu(v, {{false, {84}}});
  REQUIRE(one.ok());
  REQUIRE(one->layers.size() == 1);
  CHECK(one->layers[0].indices == m->find(84)->indices);
  CHECK(one->layers[0].positions_mm == m->find(84)->positions_mm);
}

TEST_CASE("bricks list only blocks around leaves and tile borders") {
  const LabelVolume v = mesh_test::make_ball(64, {31.5, 31.5, 31.5}, 26.0);
  const auto skin = mesh_internal::build_bricks(v, true);
  const auto all = mesh_internal::build_bricks(v, false);
  CHECK(skin.blocks.size() <= all.blocks.size());
  CHECK(all.blocks.size() < 9 * 9 * 9);  // the ball's interior tiles are skipped
  for (size_t b = 0; b < skin.blocks.size(); ++b) {
    for (int z = -1; z <= 9; z += 5)
      for (int y = -1; y <= 9; y += 5)
        for (int x = -1; x <= 9; x += 5) {
          CHECK(mesh_internal::brick_label(skin, uint32_t(b), x, y, z) ==
                v.label_at(skin.blocks[b] * 8 + glm::ivec3(x, y, z)));
        }
  }
}
