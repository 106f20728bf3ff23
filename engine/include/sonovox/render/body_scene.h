#pragma once
// BodyScene: the meshes the 3D view shows for one body — the marching-cubes skin (optionally decimated to
// a display triangle budget) and one mesh per tissue layer — on the GPU, ready for a Scene.
//
//   auto body_scene = BodyScene::create(ctx, body, {.skin_triangle_budget = 400'000});
//   Scene s;  body_scene->fill(s);       // skin + visible tissue layers
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/render/mesh.h"
#include "sonovox/render/renderer.h"
#include "sonovox/result.h"
#include "sonovox/rig/display_body.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox::render {

struct BodySceneDesc {
  bool tissues = true;                  // mesh every tissue label too
  size_t skin_triangle_budget = 0;      // 0: the full marching-cubes skin; else decimated to about this
  size_t tissue_triangle_budget = 60'000;  // per tissue layer (0: full)
  bool cpu = false;                     // marching cubes on the CPU reference instead of the GPU
  // A posed body's display body (PosedBody::display()): the meshes are made from its cut volume, the
  // decimation keeps owners apart, and each display vertex records its owner for PosedScene. The body
  // passed to create() is then ignored.
  const DisplayBody* display = nullptr;
};

struct BodyLayer {
  uint8_t label = 0;
  std::string name;
  glm::vec3 color{0.8f};
  bool visible = true;
  GpuMesh mesh;
  SurfaceMesh rest;  // the decimated rest-pose mesh `mesh` was uploaded from (PosedScene skins it)
  std::vector<int> owners;  // with a display body: per rest vertex, its owner joint (-1: none)
};

// Whether a tissue layer is shown by default under a see-through skin: the body wall and fillers (skin,
// fat, muscle, fascia, tendons, dura, CSF, nerves) and lumen layers ("...Internal", internal air) are
// hidden so the organs show.
bool default_layer_visible(const std::string& tissue_name);

class BodyScene {
 public:
  static Result<BodyScene> create(gpu::Context& ctx, const LabelVolume& body, const BodySceneDesc& desc = {});

  // The display skin in rest pose (the mesh the GPU skin was made from) and, per display vertex, the
  // vertex of the full marching-cubes skin it stands for (weights of the full mesh carry over).
  const DecimatedMesh& skin_rest() const { return skin_rest_; }
  // Made from a display body: per display skin vertex its owner joint (else empty).
  const std::vector<int>& skin_owners() const { return skin_owners_; }
  const DisplayBody* display() const { return display_; }
  const GpuMesh& skin() const { return skin_; }
  std::vector<BodyLayer>& layers() { return layers_; }
  const std::vector<BodyLayer>& layers() const { return layers_; }
  glm::dvec3 bbox_min_mm() const { return lo_; }
  glm::dvec3 bbox_max_mm() const { return hi_; }
  size_t full_skin_triangles() const { return full_skin_triangles_; }

  // Sets scene.skin (to `skin_override` when given, e.g. the rig's posed buffer) and scene.tissues.
  void fill(Scene& scene, const MeshView* skin_override = nullptr) const;

 private:
  DecimatedMesh skin_rest_;
  std::vector<int> skin_owners_;
  const DisplayBody* display_ = nullptr;
  GpuMesh skin_;
  std::vector<BodyLayer> layers_;
  glm::dvec3 lo_{0.0}, hi_{0.0};
  size_t full_skin_triangles_ = 0;
};

}  // namespace sonovox::render
