// BodyScene: marching-cubes skin and tissue meshes of a body, decimated for display and uploaded.
#include "sonovox/render/body_scene.h"

#include <algorithm>

#include "sonovox/mesh/marching_cubes.h"

namespace sonovox::render {

bool default_layer_visible(const std::string& name) {
  static const char* const kHidden[] = {"SkinDry", "SkinWet", "Fat", "Muscle", "Fascia", "ITBand", "Tendon", "Dura",
                                        "CerebroSpinalFluid", "InternalAir", "Nerve", "BloodVessel", "Lymph"};
  for (const char* h : kHidden) {
    if (name == h) return false;
  }
  return !(name.size() > 8 && name.compare(name.size() - 8, 8, "Internal") == 0);
}

Result<BodyScene> BodyScene::create(gpu::Context& ctx, const LabelVolume& body, const BodySceneDesc& desc) {
  BodyScene s;
  auto mesh = [&](const LayerSelection& sel) -> Result<MeshSet> {
    return desc.cpu ? marching_cubes_cpu(body, {.selection = sel}) : marching_cubes_gpu(ctx, body, {.selection = sel});
  };
  auto skin = mesh(LayerSelection::skin_only());
  if (!skin) return skin.error();
  if (skin->layers.empty() || skin->layers[0].triangle_count() == 0) {
    return fail(ErrorCode::InvalidArgument, "BodyScene: the body has no skin surface (no non-air voxels)");
  }
  const SurfaceMesh& full = skin->layers[0];
  s.full_skin_triangles_ = full.triangle_count();
  s.lo_ = glm::dvec3(full.positions_mm[0]);
  s.hi_ = s.lo_;
  for (const glm::vec3& p : full.positions_mm) {
    s.lo_ = glm::min(s.lo_, glm::dvec3(p));
    s.hi_ = glm::max(s.hi_, glm::dvec3(p));
  }
  s.skin_rest_ = decimate_clustered(full, cell_for_triangle_budget(full, desc.skin_triangle_budget));
  smooth_normals(s.skin_rest_.mesh, kDisplayNormalPasses);
  auto gm = GpuMesh::upload(ctx, s.skin_rest_.mesh);
  if (!gm) return gm.error();
  s.skin_ = std::move(*gm);
  if (desc.tissues) {
    auto set = mesh(LayerSelection::all_labels());
    if (!set) return set.error();
    name_layers(*set, body.tissues());
    for (const SurfaceMesh& layer : set->layers) {
      if (layer.triangle_count() == 0) continue;
      DecimatedMesh d = decimate_clustered(layer, cell_for_triangle_budget(layer, desc.tissue_triangle_budget));
      if (d.mesh.triangle_count() == 0) continue;
      smooth_normals(d.mesh, kDisplayNormalPasses);
      auto lm = GpuMesh::upload(ctx, d.mesh);
      if (!lm) return lm.error();
      BodyLayer bl;
      bl.label = layer.label;
      bl.name = layer.name;
      bl.color = glm::vec3(layer.color_rgb[0], layer.color_rgb[1], layer.color_rgb[2]) / 255.0f;
      bl.visible = default_layer_visible(bl.name);
      bl.mesh = std::move(*lm);
      bl.rest = d.mesh;
      s.layers_.push_back(std::move(bl));
    }
  }
  return s;
}

void BodyScene::fill(Scene& scene, const MeshView* skin_override) const {
  scene.skin = skin_override ? *skin_override : skin_.view();
  scene.tissues.clear();
  for (const BodyLayer& l : layers_) scene.tissues.push_back({l.mesh.view(), l.color, l.visible});
}

}  // namespace sonovox::render
