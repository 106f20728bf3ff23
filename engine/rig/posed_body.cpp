// PosedBody: the rig, ownership field, skin and deformation of one body, kept together for the hosts.
#include "sonovox/rig/posed_body.h"

#include <optional>

#include "sonovox/embedded/rig_assets.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/rig/gltf_io.h"

namespace sonovox {
namespace {

bool looks_like_path(const std::string& s) {
  return s.find('/') != std::string::npos || s.find('.') != std::string::npos;
}

template <class Table>
std::string names_of(const Table& table) {
  std::string out;
  for (const auto& a : table) out += (out.empty() ? "" : ", ") + std::string(a.name);
  return out.empty() ? "(none shipped)" : out;
}

}  // namespace

Result<Rig> load_rig_spec(const std::string& spec) {
  if (looks_like_path(spec)) return load_rig(spec);
  for (const auto& a : embedded::kRigs) {
    if (a.name == spec) {
      const auto* bytes = reinterpret_cast<const uint8_t*>(a.text.data());
      auto rig = load_rig_from_memory({bytes, a.text.size()}, false, "assets/rigs/" + spec + ".gltf");
      if (rig) rig->source = "built-in rig '" + spec + "' (assets/rigs/" + spec + ".gltf)";
      return rig;
    }
  }
  return fail(ErrorCode::NotFound, "rig '" + spec + "': not a file path and not a built-in rig (" +
                                       names_of(embedded::kRigs) + ")");
}

Result<Pose> load_pose_spec(const std::string& spec) {
  if (looks_like_path(spec)) return load_pose(spec);
  for (const auto& a : embedded::kPoses) {
    if (a.name == spec) return parse_pose_json(std::string(a.text), "assets/poses/" + spec + ".json");
  }
  return fail(ErrorCode::NotFound, "pose '" + spec + "': not a file path and not a shipped pose (" +
                                       names_of(embedded::kPoses) + ")");
}

struct PosedBody::Impl {
  const LabelVolume* body = nullptr;
  Rig rig;
  PosedBodyOptions options;
  std::optional<OwnershipField> field;
  std::optional<SkinnedMesh> skin;
  std::optional<DisplayBody> display;
  Pose pose;
  BreathState breath;
  Deformation deformation;
  std::shared_ptr<const MappingRestData> map_rest;  // reused by every mapper of this field
};

PosedBody::PosedBody(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PosedBody::PosedBody(PosedBody&&) noexcept = default;
PosedBody& PosedBody::operator=(PosedBody&&) noexcept = default;
PosedBody::~PosedBody() = default;

Result<PosedBody> PosedBody::create(const LabelVolume& body, Rig rig, const PosedBodyOptions& options) {
  SVX_TRY(rig.skeleton.validate());
  auto impl = std::make_unique<Impl>();
  impl->body = &body;
  impl->options = options;
  auto field = OwnershipField::build(body, rig.skeleton, options.ownership);
  if (!field) return field.error();
  impl->field.emplace(std::move(*field));
  impl->rig = std::move(rig);
  if (impl->rig.skin) impl->skin = impl->rig.skin;
  auto def = evaluate_deformation(impl->rig, impl->pose, {.phase = 0.0, .model = BreathModel::None});
  if (!def) return def.error();
  impl->deformation = std::move(*def);
  impl->breath.model = BreathModel::None;
  return PosedBody(std::move(impl));
}

Status PosedBody::set_pose(const Pose& pose, const BreathState& breath) {
  auto def = evaluate_deformation(impl_->rig, pose, breath);
  if (!def) return def.error();
  impl_->pose = pose;
  impl_->breath = breath;
  impl_->deformation = std::move(*def);
  return ok_status();
}

const Pose& PosedBody::pose() const { return impl_->pose; }
const BreathState& PosedBody::breath() const { return impl_->breath; }
const Deformation& PosedBody::deformation() const { return impl_->deformation; }
const LabelVolume& PosedBody::body() const { return *impl_->body; }
const Rig& PosedBody::rig() const { return impl_->rig; }
const OwnershipField& PosedBody::field() const { return *impl_->field; }

Result<const SkinnedMesh*> PosedBody::skin() {
  Impl& m = *impl_;
  if (!m.skin) {
    auto meshes = marching_cubes_cpu(*m.body, {.selection = LayerSelection::skin_only()});
    if (!meshes) return meshes.error();
    if (meshes->layers.empty()) return fail(ErrorCode::InvalidArgument, "the body has no skin surface (all air)");
    SkinnedMesh skinned;
    skinned.mesh = std::move(meshes->layers.front());
    auto influences = skin_weights(skinned.mesh, *m.field);
    if (!influences) return influences.error();
    skinned.influences = std::move(*influences);
    m.skin = std::move(skinned);
  }
  return &*m.skin;
}

Result<const DisplayBody*> PosedBody::display() {
  Impl& m = *impl_;
  if (!m.display) {
    auto d = DisplayBody::create(*m.body, *m.field);
    if (!d) return d.error();
    m.display.emplace(std::move(*d));
  }
  return &*m.display;
}

Result<RestMapper> PosedBody::mapper(MappingMode mode) {
  const SkinnedMesh* skin_mesh = nullptr;
  if (mode == MappingMode::Hull) {
    auto s = skin();
    if (!s) return s.error();
    skin_mesh = *s;
  }
  auto m = RestMapper::create(*impl_->field, impl_->deformation, mode, skin_mesh, impl_->options.inverse,
                              impl_->map_rest);
  if (m) impl_->map_rest = m->rest_data();
  return m;
}

Result<std::vector<SkinnedMesh>> display_layers(PosedBody& posed, bool tissues) {
  auto display = posed.display();
  if (!display) return display.error();
  const LabelVolume& volume = (*display)->volume();
  std::vector<SkinnedMesh> out;
  if (posed.rig().skin) {
    out.push_back(*posed.rig().skin);
  } else {
    auto skin = marching_cubes_cpu(volume, {.selection = LayerSelection::skin_only()});
    if (!skin) return skin.error();
    if (skin->layers.empty() || skin->layers[0].positions_mm.empty())
      return fail(ErrorCode::InvalidArgument, "the body has no skin surface (all air)");
    SkinnedMesh s;
    s.mesh = std::move(skin->layers[0]);
    s.influences = (*display)->influences(s.mesh);
    smooth_influences(s.mesh, s.influences, kDisplayWeightRadiusMm);
    out.push_back(std::move(s));
  }
  if (!tissues) return out;
  auto set = marching_cubes_cpu(volume, {.selection = LayerSelection::all_labels()});
  if (!set) return set.error();
  for (SurfaceMesh& layer : set->layers) {
    if (layer.positions_mm.empty()) continue;
    SkinnedMesh s;
    s.influences = (*display)->influences(layer);
    smooth_influences(layer, s.influences, kDisplayWeightRadiusMm);
    s.mesh = std::move(layer);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace sonovox
