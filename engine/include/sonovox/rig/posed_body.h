#pragma once
// PosedBody: everything a host needs to show a posed, breathing body — the rig, the rest-pose ownership
// field (automatic weights), the skinned skin mesh, the current deformation and a posed -> rest mapper.
// The CLI (slice, scan, pose), the simulator and the C ABI all go through it.
//
//   auto posed = PosedBody::create(body, *load_rig_spec("phantom"));
//   posed->set_pose(*load_pose("assets/poses/arms_raised_90.json"), {.phase = 0.5});
//   auto mapper = posed->mapper(MappingMode::Inverse);
#include <memory>
#include <string>

#include "sonovox/result.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/display_body.h"
#include "sonovox/rig/mapping.h"
#include "sonovox/rig/pose.h"
#include "sonovox/rig/skeleton.h"
#include "sonovox/rig/weights.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

// A rig by path (.gltf/.glb), or "phantom": the built-in phantom's rig (assets/rigs/phantom.gltf, embedded).
Result<Rig> load_rig_spec(const std::string& spec);
// A pose by path, or a name of the shipped poses ("rest", "arms_raised_90", ...; assets/poses, embedded).
Result<Pose> load_pose_spec(const std::string& spec);

struct PosedBodyOptions {
  OwnershipOptions ownership;
  InverseOptions inverse;
};

class PosedBody {
 public:
  // The body must outlive the PosedBody.
  static Result<PosedBody> create(const LabelVolume& body, Rig rig, const PosedBodyOptions& options = {});
  PosedBody(PosedBody&&) noexcept;
  PosedBody& operator=(PosedBody&&) noexcept;
  ~PosedBody();

  Status set_pose(const Pose& pose, const BreathState& breath = {});
  const Pose& pose() const;
  const BreathState& breath() const;
  const Deformation& deformation() const;

  const LabelVolume& body() const;
  const Rig& rig() const;
  const OwnershipField& field() const;
  // The rest skin with weights: the rig's own skinned mesh when it has one, else the marching-cubes skin
  // of the body with automatic weights (built on first use).
  Result<const SkinnedMesh*> skin();
  // The body cut open at its contacts for display (DisplayBody; built on first use): the display meshes
  // of the skin and the tissue layers are made from it so a pose never stretches them across a contact.
  Result<const DisplayBody*> display();
  // A mapper for the current deformation (hull builds its colliders from the posed skin).
  Result<RestMapper> mapper(MappingMode mode);

  struct Impl;

 private:
  explicit PosedBody(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The rest display meshes of a posed body, as `sonovox pose` exports them: [0] the skin (the rig's own
// skinned mesh when it has one, else the marching-cubes skin of the display body), then, with `tissues`,
// one mesh per tissue layer of the display body; marching cubes on the CPU, weights from each vertex's
// owner (DisplayBody::influences). Skin them with skin_cpu / GpuSkinner for any pose.
Result<std::vector<SkinnedMesh>> display_layers(PosedBody& posed, bool tissues);

}  // namespace sonovox
