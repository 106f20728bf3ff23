// GPU skinning and GPU weights against their CPU references, validation on.
#include <cmath>
#include <map>
#include <random>

#include <catch2/catch_test_macros.hpp>
#include <glm/geometric.hpp>

#include "cpu_skin_test_util.h"
#include "gpu_test_util.h"
#include "rig/rig_skin_internal.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/rig/skinning.h"
#include "sonovox/rig/weights.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;
using namespace sonovox::rig_internal;

namespace {


Deformation random_pose(const Skeleton& sk, std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-60.0, 60.0), shift(-200.0, 200.0);
  std::map<int, glm::dquat> rot;
  for (size_t j = 0; j < sk.joints.size(); ++j) {
    if (sk.joints[j].name.find("_end") != std::string::npos) continue;
    rot[int(j)] = glm::dquat(glm::radians(glm::dvec3(angle(rng), angle(rng), angle(rng))));
  }
  const glm::dmat4 root = glm::translate(glm::dmat4(1.0), glm::dvec3(shift(rng), shift(rng), shift(rng))) *
                          glm::mat4_cast(glm::dquat(glm::radians(glm::dvec3(angle(rng), 0.0, angle(rng)))));
  return test::pose_by_hand(sk, rot, root);
}

}  // namespace

TEST_CASE("GPU skinning equals skin_cpu on the phantom's skin in random poses (LBS, DQ, breathing)", "[vulkan][rig]") {
  auto ctx = gpu::test::make_test_context();
  const test::PhantomSkin& f = test::phantom_skin();
  auto skinner = GpuSkinner::create(ctx, f.skin);
  REQUIRE(skinner.ok());
  REQUIRE(skinner->vertex_count() == f.skin.mesh.vertex_count());
  REQUIRE(skinner->index_count() == f.skin.mesh.indices.size());
  std::mt19937 rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    Deformation d = random_pose(f.rig.skeleton, rng);
    if (trial >= 2) {
      auto field = make_breath_field(f.rig, trial == 2 ? 1.0 : 0.4);
      REQUIRE(field.ok());
      d.breath = *field;
    }
    for (SkinningMethod m : {SkinningMethod::LinearBlend, SkinningMethod::DualQuaternion}) {
      auto ms = skinner->update(d, m);
      REQUIRE(ms.ok());
      REQUIRE(*ms > 0.0);
      auto gpu_mesh = skinner->read_back();
      REQUIRE(gpu_mesh.ok());
      const PosedMesh cpu = skin_cpu(f.skin, d, m);
      double max_err = 0, min_dot = 1, max_move = 0;
      for (size_t v = 0; v < cpu.positions_mm.size(); ++v) {
        max_err = std::max(max_err, double(glm::length(gpu_mesh->positions_mm[v] - cpu.positions_mm[v])));
        min_dot = std::min(min_dot, double(glm::dot(gpu_mesh->normals[v], cpu.normals[v])));
        max_move = std::max(max_move, double(glm::length(cpu.positions_mm[v] - f.skin.mesh.positions_mm[v])));
      }
      INFO("trial " << trial << " method " << int(m) << " max error " << max_err << " mm, min normal dot " << min_dot);
      REQUIRE(max_move > 100.0);  // the pose really moves the body
      REQUIRE(max_err <= 1e-3);
      REQUIRE(min_dot > 0.9999);
    }
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("GPU skinner refuses a deformation with too few joints", "[vulkan][rig]") {
  auto ctx = gpu::test::make_test_context();
  const test::PhantomSkin& f = test::phantom_skin();
  auto skinner = GpuSkinner::create(ctx, f.skin);
  REQUIRE(skinner.ok());
  Deformation d;
  d.skinning.assign(2, glm::dmat4(1.0));
  auto r = skinner->update(d);
  REQUIRE_FALSE(r.ok());
  REQUIRE(r.error().message.find("skinning matrices") != std::string::npos);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("svx_rig_weights (GLSL) equals weights_for_owner on random points", "[vulkan][rig]") {
  auto ctx = gpu::test::make_test_context();
  const test::PhantomSkin& f = test::phantom_skin();
  const Deformation d = test::pose_by_hand(f.rig.skeleton, {});
  const auto table = rig_joint_table(f.rig.skeleton, d);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-120.0f, 120.0f);
  std::vector<glm::vec4> pts;
  for (int i = 0; i < 20000; ++i) {
    const int owner = int(rng() % table.size());
    const glm::vec3 p = glm::vec3(table[size_t(owner)].head_radius) + glm::vec3(u(rng), u(rng), u(rng));
    pts.emplace_back(p, float(owner));
  }
  auto gpu_w = weights_gpu(ctx, table, pts);
  REQUIRE(gpu_w.ok());
  int blended = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const JointWeights c = blend_weights(table, int(pts[i].w), glm::vec3(pts[i]));
    const JointWeights& g = (*gpu_w)[i];
    INFO("point " << i);
    float sum = 0;
    std::map<int, float> wc, wg;  // as joint -> weight (near-ties may order the slots differently)
    for (int k = 0; k < 4; ++k) {
      sum += g.weights[size_t(k)];
      wc[c.joints[size_t(k)]] += c.weights[size_t(k)];
      wg[g.joints[size_t(k)]] += g.weights[size_t(k)];
    }
    for (const auto& [j, w] : wc) REQUIRE(std::abs(w - wg[j]) < 1e-4f);
    for (const auto& [j, w] : wg) REQUIRE(std::abs(w - wc[j]) < 1e-4f);
    REQUIRE(std::abs(sum - 1.0f) < 1e-5f);
    if (c.count > 1) ++blended;
  }
  REQUIRE(blended > 1000);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
