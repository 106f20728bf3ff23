#pragma once
// The display body: the rest body cut open wherever two parts that the rig moves independently touch, so
// the display meshes (skin and tissue layers) of a posed body never stretch a triangle across a gap
// that a pose opens (an arm lifted off the chest, a hand off the groin, the thighs apart).
//
// Two body voxels are a *contact* when they are neighbours (26) and their owners in the ownership field
// are neither the same bone, nor parent and child, nor both bones of the trunk chain (root, spine, chest,
// neck, head, clavicles: heads near the midline all the way up; they bend together): an arm resting on the chest, a hand on the groin, the
// thighs, and also where the upper arm's flesh meets the chest's under the shoulder (no blend zone joins
// those two bones, so a surface across them would stretch without bound as the arm lifts). Of every
// contact pair the voxel of the part deeper in the skeleton (a tie: the higher joint index) becomes air,
// which leaves at least one voxel of air between the two parts: no marching-cubes cube has corners of
// both, so each part's surface closes on its own, joined to the rest only through parent-child
// neighbours (where the joints' blend zones keep the skinning continuous).
//
//   auto display = DisplayBody::create(body, posed.field());
//   auto skin = marching_cubes_cpu(display->volume(), {.selection = LayerSelection::skin_only()});
//   SkinnedMesh s{skin->layers[0], display->influences(skin->layers[0])};
#include <cstdint>
#include <memory>
#include <vector>

#include "sonovox/mesh/surface_mesh.h"
#include "sonovox/result.h"
#include "sonovox/rig/skeleton.h"
#include "sonovox/rig/weights.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

struct ContactCutStats {
  uint64_t contact_pairs = 0;   // neighbour pairs found to be contacts
  uint64_t removed_voxels = 0;  // voxels set to air
};

class DisplayBody {
 public:
  // `field` must be the ownership field of `body` (and outlive the DisplayBody).
  static Result<DisplayBody> create(const LabelVolume& body, const OwnershipField& field);
  DisplayBody(DisplayBody&&) noexcept;
  DisplayBody& operator=(DisplayBody&&) noexcept;
  ~DisplayBody();

  const LabelVolume& volume() const;  // the cut body (same world frame, tissue table and voxel size)
  const ContactCutStats& stats() const;
  // Per vertex of a marching-cubes mesh of volume() (mesh.label 0: the skin, else that tissue's layer):
  // the owner joint of the inside voxel nearest to the vertex (the inside corner of its cube edge), -1
  // where none is found within its cube.
  std::vector<int> vertex_owners(const SurfaceMesh& mesh) const;
  // Skin weights from those owners (OwnershipField::weights_for_owner at the vertex, quantised as
  // skin_weights() does); a vertex without an owner takes the field's weights at its position.
  SkinInfluences influences(const SurfaceMesh& mesh) const;
  SkinInfluences influences(const std::vector<int>& owners, const std::vector<glm::vec3>& positions_mm) const;

 private:
  struct Impl;
  explicit DisplayBody(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Skin weights diffused over a mesh's edges (Jacobi passes of 1-ring averaging, each vertex's four largest
// joints kept and renormalised, quantised as skin_weights()), so that where the blend zones of the
// ownership field leave a step (a clavicle-owned vertex near the shoulder already follows the arm, its
// chest-owned neighbour does not) the posed surface stretches gradually instead of one edge taking the
// whole step. The passes are (radius_mm / median edge)^2, at most kMaxWeightPasses; parts the display
// body cut apart share no edge, so no weight crosses a contact.
void smooth_influences(const SurfaceMesh& mesh, SkinInfluences& influences, double radius_mm);
inline constexpr double kDisplayWeightRadiusMm = 24.0;
inline constexpr int kMaxWeightPasses = 64;

}  // namespace sonovox
