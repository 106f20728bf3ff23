#pragma once
// Automatic skin weights: the rest-pose ownership field and the blend weights it gives.
//
// The ownership field stores, for every body voxel of the rest pose, the bone (joint) that owns it: the
// labelled bone voxels are assigned to the nearest bone segment, then ownership spreads through the body
// from the bones outward (geodesic, inside the body) without crossing skin voxels, so an arm that touches
// the trunk stays the arm's. Weights at a point come from its owner and the joint geometry: 1 for the owner
// away from joints, a smooth blend with the parent (or child) inside a joint's blend zone. The same
// function runs in C++ (weights_at) and GLSL (shaders/rig_weights.glsl); tests compare them.
#include <array>
#include <cstdint>
#include <memory>

#include <glm/vec3.hpp>

#include <vector>

#include "sonovox/rig/rig_layout.h"
#include "sonovox/result.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/skeleton.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

inline constexpr uint8_t kNoOwner = 0;  // owner ids in the field are joint index + 1

struct JointWeights {
  std::array<uint16_t, 4> joints{};  // joint indices; unused entries have weight 0
  std::array<float, 4> weights{};    // >= 0, sum to 1 (all 0 outside the body)
  int count = 0;                     // entries in use
};

struct OwnershipOptions {
  // Build the field at this voxel size (mm); 0 = the body's own. Coarser fields are cheaper for 1 mm bodies.
  double voxel_mm = 0.0;
};

class OwnershipField {
 public:
  static Result<OwnershipField> build(const LabelVolume& body, const Skeleton& skeleton,
                                      const OwnershipOptions& options = {});
  OwnershipField(OwnershipField&&) noexcept;
  OwnershipField& operator=(OwnershipField&&) noexcept;
  ~OwnershipField();

  // The owners as a label volume: value = joint index + 1, kNoOwner outside the body. Upload it with
  // make_nano_grid() to sample it in GLSL through shaders/nano_labels.glsl.
  const LabelVolume& owners() const;
  int owner_at_world(const glm::dvec3& p_mm) const;  // joint index, -1 outside the body (nearest voxel)
  // The blend weights at rest point p (owner of the nearest voxel + joint geometry).
  JointWeights weights_at(const glm::dvec3& p_mm) const;
  // The same for a known owner (the GLSL function's exact counterpart).
  JointWeights weights_for_owner(int owner_joint, const glm::dvec3& p_mm) const;
  const Skeleton& skeleton() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  explicit OwnershipField(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The per-joint table svx_rig_weights() and the skinning shaders read (shaders/rig_shared.h
// RigJointGpu): the field's blend geometry plus the deformation's skinning matrices, their inverses and
// dual quaternions. deformation.skinning must have one matrix per joint of field.skeleton().
std::vector<gpu::shader::RigJointGpu> rig_joint_table(const OwnershipField& field, const Deformation& deformation);
// The same from a skeleton alone (no ownership field needed: the blend geometry depends on the joints only).
std::vector<gpu::shader::RigJointGpu> rig_joint_table(const Skeleton& skeleton, const Deformation& deformation);

// Weights for every vertex of a rest-pose skin mesh: each vertex takes the owner of the body voxel it
// lies on (searching a little inward along -normal when it falls on air). The weights are rounded to
// multiples of 1/255 (summing to exactly 1), the precision GpuSkinner stores, so skin_cpu() and the GPU
// agree exactly on them. An error names the first vertex that finds no owner within two field voxels.
Result<SkinInfluences> skin_weights(const SurfaceMesh& skin, const OwnershipField& field);

}  // namespace sonovox
