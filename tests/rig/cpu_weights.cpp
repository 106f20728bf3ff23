// Automatic weights: the blend (partition of unity, continuity across a joint, radial limit), the
// geodesic propagation's skin barrier, and the ownership field of the phantom.
#include <cmath>
#include <map>
#include <random>

#include <catch2/catch_test_macros.hpp>
#include <glm/geometric.hpp>

#include "cpu_skin_test_util.h"
#include "rig/rig_skin_internal.h"
#include "sonovox/rig/weights.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;
using namespace sonovox::rig_internal;

namespace {

std::map<int, float> as_map(const JointWeights& w) {
  std::map<int, float> m;
  for (int i = 0; i < w.count; ++i) m[w.joints[size_t(i)]] += w.weights[size_t(i)];
  return m;
}

float weight_of(const JointWeights& w, int joint) {
  float s = 0;
  for (int i = 0; i < w.count; ++i)
    if (w.joints[size_t(i)] == joint) s += w.weights[size_t(i)];
  return s;
}

// A straight chain along +z: root at 0, mid at 300, tip at 600, tip_end at 800 (long bones: zones apart).
Skeleton chain() {
  return test::make_skeleton({{"root", -1, {0, 0, 0}}, {"mid", 0, {0, 0, 300}}, {"tip", 1, {0, 0, 600}},
                              {"tip_end", 2, {0, 0, 800}}});
}

}  // namespace

TEST_CASE("blend weights: at most four, non-negative, summing to one", "[rig][weights]") {
  auto rig = make_phantom_rig();
  REQUIRE(rig.ok());
  const auto table = joint_geometry(rig->skeleton);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-150.0, 150.0);
  int blended = 0;
  for (size_t owner = 0; owner < table.size(); ++owner) {
    for (int s = 0; s < 400; ++s) {
      const glm::vec3 p = glm::vec3(table[owner].head_radius) + glm::vec3(float(u(rng)), float(u(rng)), float(u(rng)));
      const JointWeights w = blend_weights(table, int(owner), p);
      REQUIRE(w.count >= 1);
      REQUIRE(w.count <= 4);
      float sum = 0;
      for (int i = 0; i < w.count; ++i) {
        REQUIRE(w.weights[size_t(i)] >= 0.0f);
        REQUIRE(w.joints[size_t(i)] < table.size());
        sum += w.weights[size_t(i)];
      }
      REQUIRE(std::abs(sum - 1.0f) < 1e-5f);
      if (w.count > 1) ++blended;
    }
  }
  REQUIRE(blended > 1000);  // the zones are really exercised
}

TEST_CASE("blend weights are continuous across the owner boundary at a joint and smooth along the bone",
          "[rig][weights]") {
  const Skeleton sk = chain();
  const auto table = joint_geometry(sk);
  const float r = table[1].head_radius.w;
  REQUIRE(r > 10.0f);
  for (float rho : {0.0f, 10.0f, 0.5f * table[1].fade.x}) {
    for (float t = -1.5f * r; t <= r; t += 0.25f) {
      const glm::vec3 p(rho, 0.0f, 300.0f + t);
      const auto a = as_map(blend_weights(table, 0, p));  // owned by the parent
      const auto b = as_map(blend_weights(table, 1, p));  // owned by the child
      for (int j : {0, 1}) {
        const float wa = a.count(j) ? a.at(j) : 0.0f, wb = b.count(j) ? b.at(j) : 0.0f;
        INFO("rho " << rho << " t " << t << " joint " << j);
        REQUIRE(std::abs(wa - wb) < 1e-5f);
      }
    }
  }
  // Along the axis the child's weight rises monotonically from 0 to 1 with a bounded slope (smoothstep:
  // at most 1.5 / (2 r) per mm) and without a jump.
  float prev = weight_of(blend_weights(table, 1, {0, 0, 300.0f - 1.5f * r}), 1);
  REQUIRE(prev == 0.0f);
  const float h = 0.1f;
  for (float t = -1.5f * r + h; t <= 1.5f * r; t += h) {
    const float w = weight_of(blend_weights(table, 1, {0, 0, 300.0f + t}), 1);
    REQUIRE(w >= prev - 1e-6f);
    REQUIRE(w - prev <= 1.5f / (2.0f * r) * h * 1.01f + 1e-6f);
    prev = w;
  }
  REQUIRE(prev == 1.0f);
}

TEST_CASE("blend weights stay with the owner far from the bone axis and far along the child bone",
          "[rig][weights]") {
  const Skeleton sk = chain();
  const auto table = joint_geometry(sk);
  // Beside the joint, beyond the radial fade: the parent-owned point keeps its owner only.
  const JointWeights beside = blend_weights(table, 0, {table[1].fade.y + 1.0f, 0.0f, 300.0f});
  REQUIRE(beside.count == 1);
  REQUIRE(beside.joints[0] == 0);
  // A parent-owned point level with the middle of the child bone (trunk beside the arm): no child weight.
  const JointWeights along = blend_weights(table, 0, {30.0f, 0.0f, 450.0f});
  REQUIRE(weight_of(along, 1) == 0.0f);
  // Inside the zone near the axis both joints take part.
  const JointWeights inside = blend_weights(table, 1, {0.0f, 0.0f, 300.0f});
  REQUIRE(std::abs(weight_of(inside, 0) - 0.5f) < 1e-5f);
  REQUIRE(std::abs(weight_of(inside, 1) - 0.5f) < 1e-5f);
}

TEST_CASE("quantized weights are multiples of 1/255 summing to one", "[rig][weights]") {
  JointWeights w;
  w.count = 3;
  w.joints = {4, 2, 9, 0};
  w.weights = {0.5013f, 0.3321f, 0.1666f, 0.0f};
  quantize_weights(w);
  REQUIRE(w.count == 3);
  int total = 0;
  for (int i = 0; i < w.count; ++i) {
    const float q = w.weights[size_t(i)] * 255.0f;
    REQUIRE(std::abs(q - std::round(q)) < 1e-4f);
    total += int(std::lround(q));
  }
  REQUIRE(total == 255);
  REQUIRE(w.joints[0] == 4);
}

TEST_CASE("propagation does not step out of skin into the other side", "[rig][ownership]") {
  // Two interiors side by side (x < 10 and x > 10) separated by two skin sheets (x = 9 and x = 10), joined
  // at the top (z >= 16) by body voxels. Seeds: owner 1 at the left bottom, owner 2 at the right top.
  DenseClasses g;
  g.dims = {22, 6, 22};
  g.cls.assign(size_t(g.dims.x) * g.dims.y * g.dims.z, kAir);
  std::vector<uint8_t> owner(g.cls.size(), kNoOwner);
  for (int z = 1; z < 21; ++z)
    for (int y = 1; y < 5; ++y)
      for (int x = 1; x < 21; ++x) g.cls[g.index(x, y, z)] = (z < 16 && (x == 9 || x == 10)) ? kSkin : kBody;
  owner[g.index(3, 2, 2)] = 1;
  owner[g.index(18, 2, 18)] = 2;
  const size_t reached = propagate_owners(g, owner);
  REQUIRE(reached == size_t(20 * 4 * 20));
  // Right-side voxels low down are nearer to seed 1 in straight line but are reached only over the top.
  REQUIRE(owner[g.index(12, 2, 2)] == 2);
  REQUIRE(owner[g.index(4, 2, 3)] == 1);
  // Each skin sheet takes its own side's owner.
  REQUIRE(owner[g.index(9, 2, 4)] == 1);
  REQUIRE(owner[g.index(10, 2, 4)] == 2);
}

namespace {

// A trunk (|x| < 40, |y| < 60, 0 < z < 400) and an arm (|x| < 20, 60 < y < 100, 100 < z < 400) that
// touches it along y = 60 with skin on both sides of the contact, joined at the shoulder (z > 400).
uint8_t toy_label(const glm::dvec3& p) {
  auto in_trunk = [](const glm::dvec3& q) { return std::abs(q.x) < 40 && std::abs(q.y) < 60 && q.z > 0 && q.z < 440; };
  auto in_arm = [](const glm::dvec3& q) { return std::abs(q.x) < 20 && q.y > 60 && q.y < 100 && q.z > 100 && q.z < 440; };
  auto in_body = [&](const glm::dvec3& q) { return in_trunk(q) || in_arm(q) || (std::abs(q.x) < 20 && q.y > 0 && q.y < 100 && q.z > 400 && q.z < 440); };
  if (!in_body(p)) return 0;
  for (const glm::dvec3& d : {glm::dvec3(3, 0, 0), glm::dvec3(-3, 0, 0), glm::dvec3(0, 3, 0), glm::dvec3(0, -3, 0),
                              glm::dvec3(0, 0, 3), glm::dvec3(0, 0, -3)})
    if (!in_body(p + d)) return kSkinDry;
  if (p.z > 100 && p.z < 395 && std::abs(p.x) < 20 && p.y > 56 && p.y < 64) return kSkinDry;  // the contact
  if (std::abs(p.x) < 8 && std::abs(p.y) < 8 && p.z > 10 && p.z < 420) return kBoneCortical;   // spine
  if (std::abs(p.x) < 6 && std::abs(p.y - 80) < 6 && p.z > 120 && p.z < 410) return kBoneCortical;  // arm bones
  return 180;  // muscle
}

}  // namespace

TEST_CASE("an arm touching the trunk is not glued to it", "[rig][ownership]") {
  const double vox = 2.0;
  SliceStackGeometry geo{70, 90, 235, vox, {-70, -70, -10}};
  auto body = LabelVolume::from_slices(geo, [&](int k, uint8_t* out) -> Status {
    for (int j = 0; j < geo.height; ++j)
      for (int i = 0; i < geo.width; ++i)
        out[size_t(j) * geo.width + i] = toy_label(geo.origin_mm + vox * glm::dvec3(i, j, k));
    return ok_status();
  });
  REQUIRE(body.ok());
  const Skeleton sk = test::make_skeleton({{"pelvis", -1, {0, 0, 20}},
                                           {"chest", 0, {0, 0, 300}},
                                           {"upper_arm", 1, {0, 80, 410}},
                                           {"forearm", 2, {0, 80, 260}},
                                           {"hand", 3, {0, 80, 130}}});
  auto field = OwnershipField::build(*body, sk);
  REQUIRE(field.ok());
  const glm::dvec3 trunk_near(0, 52, 200), arm_near(0, 68, 200);
  // Without the barrier the trunk point would go to the arm: the nearest bone segment is the arm's.
  const auto segs = bone_segments(sk);
  REQUIRE(segs[size_t(nearest_segment(segs, trunk_near))].joint >= 2);
  for (double z = 130; z <= 380; z += 10) {
    for (double y : {46.0, 50.0, 54.0}) {
      INFO("trunk voxel y " << y << " z " << z);
      const int o = field->owner_at_world({0, y, z});
      REQUIRE((o == 0 || o == 1));
      if (z > 330) continue;  // the shoulder's blend zone reaches the trunk's top (t < 2 r below the shoulder)
      REQUIRE(weight_of(field->weights_at({0, y, z}), 2) + weight_of(field->weights_at({0, y, z}), 3) +
                  weight_of(field->weights_at({0, y, z}), 4) == 0.0f);
    }
    for (double y : {66.0, 70.0, 80.0}) {
      INFO("arm voxel y " << y << " z " << z);
      const int o = field->owner_at_world({0, y, z});
      REQUIRE(o >= 2);
    }
  }
  REQUIRE(field->owner_at_world(trunk_near) <= 1);
  REQUIRE(field->owner_at_world(trunk_near) >= 0);
  REQUIRE(field->owner_at_world(arm_near) >= 2);
  REQUIRE(field->owner_at_world({0, 200, 200}) == -1);
}

TEST_CASE("ownership of the phantom at 4 mm: every body voxel owned, limbs by their own bones",
          "[rig][ownership]") {
  auto body = make_phantom({.voxel_mm = 4.0});
  REQUIRE(body.ok());
  auto rig = make_phantom_rig();
  REQUIRE(rig.ok());
  auto field = OwnershipField::build(*body, rig->skeleton);
  REQUIRE(field.ok());
  const IndexBox box = body->active_bbox();
  uint64_t body_voxels = 0, unowned = 0;
  for (int k = box.min.z; k <= box.max.z; ++k)
    for (int j = box.min.y; j <= box.max.y; ++j)
      for (int i = box.min.x; i <= box.max.x; ++i) {
        if (body->label_at({i, j, k}) == 0) continue;
        ++body_voxels;
        if (field->owner_at_world(body->index_to_world(glm::dvec3(i, j, k))) < 0) ++unowned;
      }
  REQUIRE(body_voxels == body->active_voxels());
  REQUIRE(unowned == 0);
  const Skeleton& sk = rig->skeleton;
  const auto world = sk.rest_world();
  auto head = [&](const char* name) { return glm::dvec3(world[size_t(sk.find(name))][3]); };
  auto owner_name = [&](const glm::dvec3& p) {
    const int o = field->owner_at_world(p);
    return o < 0 ? std::string("-") : sk.joints[size_t(o)].name;
  };
  for (const char* side : {".L", ".R"}) {
    const std::string s(side);
    const glm::dvec3 palm = 0.5 * (head(("hand" + s).c_str()) + head(("hand_end" + s).c_str()));
    const std::string hand_owner = owner_name(palm);
    INFO("palm owner " << hand_owner);
    REQUIRE((hand_owner == "hand" + s || hand_owner == "hand_end" + s || hand_owner == "forearm" + s));
    const glm::dvec3 mid_forearm = 0.5 * (head(("forearm" + s).c_str()) + head(("hand" + s).c_str()));
    REQUIRE(owner_name(mid_forearm) == "forearm" + s);
    const glm::dvec3 mid_upper = 0.5 * (head(("upper_arm" + s).c_str()) + head(("forearm" + s).c_str()));
    REQUIRE(owner_name(mid_upper) == "upper_arm" + s);
    const glm::dvec3 mid_thigh = 0.5 * (head(("thigh" + s).c_str()) + head(("shin" + s).c_str()));
    REQUIRE(owner_name(mid_thigh) == "thigh" + s);
    const glm::dvec3 mid_shin = 0.5 * (head(("shin" + s).c_str()) + head(("foot" + s).c_str()));
    REQUIRE(owner_name(mid_shin) == "shin" + s);
  }
  const std::string head_owner = owner_name(0.5 * (head("head") + head("head_end")));
  REQUIRE((head_owner == "head" || head_owner == "head_end" || head_owner == "neck"));
}
