// PosedScene: the display skin and tissue layers of a BodyScene, skinned by the rig (see posed_scene.h).
#include "sonovox/render/posed_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "sonovox/gpu/transfer.h"

namespace sonovox::render {
namespace internal {
namespace {

constexpr double kCellMm = 4.0;

std::array<int64_t, 3> cell_of(const glm::vec3& p) {
  return {int64_t(std::floor(p.x / kCellMm)), int64_t(std::floor(p.y / kCellMm)), int64_t(std::floor(p.z / kCellMm))};
}
uint64_t key_of(int64_t x, int64_t y, int64_t z) {
  constexpr int64_t kBias = 1 << 20;  // +-4 km at 4 mm cells
  return (uint64_t(x + kBias) << 42) | (uint64_t(y + kBias) << 21) | uint64_t(z + kBias);
}

void put(SkinInfluences& out, size_t i, const JointWeights& w) {
  for (int k = 0; k < 4; ++k) {
    out.joints[i][k] = k < w.count ? w.joints[size_t(k)] : 0;
    out.weights[i][k] = k < w.count ? w.weights[size_t(k)] : 0.0f;
  }
}

}  // namespace

SkinInfluences nearest_vertex_influences(const SkinnedMesh& source, const std::vector<glm::vec3>& points) {
  SkinInfluences out;
  out.joints.assign(points.size(), glm::u16vec4(0));
  out.weights.assign(points.size(), glm::vec4(0.0f));
  const std::vector<glm::vec3>& src = source.mesh.positions_mm;
  if (src.empty() || source.influences.size() != src.size()) return out;
  // Source vertices sorted by grid cell key: a cell's vertices are one equal range.
  std::vector<std::pair<uint64_t, uint32_t>> cells(src.size());
  for (size_t v = 0; v < src.size(); ++v) {
    const auto c = cell_of(src[v]);
    cells[v] = {key_of(c[0], c[1], c[2]), uint32_t(v)};
  }
  std::sort(cells.begin(), cells.end());
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::vec3 p = points[i];
    const auto c = cell_of(p);
    double best = std::numeric_limits<double>::infinity();
    uint32_t best_v = 0;
    for (int64_t r = 0; r < 4096; ++r) {
      // Every vertex in ring r (cells r steps from p's cell) or further lies at least (r - 1) cells away.
      if (best <= double(r - 1) * kCellMm) break;
      for (int64_t dx = -r; dx <= r; ++dx) {
        for (int64_t dy = -r; dy <= r; ++dy) {
          for (int64_t dz = -r; dz <= r; ++dz) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;
            const uint64_t k = key_of(c[0] + dx, c[1] + dy, c[2] + dz);
            auto it = std::lower_bound(cells.begin(), cells.end(), std::pair<uint64_t, uint32_t>{k, 0});
            for (; it != cells.end() && it->first == k; ++it) {
              const glm::vec3 d = src[it->second] - p;
              const double dist = std::sqrt(double(glm::dot(d, d)));
              if (dist < best) best = dist, best_v = it->second;
            }
          }
        }
      }
    }
    out.joints[i] = source.influences.joints[best_v];
    out.weights[i] = source.influences.weights[best_v];
  }
  return out;
}

SkinInfluences field_influences(const OwnershipField& field, const std::vector<glm::vec3>& points) {
  SkinInfluences out;
  out.joints.assign(points.size(), glm::u16vec4(0));
  out.weights.assign(points.size(), glm::vec4(0.0f));
  const double h = field.owners().voxel_mm();
  static const glm::dvec3 kDirs[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::dvec3 p(points[i]);
    JointWeights w = field.weights_at(p);
    for (int step = 1; w.count == 0 && step <= 2; ++step) {
      for (const glm::dvec3& d : kDirs) {
        w = field.weights_at(p + d * (h * step));
        if (w.count > 0) break;
      }
    }
    if (w.count == 0) w = JointWeights{.joints = {0, 0, 0, 0}, .weights = {1, 0, 0, 0}, .count = 1};
    put(out, i, w);
  }
  return out;
}

}  // namespace internal

struct PosedScene::Impl {
  std::optional<GpuSkinner> skin;
  std::optional<GpuSkinner> tissues;
  std::vector<gpu::Buffer> layer_indices;  // per BodyScene layer: indices into the tissue skinner's vertices
  std::vector<uint32_t> layer_index_counts;
  SkinningMethod method = SkinningMethod::LinearBlend;
};

PosedScene::PosedScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PosedScene::PosedScene(PosedScene&&) noexcept = default;
PosedScene& PosedScene::operator=(PosedScene&&) noexcept = default;
PosedScene::~PosedScene() = default;

Result<PosedScene> PosedScene::create(gpu::Context& ctx, const BodyScene& meshes, PosedBody& posed,
                                      const PosedSceneDesc& desc) {
  auto impl = std::make_unique<Impl>();
  impl->method = desc.method;
  // From a display body: each vertex's owner, weights diffused over the display mesh (as display_layers).
  const DisplayBody* cut = meshes.display();
  auto owner_weights = [&](const SurfaceMesh& m, const std::vector<int>& owners) {
    SkinInfluences inf = cut->influences(owners, m.positions_mm);
    smooth_influences(m, inf, kDisplayWeightRadiusMm);
    return inf;
  };
  SkinnedMesh display;
  display.mesh = meshes.skin_rest().mesh;
  if (cut) {
    display.influences = owner_weights(display.mesh, meshes.skin_owners());
  } else {
    auto rest_skin = posed.skin();
    if (!rest_skin) return rest_skin.error();
    display.influences = internal::nearest_vertex_influences(**rest_skin, display.mesh.positions_mm);
  }
  auto skinner = GpuSkinner::create(ctx, display);
  if (!skinner) return skinner.error();
  impl->skin.emplace(std::move(*skinner));

  if (desc.tissues && !meshes.layers().empty()) {
    SkinnedMesh all;
    std::vector<std::vector<uint32_t>> layer_idx;
    SkinInfluences owned;  // from a display body: per layer, then concatenated
    for (const BodyLayer& l : meshes.layers()) {
      if (cut) {
        const SkinInfluences w = owner_weights(l.rest, l.owners);
        owned.joints.insert(owned.joints.end(), w.joints.begin(), w.joints.end());
        owned.weights.insert(owned.weights.end(), w.weights.begin(), w.weights.end());
      }
      const uint32_t base = uint32_t(all.mesh.positions_mm.size());
      all.mesh.positions_mm.insert(all.mesh.positions_mm.end(), l.rest.positions_mm.begin(), l.rest.positions_mm.end());
      all.mesh.normals.insert(all.mesh.normals.end(), l.rest.normals.begin(), l.rest.normals.end());
      std::vector<uint32_t> idx(l.rest.indices);
      for (uint32_t& i : idx) i += base;
      all.mesh.indices.insert(all.mesh.indices.end(), idx.begin(), idx.end());
      layer_idx.push_back(std::move(idx));
    }
    all.influences = cut ? std::move(owned) : internal::field_influences(posed.field(), all.mesh.positions_mm);
    auto ts = GpuSkinner::create(ctx, all);
    if (!ts) return ts.error();
    impl->tissues.emplace(std::move(*ts));
    for (const auto& idx : layer_idx) {
      auto b = gpu::Buffer::create(ctx, {.size = std::max<VkDeviceSize>(16, idx.size() * sizeof(uint32_t)),
                                         .usage = VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                         .debug_name = "posed tissue indices"});
      if (!b) return b.error();
      if (!idx.empty()) {
        SVX_TRY(gpu::upload(ctx, *b, std::span<const uint32_t>(idx)));
      }
      impl->layer_indices.push_back(std::move(*b));
      impl->layer_index_counts.push_back(uint32_t(idx.size()));
    }
  }
  return PosedScene(std::move(impl));
}

Status PosedScene::record(VkCommandBuffer cmd, const Deformation& deformation) {
  if (Status s = impl_->skin->record(cmd, deformation, impl_->method); !s) return s;
  if (impl_->tissues) {
    if (Status s = impl_->tissues->record(cmd, deformation, impl_->method); !s) return s;
  }
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_VERTEX_INPUT_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT, 0, 1, &barrier, 0,
                       nullptr, 0, nullptr);
  return ok_status();
}

Status PosedScene::update(gpu::Context& ctx, const Deformation& deformation) {
  return ctx.submit_and_wait([&](VkCommandBuffer cmd) -> Status { return record(cmd, deformation); });
}

void PosedScene::fill(const BodyScene& meshes, Scene& scene) const {
  const GpuSkinner& s = *impl_->skin;
  scene.skin = MeshView{&s.posed_vertices(), &s.indices(), s.index_count()};
  scene.tissues.clear();
  if (!impl_->tissues) return;
  const auto& layers = meshes.layers();
  for (size_t i = 0; i < layers.size() && i < impl_->layer_indices.size(); ++i) {
    scene.tissues.push_back({MeshView{&impl_->tissues->posed_vertices(), &impl_->layer_indices[i],
                                      impl_->layer_index_counts[i]},
                             layers[i].color, layers[i].visible && impl_->layer_index_counts[i] > 0});
  }
}

Status PosedScene::posed_bounds(glm::dvec3& lo, glm::dvec3& hi) const {
  auto posed = impl_->skin->read_back();
  if (!posed) return posed.error();
  if (posed->positions_mm.empty()) return fail(ErrorCode::InvalidArgument, "PosedScene: the posed skin is empty");
  lo = hi = glm::dvec3(posed->positions_mm[0]);
  for (const glm::vec3& p : posed->positions_mm) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  return ok_status();
}

Result<std::vector<glm::vec3>> PosedScene::posed_skin_positions() const {
  auto posed = impl_->skin->read_back();
  if (!posed) return posed.error();
  return std::move(posed->positions_mm);
}

bool PosedScene::skins_tissues() const { return impl_->tissues.has_value(); }
uint32_t PosedScene::skin_vertex_count() const { return impl_->skin->vertex_count(); }

}  // namespace sonovox::render
