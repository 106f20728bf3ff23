// RigPointMapping: the posed -> rest mapping as a GPU pass (shaders/rig_map.comp), pluggable into the
// Scanner as its mapping stage and usable alone (map_points) for slices and tests.
#include <algorithm>
#include <array>
#include <cstring>

#include "rig_map_internal.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/shaders/rig_map_comp.h"
#include "sonovox/volume/nano_grid.h"

namespace sonovox {

using gpu::shader::RigMapParams;

struct RigPointMapping::Impl {
  gpu::Context* ctx = nullptr;
  std::array<gpu::ComputePipeline, 3> pipes;  // by mode
  gpu::DescriptorPool pool;
  gpu::Buffer grid, joints, map_joints, colliders, params;
  VkBuffer bound = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
  MappingMode mode = MappingMode::Inverse;
  bool ready = false;
  glm::dvec4 field_origin_voxel{0.0};
  size_t joint_count = 0;

  // (Re)creates a host-visible buffer of at least `bytes` and copies `data` in.
  Status put(gpu::Buffer& buf, const void* data, size_t bytes, const char* name) {
    bytes = std::max<size_t>(bytes, 16);
    if (!buf || buf.size() < bytes) {
      auto b = gpu::Buffer::create(*ctx, {.size = bytes, .memory = gpu::MemoryKind::HostVisible, .debug_name = name});
      if (!b) return b.error();
      buf = std::move(*b);
      bound = VK_NULL_HANDLE;  // descriptor set must be rewritten
    }
    if (data) std::memcpy(buf.mapped(), data, bytes);
    return ok_status();
  }
};

RigPointMapping::RigPointMapping() : impl_(std::make_unique<Impl>()) {}
RigPointMapping::~RigPointMapping() = default;

const char* RigPointMapping::name() const {
  switch (impl_->mode) {
    case MappingMode::Sphere: return "sphere";
    case MappingMode::Hull: return "hull";
    case MappingMode::Inverse: return "inverse";
  }
  return "rig";
}

Result<std::unique_ptr<RigPointMapping>> RigPointMapping::create(gpu::Context& ctx, const OwnershipField& field) {
  std::unique_ptr<RigPointMapping> m(new RigPointMapping());
  Impl& im = *m->impl_;
  im.ctx = &ctx;
  for (uint32_t mode = 0; mode < 3; ++mode) {
    auto pipe = gpu::ComputePipeline::create(ctx, {.spirv = kRigMapCompSpv,
                                                   .storage_buffer_count = 6,
                                                   .push_constant_size = sizeof(gpu::shader::RigMapPush),
                                                   .specialization = {gpu::shader::kRigMapLocalSize, mode},
                                                   .debug_name = "rig_map"});
    if (!pipe) return pipe.error();
    im.pipes[mode] = std::move(*pipe);
  }
  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 6});
  if (!pool) return pool.error();
  im.pool = std::move(*pool);
  auto nano = make_nano_grid(field.owners());
  if (!nano) return nano.error();
  const VkDeviceSize bytes = nano->words.size() * 4;
  if (bytes > ctx.limits().max_storage_buffer_range)
    return fail(ErrorCode::OutOfMemory, "mapping: the ownership grid needs " + std::to_string(bytes) +
                                            " bytes, more than one storage binding allows (" +
                                            std::to_string(ctx.limits().max_storage_buffer_range) +
                                            "); build the field at a coarser voxel size");
  auto grid = gpu::Buffer::create(ctx, {.size = bytes, .debug_name = "rig owners nano grid"});
  if (!grid) return grid.error();
  im.grid = std::move(*grid);
  if (Status st = gpu::upload(ctx, im.grid, nano->words.data(), bytes); !st) return st.error();
  im.field_origin_voxel = glm::dvec4(nano->origin_mm, nano->voxel_mm);
  return m;
}

Status RigPointMapping::set(const RestMapper& mapper) {
  Impl& m = *impl_;
  const OwnershipField& field = mapper.field();
  const Deformation& def = mapper.deformation();
  m.mode = mapper.mode();
  const auto table = rig_joint_table(field, def);
  m.joint_count = table.size();
  if (Status st = m.put(m.joints, table.data(), table.size() * sizeof(table[0]), "rig map joints"); !st) return st;
  std::vector<glm::vec4> heads;
  for (const auto& j : mapper.impl().joints) {
    heads.emplace_back(glm::vec3(j.posed_head_mm), float(j.reach_mm));
    heads.emplace_back(glm::vec3(j.posed_tail_mm), 0.0f);
  }
  if (Status st = m.put(m.map_joints, heads.data(), heads.size() * 16, "rig map segments"); !st) return st;

  std::vector<glm::vec4> col;
  uint32_t collider_count = 0;
  if (m.mode == MappingMode::Sphere) {
    for (const BoneSphere& s : mapper.spheres()) {
      const glm::dvec3 c = glm::dvec3(def.skinning[size_t(s.joint)] * glm::dvec4(s.center_mm, 1.0));
      col.emplace_back(glm::vec3(c), float(s.radius_mm));
      col.emplace_back(float(s.joint), 0.0f, 0.0f, 0.0f);
    }
    collider_count = uint32_t(mapper.spheres().size());
  } else if (m.mode == MappingMode::Hull) {
    const auto& hulls = mapper.hulls();
    collider_count = uint32_t(hulls.size());
    size_t first = 2 * hulls.size();
    for (const BoneHull& h : hulls) {
      col.emplace_back(glm::vec3(h.center_mm), float(h.bound_radius_mm));
      col.emplace_back(float(h.joint), float(first), float(h.planes.size()), 0.0f);
      first += h.planes.size();
    }
    for (const BoneHull& h : hulls)
      for (const glm::dvec4& pl : h.planes) col.emplace_back(pl);
  }
  if (Status st = m.put(m.colliders, col.data(), col.size() * 16, "rig map colliders"); !st) return st;

  RigMapParams p{};
  p.field_origin_voxel = glm::vec4(m.field_origin_voxel);
  p.counts = glm::uvec4(uint32_t(table.size()), uint32_t(mapper.options().iterations),
                        uint32_t(mapper.options().max_candidates), def.breath.amount > 0.0 ? 1u : 0u);
  p.counts_colliders = glm::uvec4(collider_count, uint32_t(std::max(0, mapper.options().newton_steps)), 0u, 0u);
  p.accept = glm::vec4(float(mapper.options().accept_voxels * field.owners().voxel_mm()), 0.0f, 0.0f, 0.0f);
  p.breath = to_gpu(def.breath);
  if (Status st = m.put(m.params, &p, sizeof(p), "rig map params"); !st) return st;
  m.ready = true;
  return ok_status();
}

Status RigPointMapping::record(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points, uint32_t count) {
  Impl& m = *impl_;
  if (!m.ready) return fail(ErrorCode::InvalidArgument, "RigPointMapping::record before set(mapper)");
  gpu::ComputePipeline& pipe = m.pipes[size_t(m.mode)];
  if (m.bound != points.handle()) {
    if (Status st = m.pool.reset(); !st) return st;
    auto set = m.pool.allocate_storage_set(ctx, pipe, {{0, &points}, {1, &m.grid}, {2, &m.joints},
                                                       {3, &m.map_joints}, {4, &m.colliders}, {5, &m.params}});
    if (!set) return set.error();
    m.set = *set;
    m.bound = points.handle();
  }
  pipe.bind(cmd);
  pipe.bind_set(cmd, m.set);
  gpu::shader::RigMapPush push{};
  push.point_count = count;
  pipe.push(cmd, push);  // dispatch_1d writes the DispatchBase (over chunks) at offset 0
  const uint32_t chunks = (count + gpu::shader::kRigMapChunk - 1) / gpu::shader::kRigMapChunk;
  auto n = gpu::dispatch_1d(ctx, cmd, pipe, chunks, gpu::shader::kRigMapLocalSize);
  if (!n) return n.error();
  return ok_status();
}

Result<std::vector<glm::vec4>> RigPointMapping::map_points(gpu::Context& ctx, const std::vector<glm::vec4>& points) {
  if (points.empty()) return std::vector<glm::vec4>{};
  const VkDeviceSize bytes = points.size() * sizeof(glm::vec4);
  auto buf = gpu::Buffer::create(ctx, {.size = bytes, .debug_name = "rig map points"});
  if (!buf) return buf.error();
  if (Status st = gpu::upload(ctx, *buf, points.data(), bytes); !st) return st.error();
  const VkBuffer previous = impl_->bound;
  Status st = ctx.submit_and_wait([&](VkCommandBuffer cmd) { return record(ctx, cmd, *buf, uint32_t(points.size())); });
  if (!st) return st.error();
  std::vector<glm::vec4> out(points.size());
  if (Status rs = gpu::readback(ctx, *buf, out.data(), bytes); !rs) return rs.error();
  (void)previous;
  impl_->bound = VK_NULL_HANDLE;  // the temporary buffer is gone; rebind next time
  return out;
}

}  // namespace sonovox
