// CPU tests of engine/render: cameras, the probe body, decimation, where the imaging plane lies.
#include <cmath>

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>

#include "render/renderer_internal.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/render/camera.h"
#include "sonovox/render/mesh.h"
#include "sonovox/render/posed_scene.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;
using namespace sonovox::render;
using Catch::Approx;

TEST_CASE("the look-at camera puts the target at the image centre and up at the top", "[cpu]") {
  Camera c{.eye_mm = {1000, 0, 900}, .target_mm = {0, 0, 900}, .up = {0, 0, 1}};
  REQUIRE(validate(c).ok());
  const glm::mat4 vp = view_projection(c, 1.5);
  glm::vec4 t = vp * glm::vec4(0, 0, 900, 1);
  CHECK(t.x / t.w == Approx(0).margin(1e-5));
  CHECK(t.y / t.w == Approx(0).margin(1e-5));
  CHECK(t.z / t.w > 0.0f);
  CHECK(t.z / t.w < 1.0f);
  const glm::vec4 above = vp * glm::vec4(0, 0, 1000, 1);
  CHECK(above.y / above.w < 0.0f);  // Vulkan clip y points down: higher in the world is up in the image
  const glm::vec4 left = vp * glm::vec4(0, 100, 900, 1);  // +y (body's left) seen from the front: image right
  CHECK(left.x / left.w > 0.0f);
  CHECK_FALSE(validate(Camera{.eye_mm = {0, 0, 0}, .target_mm = {0, 0, 0}}).ok());
  CHECK_FALSE(validate(Camera{.eye_mm = {0, 0, 0}, .target_mm = {0, 0, 10}, .up = {0, 0, 1}}).ok());
}

TEST_CASE("the orbit camera round-trips a look-at camera and keeps its distance when orbiting", "[cpu]") {
  const Camera c{.eye_mm = {600, -800, 1200}, .target_mm = {0, 0, 1000}};
  OrbitCamera o = OrbitCamera::from(c);
  const Camera back = o.camera();
  CHECK(glm::length(back.eye_mm - c.eye_mm) < 1e-6);
  o.orbit(37, 12);
  CHECK(glm::length(o.camera().eye_mm - o.target_mm) == Approx(o.distance_mm));
  o.orbit(0, 500);
  CHECK(o.pitch_deg <= 89.0);
  o.zoom(0.5);
  CHECK(o.distance_mm == Approx(glm::length(c.eye_mm - c.target_mm) * 0.5));
}

TEST_CASE("the probe body is closed, outward-facing and its face touches y = 0", "[cpu]") {
  for (ProbeType type : {ProbeType::Convex, ProbeType::Linear, ProbeType::Phased}) {
    const SurfaceMesh m = make_probe_mesh(probe_preset(type));
    INFO(to_string(type));
    // Flat-shaded pieces share no vertices, so check orientation through the signed volume (positive when
    // every piece's triangles are counter-clockwise seen from outside).
    double volume = 0.0, max_y = -1e9;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      const glm::dvec3 a(m.positions_mm[m.indices[3 * t]]), b(m.positions_mm[m.indices[3 * t + 1]]),
          c(m.positions_mm[m.indices[3 * t + 2]]);
      volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    for (const glm::vec3& p : m.positions_mm) max_y = std::max(max_y, double(p.y));
    CHECK(volume > 1000.0);
    CHECK(max_y == Approx(0.0).margin(1e-4));
    // Every flat normal points away from its piece: for each triangle, the normal agrees with the winding.
    size_t agree = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      const glm::vec3 a = m.positions_mm[m.indices[3 * t]], b = m.positions_mm[m.indices[3 * t + 1]],
                      c = m.positions_mm[m.indices[3 * t + 2]];
      agree += glm::dot(glm::cross(b - a, c - a), m.normals[m.indices[3 * t]]) > 0;
    }
    CHECK(agree == m.triangle_count());
  }
}

TEST_CASE("vertex clustering reduces a fine sphere, stays on it and keeps normals outward", "[cpu]") {
  // A UV sphere of radius 100 mm, ~20k triangles.
  SurfaceMesh s;
  const int nu = 128, nv = 80;
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
      const glm::vec3 n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      s.positions_mm.push_back(100.0f * n);
      s.normals.push_back(n);
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const uint32_t a = j * nu + i, b = j * nu + (i + 1) % nu, c = (j + 1) * nu + i, d = (j + 1) * nu + (i + 1) % nu;
      s.indices.insert(s.indices.end(), {a, c, b, b, c, d});
    }
  }
  const double cell = cell_for_triangle_budget(s, 3000);
  REQUIRE(cell > 0.0);
  const DecimatedMesh d = decimate_clustered(s, cell);
  CHECK(d.mesh.triangle_count() < s.triangle_count() / 3);
  CHECK(d.mesh.triangle_count() > 500);
  REQUIRE(d.representative.size() == d.mesh.vertex_count());
  for (size_t v = 0; v < d.mesh.vertex_count(); ++v) {
    const glm::vec3 p = d.mesh.positions_mm[v];
    CHECK(std::abs(glm::length(p) - 100.0f) < float(cell));                        // near the surface
    CHECK(glm::dot(d.mesh.normals[v], glm::normalize(p)) > 0.5f);                  // outward
    CHECK(glm::length(s.positions_mm[d.representative[v]] - p) < float(cell) * 1.8f);  // its input vertex is close
  }
  CHECK(decimate_clustered(s, 0.0).mesh.triangle_count() == s.triangle_count());
  CHECK(cell_for_triangle_budget(s, s.triangle_count() + 1) == 0.0);
}

TEST_CASE("display normals of a voxelised ball are smoothed toward the true normal; positions stay", "[cpu]") {
  // A ball of radius 41.3 mm (off the voxel grid) at 2 mm voxels: the full marching-cubes surface, as
  // BodyScene shows the skin by default (its normals step with the voxel layers: ~14 degrees off).
  const glm::dvec3 centre(0.37, -0.21, 0.55);
  const double radius = 41.3;
  SliceStackGeometry g{.width = 48, .height = 48, .slices = 48, .voxel_mm = 2.0, .origin_mm = {-47, -47, -47}};
  auto ball = LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) {
        const glm::dvec3 p = g.origin_mm + 2.0 * glm::dvec3(i, j, k);
        out[j * g.width + i] = glm::length(p - centre) < radius ? 1 : 0;
      }
    return ok_status();
  });
  REQUIRE(ball.ok());
  auto set = marching_cubes_cpu(*ball, {.selection = LayerSelection::skin_only()});
  REQUIRE(set.ok());
  const SurfaceMesh& full = set->layers.at(0);
  DecimatedMesh d = decimate_clustered(full, 0.0);
  auto mean_error_deg = [&](const SurfaceMesh& m) {
    double sum = 0;
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      const glm::dvec3 truth = glm::normalize(glm::dvec3(m.positions_mm[v]) - centre);
      sum += glm::degrees(std::acos(std::clamp(glm::dot(truth, glm::dvec3(m.normals[v])), -1.0, 1.0)));
    }
    return sum / m.vertex_count();
  };
  const double before = mean_error_deg(d.mesh);
  const std::vector<glm::vec3> positions = d.mesh.positions_mm;
  smooth_normals(d.mesh, kDisplayNormalPasses);
  const double after = mean_error_deg(d.mesh);
  INFO("mean normal error " << before << " deg before smoothing, " << after << " after, " << d.mesh.vertex_count() << " vertices");
  CHECK(after < 0.5 * before);
  CHECK(after < 8.0);
  CHECK(d.mesh.positions_mm == positions);
}

TEST_CASE("the imaging plane's model matrix puts each pixel centre where the fan geometry says", "[cpu]") {
  ProbeFrame f;
  f.position_mm = {10, 20, 30};
  f.beam = {-1, 0, 0};
  f.lateral = {0, 0, 1};
  f.elevation = glm::cross(f.lateral, f.beam);
  FanGeometry fan;
  fan.mm_per_px = 0.4;
  fan.u0_mm = -50;
  fan.v0_mm = 2;
  const uint32_t w = 300, h = 200;
  const glm::mat4 m = internal::plane_model_matrix(f, fan, w, h);
  for (auto [x, y] : {std::pair{0u, 0u}, std::pair{150u, 20u}, std::pair{299u, 199u}}) {
    const glm::vec4 uv((x + 0.5f) / w, (y + 0.5f) / h, 0, 1);
    const glm::dvec3 world = glm::dvec3(m * uv);
    const glm::dvec3 expect = f.position_mm + f.lateral * (fan.u0_mm + x * fan.mm_per_px) + f.beam * (fan.v0_mm + y * fan.mm_per_px);
    CHECK(glm::length(world - expect) < 1e-3);
  }
  const glm::vec4 fit = internal::panel_fit(512, 256, 200, 200);
  CHECK(fit.x == Approx(1.0));
  CHECK(fit.y == Approx(0.5));
}

TEST_CASE("display vertices take the influences of the nearest rest-skin vertex", "[cpu][rig]") {
  SkinnedMesh src;
  // A line of vertices 10 mm apart along x, vertex i influenced by joint i (two joints blended at odd i).
  for (int i = 0; i < 50; ++i) {
    src.mesh.positions_mm.emplace_back(10.0f * float(i), 3.0f, -7.0f);
    src.mesh.normals.emplace_back(0, 0, 1);
    src.influences.joints.emplace_back(uint16_t(i), uint16_t(i % 2 ? i + 1 : 0), 0, 0);
    src.influences.weights.emplace_back(i % 2 ? 0.6f : 1.0f, i % 2 ? 0.4f : 0.0f, 0, 0);
  }
  // Queries near a vertex (within 4.9 mm, across cell borders), and one far away from all.
  std::vector<glm::vec3> q = {{0.1f, 3, -7}, {104.9f, 3, -7}, {95.1f, 4, -6}, {247, 1, -9}, {-300, 3, -7}};
  const SkinInfluences got = internal::nearest_vertex_influences(src, q);
  REQUIRE(got.size() == q.size());
  CHECK(got.joints[0].x == 0);
  CHECK(got.joints[1].x == 10);  // 104.9 is nearer 100 than 110
  CHECK(got.joints[2].x == 10);
  CHECK(got.joints[3].x == 25);
  CHECK(got.joints[3].y == 26);
  CHECK(got.weights[3].x == Approx(0.6f));
  CHECK(got.joints[4].x == 0);   // far outside: still the nearest (vertex 0)
}

TEST_CASE("tissue vertices take the ownership field's weights; air points a neighbour's or the root's", "[cpu][rig]") {
  const LabelVolume body = make_phantom({.voxel_mm = 4.0}).value();
  const Rig rig = load_rig_spec("phantom").value();
  const OwnershipField field = OwnershipField::build(body, rig.skeleton).value();
  const int hand = rig.skeleton.find("hand.L"), elbow = rig.skeleton.find("forearm.L");
  REQUIRE(hand >= 0);
  REQUIRE(elbow >= 0);
  // Mid-forearm: inside the body, owned by the forearm.
  const glm::vec3 palm(0.5 * (rig.skeleton.rest_position_mm(hand) + rig.skeleton.rest_position_mm(elbow)));
  const std::vector<glm::vec3> pts = {palm, glm::vec3(5000, 5000, 5000)};
  const SkinInfluences got = internal::field_influences(field, pts);
  const JointWeights expect = field.weights_at(glm::dvec3(palm));
  REQUIRE(expect.count > 0);
  CHECK(got.joints[0].x == expect.joints[0]);
  CHECK(got.weights[0].x == Approx(expect.weights[0]));
  float sum = got.weights[0].x + got.weights[0].y + got.weights[0].z + got.weights[0].w;
  CHECK(sum == Approx(1.0f).margin(1e-4));
  CHECK(got.joints[1].x == 0);  // far outside the body: the root, weight 1
  CHECK(got.weights[1].x == 1.0f);
}
