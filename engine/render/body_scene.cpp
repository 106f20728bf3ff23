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

namespace {

// The decimated mesh and, with a display body, each display vertex's owner (its representative's).
DecimatedMesh decimate_for_display(const SurfaceMesh& full, size_t budget, const DisplayBody* display,
                                   std::vector<int>& owners) {
  owners.clear();
  const std::vector<int> full_owners = display ? display->vertex_owners(full) : std::vector<int>{};
  DecimatedMesh d = decimate_clustered(full, cell_for_triangle_budget(full, budget), full_owners);
  if (display) {
    owners.resize(d.representative.size());
    for (size_t v = 0; v < owners.size(); ++v) owners[v] = full_owners[d.representative[v]];
  }
  smooth_normals(d.mesh, kDisplayNormalPasses);
  return d;
}

}  // namespace

Result<BodyScene> BodyScene::create(gpu::Context& ctx, const LabelVolume& source, const BodySceneDesc& desc) {
  const LabelVolume& body = desc.display ? desc.display->volume() : source;
  BodyScene s;
  s.display_ = desc.display;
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
  s.skin_rest_ = decimate_for_display(full, desc.skin_triangle_budget, desc.display, s.skin_owners_);
  auto gm = GpuMesh::upload(ctx, s.skin_rest_.mesh);
  if (!gm) return gm.error();
  s.skin_ = std::move(*gm);
  if (desc.tissues) {
    auto set = mesh(LayerSelection::all_labels());
    if (!set) return set.error();
    name_layers(*set, body.tissues());
    for (const SurfaceMesh& layer : set->layers) {
      if (layer.triangle_count() == 0) continue;
      std::vector<int> owners;
      DecimatedMesh d = decimate_for_display(layer, desc.tissue_triangle_budget, desc.display, owners);
      if (d.mesh.triangle_count() == 0) continue;
      auto lm = GpuMesh::upload(ctx, d.mesh);
      if (!lm) return lm.error();
      BodyLayer bl;
      bl.label = layer.label;
      bl.name = layer.name;
      bl.color = glm::vec3(layer.color_rgb[0], layer.color_rgb[1], layer.color_rgb[2]) / 255.0f;
      bl.visible = default_layer_visible(bl.name);
      bl.mesh = std::move(*lm);
      bl.rest = d.mesh;
      bl.owners = std::move(owners);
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
