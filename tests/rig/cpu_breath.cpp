// Breathing: the seed's bone scale (chest grows, head and arms do not) and the organ-motion field.
#include <cmath>

#include <catch2/catch_test_macros.hpp>

#include "rig_core_test_util.h"
#include "sonovox/rig/deformation.h"

using namespace sonovox;

namespace {

glm::dvec3 apply(const glm::dmat4& m, const glm::dvec3& p) { return glm::dvec3(m * glm::dvec4(p, 1)); }
double cbrt_det(const glm::dmat4& m) { return std::cbrt(glm::determinant(glm::dmat3(m))); }

Rig phantom() {
  auto r = make_phantom_rig();
  REQUIRE(r.ok());
  return std::move(r).value();
}

glm::dvec3 joint(const Rig& rig, const char* name) {
  const int j = rig.skeleton.find(name);
  REQUIRE(j >= 0);
  return rig.skeleton.rest_position_mm(j);
}

}  // namespace

TEST_CASE("breath: BoneScale grows the chest by 1 + s at phase 0.5 and keeps head and arms their size", "[rig][breath]") {
  const Rig rig = phantom();
  const Skeleton& sk = rig.skeleton;
  const double s = rig.breathing.chest_scale;
  REQUIRE(s > 0);
  auto d0 = evaluate_deformation(rig, Pose{}, {0.0, BreathModel::BoneScale});
  auto d = evaluate_deformation(rig, Pose{}, {0.5, BreathModel::BoneScale});
  REQUIRE(d0.ok());
  REQUIRE(d.ok());
  for (const glm::dmat4& m : d0->skinning) REQUIRE(std::abs(cbrt_det(m) - 1.0) < 1e-12);  // exhaled: rest
  const int chest = sk.find("chest");
  REQUIRE(std::abs(cbrt_det(d->skinning[size_t(chest)]) - (1 + s)) < 1e-12);
  // The chest's origin stays; a point on the chest 100 mm above it moves to 100 (1 + s).
  const glm::dvec3 c = joint(rig, "chest");
  REQUIRE(glm::length(apply(d->skinning[size_t(chest)], c) - c) < 1e-9);
  REQUIRE(std::abs(apply(d->skinning[size_t(chest)], c + glm::dvec3(0, 0, 100)).z - (c.z + 100 * (1 + s))) < 1e-9);
  // Children of the chest: unscaled frames, origins carried by the grown chest (still attached).
  for (const char* name : {"neck", "clavicle.L", "clavicle.R"}) {
    const int j = sk.find(name);
    INFO(name);
    REQUIRE(std::abs(cbrt_det(d->skinning[size_t(j)]) - 1.0) < 1e-12);
    const glm::dvec3 rest = joint(rig, name);
    const glm::dvec3 expected = c + (1 + s) * (rest - c);
    REQUIRE(glm::length(apply(d->skinning[size_t(j)], rest) - expected) < 1e-9);
  }
  // Head and hands do not grow: distances between their joints and their children's are the rest ones.
  const auto posed = [&](const char* name) { return apply(d->skinning[size_t(sk.find(name))], joint(rig, name)); };
  for (auto [a, b] : {std::pair{"head", "head_end"}, {"hand.L", "hand_end.L"}, {"hand.R", "hand_end.R"},
                      {"upper_arm.L", "forearm.L"}, {"forearm.R", "hand.R"}, {"neck", "head"}}) {
    INFO(a << " - " << b);
    REQUIRE(std::abs(glm::length(posed(a) - posed(b)) - glm::length(joint(rig, a) - joint(rig, b))) < 1e-9);
  }
  // The pelvis and legs are below the chest: untouched.
  for (const char* name : {"pelvis", "spine_upper", "thigh.L", "foot.R"}) {
    REQUIRE(std::abs(cbrt_det(d->skinning[size_t(sk.find(name))]) - 1.0) < 1e-12);
    REQUIRE(glm::length(posed(name) - joint(rig, name)) < 1e-9);
  }
  // BoneScale leaves the rest-space field off.
  REQUIRE(d->breath.amount == 0.0);
}

TEST_CASE("breath: the organ-motion field moves the liver caudally and leaves limbs, head and skin", "[rig][breath]") {
  const Rig rig = phantom();
  auto full = evaluate_deformation(rig, Pose{}, {0.5, BreathModel::OrganMotion});
  auto none = evaluate_deformation(rig, Pose{}, {0.0, BreathModel::OrganMotion});
  REQUIRE(full.ok());
  REQUIRE(none.ok());
  const BreathField& f = full->breath;
  REQUIRE(f.amount == 1.0);
  for (const glm::dmat4& m : full->skinning) REQUIRE(std::abs(cbrt_det(m) - 1.0) < 1e-12);  // no bone scale
  // Derived from the joints: the diaphragm between chest and neck, nothing above the neck.
  REQUIRE(f.pelvis_z_mm == joint(rig, "spine_lower").z);
  REQUIRE(f.top_z_mm == joint(rig, "neck").z);
  REQUIRE(f.diaphragm_z_mm > joint(rig, "chest").z);
  REQUIRE(f.diaphragm_z_mm < f.top_z_mm);
  // The phantom's liver (right lobe centre (8, -60, 1195)) and a kidney-level point move ~ -organ_shift.
  for (const glm::dvec3 p : {glm::dvec3(8, -60, 1195), glm::dvec3(0, -30, 1150), glm::dvec3(-20, 40, 1200)}) {
    const glm::dvec3 o = breath_offset(f, p);
    INFO(p.x << " " << p.y << " " << p.z << " -> " << o.z);
    REQUIRE(o.z < -0.8 * rig.breathing.organ_shift_mm);
    REQUIRE(o.z >= -rig.breathing.organ_shift_mm - 1e-12);
    REQUIRE(std::abs(o.x) + std::abs(o.y) < 0.5 * rig.breathing.chest_expansion_mm + 1e-9);
  }
  // Phase 0: no displacement anywhere.
  REQUIRE(glm::length(breath_offset(none->breath, {8, -60, 1195})) == 0.0);
  // Arms, legs, head, the bladder below the pelvis height and the abdominal skin: still.
  for (const char* name : {"forearm.L", "hand.R", "upper_arm.L", "shin.L", "thigh.R", "head", "head_end", "foot.L"}) {
    INFO(name);
    REQUIRE(glm::length(breath_offset(f, joint(rig, name))) == 0.0);
  }
  for (const glm::dvec3 p : {glm::dvec3(0, 0, 900), glm::dvec3(0, 0, 1550), glm::dvec3(0, 200, 1250), glm::dvec3(0, -230, 1200),
                             glm::dvec3(110, 0, 1100), glm::dvec3(-115, 0, 1250)}) {
    INFO(p.x << " " << p.y << " " << p.z);
    REQUIRE(glm::length(breath_offset(f, p)) < 1e-9);
  }
  // The chest wall above the diaphragm moves out: anterior +x, lateral +-y; the spine does not move out.
  const double zc = f.diaphragm_z_mm + 30;
  REQUIRE(breath_offset(f, {70, 0, zc}).x > 0.3 * rig.breathing.chest_expansion_mm);
  REQUIRE(breath_offset(f, {0, 100, zc}).y > 0.3 * rig.breathing.chest_expansion_mm);
  REQUIRE(breath_offset(f, {0, -100, zc}).y < -0.3 * rig.breathing.chest_expansion_mm);
  REQUIRE(std::abs(breath_offset(f, {-90, 0, zc}).x) < 1e-9);
  // Half way through inhalation the field is half as large (linear in amount).
  auto quarter = evaluate_deformation(rig, Pose{}, {0.25, BreathModel::OrganMotion});
  REQUIRE(std::abs(quarter->breath.amount - 0.5) < 1e-12);
  REQUIRE(std::abs(breath_offset(quarter->breath, {8, -60, 1195}).z - 0.5 * breath_offset(f, {8, -60, 1195}).z) < 1e-9);
}

TEST_CASE("breath: the field is smooth and mild, so q = p - offset(q) inverts it by fixed-point iteration", "[rig][breath]") {
  const Rig rig = phantom();
  auto d = evaluate_deformation(rig, Pose{}, {0.5, BreathModel::OrganMotion});
  REQUIRE(d.ok());
  const BreathField& f = d->breath;
  double max_norm = 0, max_jump = 0;
  const double h = 0.05;
  for (double z = f.pelvis_z_mm - 40; z <= f.top_z_mm + 40; z += 7) {
    for (double y = -200; y <= 200; y += 9) {
      for (double x = -150; x <= 150; x += 9) {
        const glm::dvec3 q(x, y, z);
        glm::dmat3 jac;
        for (int a = 0; a < 3; ++a) {
          glm::dvec3 e(0.0);
          e[a] = h;
          jac[a] = (breath_offset(f, q + e) - breath_offset(f, q - e)) / (2 * h);
        }
        // Spectral norm bound: sqrt of the largest eigenvalue of J^T J, by power iteration.
        const glm::dmat3 jtj = glm::transpose(jac) * jac;
        glm::dvec3 v(0.577, 0.577, 0.577);
        double lambda = 0;
        for (int it = 0; it < 30; ++it) {
          const glm::dvec3 w = jtj * v;
          lambda = glm::length(w);
          if (lambda < 1e-15) break;
          v = w / lambda;
        }
        max_norm = std::max(max_norm, std::sqrt(lambda));
        // C1: the gradient does not jump between neighbouring points a small step apart.
        const glm::dvec3 step(0.3, 0.3, 0.3);
        glm::dmat3 jac2;
        for (int a = 0; a < 3; ++a) {
          glm::dvec3 e(0.0);
          e[a] = h;
          jac2[a] = (breath_offset(f, q + step + e) - breath_offset(f, q + step - e)) / (2 * h);
        }
        for (int a = 0; a < 3; ++a) max_jump = std::max(max_jump, glm::length(jac2[a] - jac[a]));
      }
    }
  }
  INFO("max |d offset / d q| = " << max_norm << ", max gradient change over 0.5 mm = " << max_jump);
  REQUIRE(max_norm < 0.75);
  REQUIRE(max_jump < 0.1);
  // Fixed-point inversion: for posed p = q + offset(q), iterate q <- p - offset(q).
  for (const glm::dvec3 q : {glm::dvec3(8, -60, 1195), glm::dvec3(60, 90, 1300), glm::dvec3(-40, -120, 1120), glm::dvec3(90, 0, 1260)}) {
    const glm::dvec3 p = q + breath_offset(f, q);
    glm::dvec3 r = p;
    for (int it = 0; it < 25; ++it) r = p - breath_offset(f, r);
    REQUIRE(glm::length(r - q) < 1e-6);
  }
}

TEST_CASE("breath: explicit heights win, missing joints are an error, GPU words mirror the field", "[rig][breath]") {
  Rig rig = test::tiny_rig(false);
  auto f = make_breath_field(rig, 1.0);
  REQUIRE(f.ok());
  REQUIRE(f->diaphragm_z_mm == 1150);
  REQUIRE(f->pelvis_z_mm == 1010);
  REQUIRE(f->top_z_mm == 1290);
  REQUIRE(f->trunk_half_depth_mm == 100);
  REQUIRE(f->trunk_radius_mm == 140);
  REQUIRE(f->trunk_axis_point_mm.x == 3);
  rig.breathing.diaphragm_z_mm = 0;  // derive: the tiny rig has no 'chest'
  auto bad = make_breath_field(rig, 1.0);
  REQUIRE_FALSE(bad.ok());
  REQUIRE(bad.error().message.find("needs joint 'chest'") != std::string::npos);
  rig.breathing.diaphragm_z_mm = 1400;  // above top
  REQUIRE_FALSE(make_breath_field(rig, 1.0).ok());
  const auto g = to_gpu(*f);
  REQUIRE(g.trunk == glm::vec4(3, 0, 100, 140));
  REQUIRE(g.heights.x == 1010.0f);
  REQUIRE(g.heights.z == 1150.0f);
  REQUIRE(g.heights.w == 1290.0f);
  REQUIRE(g.amounts.x == float(rig.breathing.organ_shift_mm));
  REQUIRE(g.amounts.z == 1.0f);
  BreathField off = *f;
  off.amount = 0;
  REQUIRE(to_gpu(off).amounts.z == 0.0f);
}
