// CPU skinning: the rest pose is the identity, a bent elbow moves the forearm rigidly, dual quaternions
// keep a twisted limb's volume where linear blending collapses it, breathing is added in the rest frame.
#include <cmath>

#include <catch2/catch_test_macros.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include "cpu_skin_test_util.h"
#include "rig/rig_skin_internal.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/rig/skinning.h"
#include "sonovox/rig/weights.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;
using namespace sonovox::rig_internal;

namespace {


// A closed cylinder along z (radius 40, z in [0, 600]) as a triangle mesh with outward normals.
SurfaceMesh cylinder(int around = 64, int along = 120) {
  SurfaceMesh m;
  const double R = 40, H = 600;
  for (int k = 0; k <= along; ++k)
    for (int a = 0; a < around; ++a) {
      const double phi = 2 * glm::pi<double>() * a / around;
      m.positions_mm.push_back(glm::vec3(float(R * std::cos(phi)), float(R * std::sin(phi)), float(H * k / along)));
      m.normals.push_back(glm::vec3(float(std::cos(phi)), float(std::sin(phi)), 0.0f));
    }
  for (int k = 0; k < along; ++k)
    for (int a = 0; a < around; ++a) {
      const uint32_t i0 = uint32_t(k * around + a), i1 = uint32_t(k * around + (a + 1) % around);
      const uint32_t j0 = i0 + uint32_t(around), j1 = i1 + uint32_t(around);
      m.indices.insert(m.indices.end(), {i0, i1, j1, i0, j1, j0});
    }
  for (int cap = 0; cap < 2; ++cap) {  // fans around a centre vertex
    const uint32_t c = uint32_t(m.positions_mm.size());
    m.positions_mm.push_back(glm::vec3(0.0f, 0.0f, cap ? float(H) : 0.0f));
    m.normals.push_back(glm::vec3(0.0f, 0.0f, cap ? 1.0f : -1.0f));
    const uint32_t ring = cap ? uint32_t(along * around) : 0u;
    for (int a = 0; a < around; ++a) {
      const uint32_t i0 = ring + uint32_t(a), i1 = ring + uint32_t((a + 1) % around);
      if (cap) m.indices.insert(m.indices.end(), {c, i0, i1});
      else m.indices.insert(m.indices.end(), {c, i1, i0});
    }
  }
  return m;
}

double enclosed_volume(const std::vector<glm::vec3>& p, const std::vector<uint32_t>& idx) {
  double v = 0;
  for (size_t t = 0; t + 2 < idx.size(); t += 3)
    v += glm::dot(glm::dvec3(p[idx[t]]), glm::cross(glm::dvec3(p[idx[t + 1]]), glm::dvec3(p[idx[t + 2]]))) / 6.0;
  return v;
}

}  // namespace

TEST_CASE("skinning the rest pose is the identity (LBS and DQ)", "[rig][skin]") {
  const test::PhantomSkin& ps = test::phantom_skin();
  REQUIRE(ps.skin.mesh.vertex_count() > 10000);
  const Deformation rest = test::pose_by_hand(ps.rig.skeleton, {});
  for (SkinningMethod m : {SkinningMethod::LinearBlend, SkinningMethod::DualQuaternion}) {
    const PosedMesh posed = skin_cpu(ps.skin, rest, m);
    double max_d = 0, min_dot = 1;
    for (size_t v = 0; v < posed.positions_mm.size(); ++v) {
      max_d = std::max(max_d, double(glm::length(posed.positions_mm[v] - ps.skin.mesh.positions_mm[v])));
      min_dot = std::min(min_dot, double(glm::dot(posed.normals[v], ps.skin.mesh.normals[v])));
    }
    REQUIRE(max_d < 1e-3);
    REQUIRE(min_dot > 0.99999);
  }
}

TEST_CASE("a bent elbow moves the forearm's vertices rigidly and leaves the trunk alone", "[rig][skin]") {
  const test::PhantomSkin& ps = test::phantom_skin();
  const Skeleton& sk = ps.rig.skeleton;
  const int forearm = sk.find("forearm.L"), hand = sk.find("hand.L"), hand_end = sk.find("hand_end.L");
  REQUIRE(forearm >= 0);
  const glm::dquat bend = test::axis_angle_deg(60, {0, 1, 0});
  const Deformation d = test::pose_by_hand(sk, {{forearm, bend}});
  const glm::dvec3 elbow(glm::inverse(sk.joints[size_t(forearm)].inverse_bind)[3]);
  const glm::dmat3 rot = glm::mat3_cast(bend);
  for (SkinningMethod m : {SkinningMethod::LinearBlend, SkinningMethod::DualQuaternion}) {
    const PosedMesh posed = skin_cpu(ps.skin, d, m);
    size_t rigid = 0, still = 0;
    for (size_t v = 0; v < posed.positions_mm.size(); ++v) {
      const JointWeights w = vertex_influence(ps.skin.influences, v);
      bool in_forearm = true, touches_arm = false;
      for (int i = 0; i < w.count; ++i) {
        const int j = w.joints[size_t(i)];
        in_forearm &= j == forearm || j == hand || j == hand_end;
        touches_arm |= j == forearm || j == hand || j == hand_end;
      }
      const glm::dvec3 q(ps.skin.mesh.positions_mm[v]);
      const glm::dvec3 p(posed.positions_mm[v]);
      if (in_forearm) {
        REQUIRE(glm::length(p - (elbow + rot * (q - elbow))) < 1e-3);
        REQUIRE(glm::dot(glm::dvec3(posed.normals[v]), rot * glm::dvec3(ps.skin.mesh.normals[v])) > 0.9999);
        ++rigid;
      } else if (!touches_arm) {
        REQUIRE(glm::length(p - q) < 1e-3);
        ++still;
      }
    }
    REQUIRE(rigid > 500);
    REQUIRE(still > 10000);
  }
}

TEST_CASE("dual quaternions keep a twisted limb's volume; linear blending loses it", "[rig][skin]") {
  const Skeleton sk = test::make_skeleton({{"root", -1, {0, 0, 0}}, {"child", 0, {0, 0, 300}},
                                           {"child_end", 1, {0, 0, 600}}});
  const auto table = joint_geometry(sk);
  SkinnedMesh mesh;
  mesh.mesh = cylinder();
  for (const glm::vec3& p : mesh.mesh.positions_mm) {
    JointWeights w = blend_weights(table, p.z > 300.0f ? 1 : 0, p);
    quantize_weights(w);
    glm::u16vec4 j(0);
    glm::vec4 wt(0.0f);
    for (int i = 0; i < w.count; ++i) j[i] = w.joints[size_t(i)], wt[i] = w.weights[size_t(i)];
    mesh.influences.joints.push_back(j);
    mesh.influences.weights.push_back(wt);
  }
  const double v0 = enclosed_volume(mesh.mesh.positions_mm, mesh.mesh.indices);
  REQUIRE(std::abs(v0 - glm::pi<double>() * 40 * 40 * 600) / v0 < 0.01);
  const Deformation twist = test::pose_by_hand(sk, {{1, test::axis_angle_deg(90, {0, 0, 1})}});
  const double v_lbs = enclosed_volume(skin_cpu(mesh, twist, SkinningMethod::LinearBlend).positions_mm, mesh.mesh.indices);
  const double v_dq = enclosed_volume(skin_cpu(mesh, twist, SkinningMethod::DualQuaternion).positions_mm, mesh.mesh.indices);
  INFO("rest " << v0 << " LBS " << v_lbs << " DQ " << v_dq);
  REQUIRE(v_lbs / v0 < 0.98);                     // the candy-wrapper collapse
  REQUIRE(std::abs(v_dq / v0 - 1.0) < 0.005);      // a twist is volume-preserving, DQ blends it as one
  REQUIRE(std::abs(v_dq - v0) < 0.2 * std::abs(v_lbs - v0));
}

TEST_CASE("deform_point agrees with skin_cpu and applies breathing before the blend", "[rig][skin]") {
  const test::PhantomSkin& ps = test::phantom_skin();
  const Skeleton& sk = ps.rig.skeleton;
  Deformation d = test::pose_by_hand(sk, {{sk.find("upper_arm.R"), test::axis_angle_deg(-70, {1, 0, 0})},
                                          {sk.find("chest"), test::axis_angle_deg(20, {0, 0, 1})}});
  auto field = make_breath_field(ps.rig, 1.0);
  REQUIRE(field.ok());
  d.breath = *field;
  for (SkinningMethod m : {SkinningMethod::LinearBlend, SkinningMethod::DualQuaternion}) {
    const PosedMesh posed = skin_cpu(ps.skin, d, m);
    Deformation no_breath = d;
    no_breath.breath.amount = 0;
    for (size_t v = 0; v < posed.positions_mm.size(); v += 97) {
      const JointWeights w = vertex_influence(ps.skin.influences, v);
      const glm::dvec3 q(ps.skin.mesh.positions_mm[v]);
      REQUIRE(glm::length(deform_point(d, w, q, m) - glm::dvec3(posed.positions_mm[v])) < 1e-3);
      // Breathing first: the same as skinning the breathed rest point without breathing.
      const glm::dvec3 b = q + breath_offset(d.breath, q);
      REQUIRE(glm::length(deform_point(no_breath, w, b, m) - deform_point(d, w, q, m)) < 1e-9);
    }
  }
}

TEST_CASE("octahedral normal packing round trip", "[rig][skin]") {
  for (int i = 0; i < 2000; ++i) {
    const double a = i * 2.399963, z = -1.0 + 2.0 * (i + 0.5) / 2000.0, r = std::sqrt(1 - z * z);
    const glm::vec3 n(float(r * std::cos(a)), float(r * std::sin(a)), float(z));
    REQUIRE(glm::dot(unpack_normal_oct(pack_normal_oct(n)), n) > 0.99999f);
  }
  for (const glm::vec3& n : {glm::vec3(0, 0, 1), glm::vec3(0, 0, -1), glm::vec3(1, 0, 0), glm::vec3(0, -1, 0)})
    REQUIRE(glm::dot(unpack_normal_oct(pack_normal_oct(n)), n) > 0.99999f);
}
