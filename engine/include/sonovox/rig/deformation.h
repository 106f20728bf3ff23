#pragma once
// Deformation: what a pose and a breathing phase do to the rest-pose body.
//
// A rest point q moves in two steps:
//   1. breathing inside the rest frame: b = q + breath_offset(deformation, q) (organs slide caudally, the
//      chest wall expands; zero outside the trunk, smooth everywhere);
//   2. linear blend skinning: posed = sum_j w_j(q) * skinning[j] * b, with the weights of the rest point q
//      (engine/rig/weights.h).
// The seed's breathing (chest bone scale, inverse scale on its children) is folded into the skinning
// matrices when BreathModel::BoneScale is chosen.
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sonovox/rig/rig_layout.h"
#include "sonovox/result.h"
#include "sonovox/rig/pose.h"
#include "sonovox/rig/skeleton.h"

namespace sonovox {

enum class BreathModel {
  None,        // no breathing
  BoneScale,   // the seed's: chest bone scale oscillates, children get the inverse scale
  OrganMotion, // default: smooth field — chest wall out, diaphragm/liver/kidneys/spleen move along -z
};

struct BreathState {
  double phase = 0.0;  // 0..1 over one cycle; inhalation amount = 0.5 - 0.5 cos(2 pi phase): 0 at 0, full at 0.5
  BreathModel model = BreathModel::OrganMotion;
  double amount() const;  // inhalation 0..1 from phase
};

// The rest-space breathing field at one phase (parameters resolved from BreathingDesc + skeleton).
//
// Shape of the field (engine/rig/deformation.cpp; smoothstep fades, so it is C1 everywhere):
//  - caudal shift dz = -organ_shift_mm * amount * h(z) * w(rho): h rises from 0 at pelvis_z to 1 at
//    pelvis_z + 0.4 (diaphragm_z - pelvis_z), stays 1 up to the diaphragm and falls to 0 at top_z (the
//    lungs stretch); w is 1 near the trunk's axis and 0 from rho = 0.85 outward (the wall and skin stay).
//  - chest wall expansion (dx, dy) = chest_expansion_mm * amount * g(z) * c(rho) * (phi(u), v): g rises
//    over the upper abdomen to 1 at the diaphragm, falls to 0 at top_z; c is 1 inside rho = 0.75 and 0 from
//    rho = 1 (the trunk's outline: arms resting on it stay put); phi keeps the back (u < -0.5) still.
//  Here u = (x - axis.x) / half_depth, v = (y - axis.y) / half_width, rho = |(u, v)|. Zero outside the
//  trunk ellipse, below pelvis_z and above top_z; max |d offset / d q| stays well below 1, so
//  q = p - offset(q) converges by fixed-point iteration.
struct BreathField {
  double amount = 0.0;              // 0 = exhaled, 1 = full breath; 0 disables the field
  double organ_shift_mm = 0.0;
  double chest_expansion_mm = 0.0;
  double diaphragm_z_mm = 0.0;
  double pelvis_z_mm = 0.0;
  double top_z_mm = 0.0;                // base of the neck: nothing moves above
  glm::dvec3 trunk_axis_point_mm{0.0};  // a point on the trunk's long axis (x, y used)
  double trunk_radius_mm = 150.0;       // lateral extent of the moving region (half width, y)
  double trunk_half_depth_mm = 110.0;   // anterior-posterior half extent (x)
};

struct Deformation {
  std::vector<glm::dmat4> skinning;  // per joint: rest world -> posed world (posed_world * inverse_bind)
  BreathField breath;
};

// Validates the pose against the skeleton (check_pose) and the phase (finite, any value wraps to 0..1).
Result<Deformation> evaluate_deformation(const Rig& rig, const Pose& pose, const BreathState& breath = {});

// Step 1 above: the breathing displacement (mm) of rest point q. Mirrored in shaders/rig_breath.glsl.
glm::dvec3 breath_offset(const BreathField& field, const glm::dvec3& q_mm);

// The field's parameters at one amount (0..1), resolved from the rig's BreathingDesc; heights and the trunk
// ellipse that the description leaves 0 come from the joints (chest, neck, spine_lower, upper_arm.L/R,
// thigh.L/R). InvalidArgument when they are needed and the joints are missing.
Result<BreathField> make_breath_field(const Rig& rig, double amount);

// The field for shaders/rig_breath.glsl (struct RigBreathGpu in shaders/rig_shared.h).
gpu::shader::RigBreathGpu to_gpu(const BreathField& field);

}  // namespace sonovox
