#pragma once
// PosedScene: a BodyScene's display meshes skinned by the rig, so the 3D view shows the posed, breathing
// body. A BodyScene made from the posed body's display body (BodySceneDesc::display, what the hosts do)
// gives each vertex of the skin and of every layer its owner's weights, diffused over the mesh
// (smooth_influences), so no triangle spans a contact the pose opens. Otherwise the decimated skin takes
// the influences of the nearest vertex of the rig's rest skin (PosedBody::skin()) and every tissue layer
// the ownership field's weights at its rest vertices (OwnershipField::weights_at). Both are skinned with
// GpuSkinner (all tissue layers in one dispatch, sharing one posed vertex buffer) and drawn straight from
// GpuSkinner::posed_vertices().
//
//   auto posed_scene = PosedScene::create(ctx, body_scene, posed_body);
//   posed_scene->update(ctx, posed_body.deformation());     // or record(cmd, ...) inside a frame
//   posed_scene->fill(body_scene, scene);                   // posed skin + visible posed tissue layers
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/render/body_scene.h"
#include "sonovox/render/renderer.h"
#include "sonovox/result.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/rig/skinning.h"

namespace sonovox::render {

struct PosedSceneDesc {
  bool tissues = true;  // skin the tissue layers too (else fill() leaves them out)
  SkinningMethod method = SkinningMethod::LinearBlend;
};

class PosedScene {
 public:
  // The BodyScene and PosedBody must describe the same body; both must outlive the PosedScene.
  static Result<PosedScene> create(gpu::Context& ctx, const BodyScene& meshes, PosedBody& posed,
                                   const PosedSceneDesc& desc = {});
  PosedScene(PosedScene&&) noexcept;
  PosedScene& operator=(PosedScene&&) noexcept;
  ~PosedScene();

  // Records the skinning dispatches and a barrier that makes the posed vertices visible to the
  // renderer's vertex shader (call before Renderer::record in the same command buffer).
  Status record(VkCommandBuffer cmd, const Deformation& deformation);
  // Records, submits and waits (headless use).
  Status update(gpu::Context& ctx, const Deformation& deformation);

  // scene.skin = the posed display skin; scene.tissues = the posed layers (visibility from `meshes`).
  void fill(const BodyScene& meshes, Scene& scene) const;
  // The posed display skin's bounding box (reads the posed vertices back; after update()).
  Status posed_bounds(glm::dvec3& lo_mm, glm::dvec3& hi_mm) const;
  // The posed display skin's vertices (read back; after update()), in the order of the BodyScene's skin.
  Result<std::vector<glm::vec3>> posed_skin_positions() const;
  bool skins_tissues() const;
  uint32_t skin_vertex_count() const;

  struct Impl;

 private:
  explicit PosedScene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

namespace internal {
// Per query point, the influences of the nearest vertex of `source` (uniform-grid search).
SkinInfluences nearest_vertex_influences(const SkinnedMesh& source, const std::vector<glm::vec3>& points_mm);
// Influences from the ownership field's weights at each point; a point on air takes the first owned
// neighbour up to two field voxels away, else the root joint.
SkinInfluences field_influences(const OwnershipField& field, const std::vector<glm::vec3>& points_mm);
}  // namespace internal

}  // namespace sonovox::render
