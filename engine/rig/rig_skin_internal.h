#pragma once
// Private pieces of the automatic weights and the skinning (ownership.cpp, weights.cpp, skinning_*.cpp),
// reachable from tests/rig.
#include <cstdint>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/rig/rig_layout.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/skeleton.h"
#include "sonovox/rig/weights.h"

namespace sonovox {

struct OwnershipField::Impl {
  Skeleton skeleton;
  LabelVolume owners;                             // joint + 1, kNoOwner outside the body
  std::vector<gpu::shader::RigJointGpu> geometry;  // blend geometry (matrices identity): weights_for_owner reads it
};

namespace rig_internal {

// AustinMan gray values (assets/tissues.tsv).
inline constexpr uint8_t kBoneCortical = 84, kBoneMarrow = 92, kCartilage = 112, kTooth = 172, kSkinDry = 204;
inline bool is_bone_label(uint8_t l) { return l == kBoneCortical || l == kBoneMarrow || l == kCartilage || l == kTooth; }

// A bone segment owned by `joint`: from its head to a child's head; for a leaf a short stub (half the parent
// bone) continuing the parent's direction; a lone root is a point.
struct Segment {
  glm::dvec3 a{0.0}, b{0.0};
  int joint = 0;
  // Seeding reach: distances to axial segments (both ends near the body's midline: pelvis, spine, chest,
  // neck, head) count 1/kAxialSeedReach as much, so the ribs, pelvis and scapulae stay with the trunk even
  // where a hanging arm's bone is nearer to them than the spine (the arm would otherwise carry them off).
  double seed_reach = 1.0;
  // A bone voxel whose seed_segment is farther than this (kSeedRadii x the joint's radius) seeds nothing:
  // the propagation through the inside gives it the owner of the nearest seed instead.
  double reach_mm = 0.0;
};
inline constexpr double kAxialSeedReach = 3.0;
// |y - root y| below this at both ends, and at the head of every joint from the root down: axial (so a
// hand or finger stub that crosses the midline is not).
inline constexpr double kAxialMidlineMm = 60.0;
inline constexpr double kSeedRadii = 2.0;
// Per joint: on the trunk chain (its head and every head above it within kAxialMidlineMm of the root's
// midline: pelvis, spine, chest, neck, head, clavicles).
std::vector<bool> trunk_chain(const Skeleton& skeleton);
// Index of the segment nearest to bone voxel p by distance / seed_reach.
int seed_segment(const std::vector<Segment>& segments, const glm::dvec3& p);
std::vector<Segment> bone_segments(const Skeleton& skeleton);
// Index into `segments` of the one nearest to p (ties: the first).
int nearest_segment(const std::vector<Segment>& segments, const glm::dvec3& p);
double segment_distance(const Segment& s, const glm::dvec3& p);

// Voxel classes of the dense propagation grid.
enum : uint8_t { kAir = 0, kBody = 1, kBone = 2, kSkin = 3 };

// A dense box of voxel classes: index = x + dims.x * (y + dims.y * z).
struct DenseClasses {
  glm::ivec3 dims{0};
  std::vector<uint8_t> cls;
  size_t index(int x, int y, int z) const { return size_t(x) + size_t(dims.x) * (size_t(y) + size_t(dims.y) * size_t(z)); }
};

// Multi-source geodesic propagation of owners (26 neighbours, Euclidean step costs in tenths of a voxel,
// Dial's bucket queue). `owner` holds joint + 1 for seeds (bone voxels), 0 elsewhere; on return every
// body, bone or skin voxel reachable from a seed has an owner. The inside is filled first without
// entering skin, so two body parts whose skins touch do not leak into each other; then each skin voxel
// takes the owner of the inside voxel nearest to it through skin (its own side of a contact). Returns how
// many voxels were reached (seeds included).
size_t propagate_owners(const DenseClasses& grid, std::vector<uint8_t>& owner);

// Blend geometry of every joint (matrices left identity): head, bone axis, blend half-width, radial fade.
std::vector<gpu::shader::RigJointGpu> joint_geometry(const Skeleton& skeleton);
// weights_for_owner on a geometry table; the C++ twin of svx_rig_weights (shaders/rig_weights.glsl),
// computed in float as the shader does.
JointWeights blend_weights(const std::vector<gpu::shader::RigJointGpu>& table, int owner, const glm::vec3& p_mm);

// Fills the pose part of a joint table (skinning, inverse, DQ) from the deformation (one matrix per entry).
void set_pose(std::vector<gpu::shader::RigJointGpu>& table, const Deformation& deformation);

// Weights rounded to multiples of 1/255 that still sum to exactly 1 (what the GPU skinner stores).
void quantize_weights(JointWeights& w);

// Dual quaternion of a rigid transform and the rest of the matrix: A = R * S (3x3), so that
// M p = R (S p) + t.
struct DualQuat {
  glm::dquat real{1, 0, 0, 0};
  glm::dquat dual{0, 0, 0, 0};
};
struct DqParts {
  DualQuat dq;
  glm::dmat3 scale{1.0};  // S = R^T A
};
DqParts decompose_for_dq(const glm::dmat4& m);
glm::dvec3 dq_transform(const DualQuat& dq, const glm::dvec3& p);

// A vertex's influences with weight > 0, the largest first (the DQ pivot; CPU and GPU order them alike).
JointWeights vertex_influence(const SkinInfluences& influences, size_t vertex);

// Octahedral normal packing (2 x snorm16 in one uint), as shaders/rig_skin.comp unpacks it.
uint32_t pack_normal_oct(const glm::vec3& n);
glm::vec3 unpack_normal_oct(uint32_t packed);

// svx_rig_weights() on the GPU (shaders/rig_test_weights.comp) at points (xyz, w = owner joint): the test
// hook that compares the GLSL with blend_weights().
Result<std::vector<JointWeights>> weights_gpu(gpu::Context& ctx, const std::vector<gpu::shader::RigJointGpu>& table,
                                              const std::vector<glm::vec4>& points_owner);

}  // namespace rig_internal
}  // namespace sonovox
