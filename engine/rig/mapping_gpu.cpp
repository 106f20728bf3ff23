// RigPointMapping: the posed -> rest mapping as a GPU pass (shaders/rig_map.comp), pluggable into the
// Scanner as its mapping stage and usable alone (map_points) for slices and tests.
#include <algorithm>
#include <array>
#include <cstring>

#include "rig_map_internal.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/shaders/rig_map_comp.h"
#include "sonovox/shaders/rig_map_grid_comp.h"
#include "sonovox/volume/nano_grid.h"

namespace sonovox {

using gpu::shader::RigMapParams;

struct RigPointMapping::Impl {
  gpu::Context* ctx = nullptr;
  std::array<gpu::ComputePipeline, 3> pipes;  // by mode
  gpu::DescriptorPool pool;
  gpu::Buffer grid, joints, map_joints, colliders, params;
  uint64_t bound = 0;  // serial of the points buffer the set refers to (0: none)
  VkDescriptorSet set = VK_NULL_HANDLE;
  // record_grid: its pipeline, set, and the node/cell scratch buffers
  gpu::ComputePipeline grid_pipe;
  gpu::DescriptorPool grid_pool;
  gpu::Buffer nodes, cells;
  uint64_t grid_bound = 0;  // serial of the points buffer grid_set refers to
  VkDescriptorSet grid_set = VK_NULL_HANDLE;
  double grid_spacing_mm = 0.0;
  MappingMode mode = MappingMode::Inverse;
  bool ready = false;
  glm::dvec4 field_origin_voxel{0.0};
  size_t joint_count = 0;

  // The pipelines are compiled on first use: lavapipe takes seconds for each (the inversion is long).
  Result<gpu::ComputePipeline*> mode_pipe(MappingMode which) {
    gpu::ComputePipeline& pipe = pipes[size_t(which)];
    if (!pipe) {
      auto p = gpu::ComputePipeline::create(*ctx, {.spirv = kRigMapCompSpv,
                                                   .storage_buffer_count = 6,
                                                   .push_constant_size = sizeof(gpu::shader::RigMapPush),
                                                   .specialization = {gpu::shader::kRigMapLocalSize, uint32_t(which)},
                                                   .debug_name = "rig_map"});
      if (!p) return p.error();
      pipe = std::move(*p);
    }
    return &pipe;
  }
  Result<gpu::ComputePipeline*> lattice_pipe() {
    if (!grid_pipe) {
      auto p = gpu::ComputePipeline::create(*ctx, {.spirv = kRigMapGridCompSpv,
                                                   .storage_buffer_count = 8,
                                                   .push_constant_size = sizeof(gpu::shader::RigMapGridPush),
                                                   .specialization = {gpu::shader::kRigMapLocalSize},
                                                   .debug_name = "rig_map_grid"});
      if (!p) return p.error();
      grid_pipe = std::move(*p);
    }
    return &grid_pipe;
  }

  // (Re)creates a host-visible buffer of at least `bytes` and copies `data` in.
  Status put(gpu::Buffer& buf, const void* data, size_t bytes, const char* name) {
    bytes = std::max<size_t>(bytes, 16);
    if (!buf || buf.size() < bytes) {
      auto b = gpu::Buffer::create(*ctx, {.size = bytes, .memory = gpu::MemoryKind::HostVisible, .debug_name = name});
      if (!b) return b.error();
      buf = std::move(*b);
      bound = grid_bound = 0;  // descriptor sets must be rewritten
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
  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 6});
  if (!pool) return pool.error();
  im.pool = std::move(*pool);
  auto grid_pool = gpu::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 8});
  if (!grid_pool) return grid_pool.error();
  im.grid_pool = std::move(*grid_pool);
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
  SVX_TRY(gpu::upload(ctx, im.grid, nano->words.data(), bytes));
  im.field_origin_voxel = glm::dvec4(nano->origin_mm, nano->voxel_mm);
  im.grid_spacing_mm = 2.0 * nano->voxel_mm;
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
    heads.emplace_back(glm::vec3(j.posed_tail_mm), float(j.bend_radius_mm));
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
  p.counts_colliders = glm::uvec4(collider_count, uint32_t(std::max(0, mapper.options().newton_steps)),
                                  uint32_t(std::max(0, mapper.options().polish_steps)), 0u);
  p.accept = glm::vec4(float(mapper.options().accept_voxels * field.owners().voxel_mm()),
                       float(mapper.options().converge_voxels * field.owners().voxel_mm()), 0.0f, 0.0f);
  p.breath = to_gpu(def.breath);
  if (Status st = m.put(m.params, &p, sizeof(p), "rig map params"); !st) return st;
  m.ready = true;
  return ok_status();
}

Status RigPointMapping::record(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points, uint32_t count) {
  Impl& m = *impl_;
  if (!m.ready) return fail(ErrorCode::InvalidArgument, "RigPointMapping::record before set(mapper)");
  auto pipe_or = m.mode_pipe(m.mode);
  if (!pipe_or) return pipe_or.error();
  gpu::ComputePipeline& pipe = **pipe_or;
  if (m.bound != points.serial()) {
    if (Status st = m.pool.reset(); !st) return st;
    auto set = m.pool.allocate_storage_set(ctx, pipe, {{0, &points}, {1, &m.grid}, {2, &m.joints},
                                                       {3, &m.map_joints}, {4, &m.colliders}, {5, &m.params}});
    if (!set) return set.error();
    m.set = *set;
    m.bound = points.serial();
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

double RigPointMapping::grid_spacing_mm() const {
  return impl_->mode == MappingMode::Inverse ? impl_->grid_spacing_mm : 0.0;
}

void RigPointMapping::set_grid_spacing_mm(double mm) { impl_->grid_spacing_mm = std::max(0.0, mm); }

Status RigPointMapping::record_grid(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points,
                                    const PointGrid& grid) {
  Impl& m = *impl_;
  if (!m.ready) return fail(ErrorCode::InvalidArgument, "RigPointMapping::record_grid before set(mapper)");
  if (glm::any(glm::equal(grid.dims, glm::uvec3(0u))) || glm::any(glm::equal(grid.stride, glm::uvec3(0u))))
    return fail(ErrorCode::InvalidArgument, "RigPointMapping::record_grid: dims and strides must be >= 1 (dims ",
                grid.dims.x, "x", grid.dims.y, "x", grid.dims.z, ", stride ", grid.stride.x, ",", grid.stride.y, ",",
                grid.stride.z, ")");
  if (grid.count() > points.size() / sizeof(glm::vec4))
    return fail(ErrorCode::InvalidArgument, "RigPointMapping::record_grid: ", grid.count(),
                " points do not fit the buffer (", points.size() / sizeof(glm::vec4), ")");
  if (grid.count() > 0xffffffffull / 2)
    return fail(ErrorCode::InvalidArgument, "RigPointMapping::record_grid: ", grid.count(), " points are too many");
  if (m.mode != MappingMode::Inverse || grid.stride == glm::uvec3(1u))
    return record(ctx, cmd, points, uint32_t(grid.count()));
  // nodes per axis: every stride-th point and the last one
  const glm::uvec3 nodes = (grid.dims - 1u + grid.stride - 1u) / grid.stride + 1u;
  const glm::uvec3 cells = glm::max(nodes, glm::uvec3(2u)) - 1u;
  const uint64_t node_count = uint64_t(nodes.x) * nodes.y * nodes.z;
  const uint64_t cell_count = uint64_t(cells.x) * cells.y * cells.z;
  auto ensure = [&](gpu::Buffer& buf, VkDeviceSize bytes, const char* name) -> Status {
    if (buf && buf.size() >= bytes) return ok_status();
    auto b = gpu::Buffer::create(ctx, {.size = bytes, .debug_name = name});
    if (!b) return b.error();
    buf = std::move(*b);
    m.grid_bound = 0;
    return ok_status();
  };
  if (Status st = ensure(m.nodes, node_count * sizeof(glm::vec4), "rig map grid nodes"); !st) return st;
  if (Status st = ensure(m.cells, cell_count * sizeof(uint32_t), "rig map grid cells"); !st) return st;
  auto pipe_or = m.lattice_pipe();
  if (!pipe_or) return pipe_or.error();
  if (m.grid_bound != points.serial()) {
    if (Status st = m.grid_pool.reset(); !st) return st;
    auto set = m.grid_pool.allocate_storage_set(
        ctx, m.grid_pipe,
        {{0, &points}, {1, &m.grid}, {2, &m.joints}, {3, &m.map_joints}, {4, &m.colliders}, {5, &m.params},
         {6, &m.nodes}, {7, &m.cells}});
    if (!set) return set.error();
    m.grid_set = *set;
    m.grid_bound = points.serial();
  }
  m.grid_pipe.bind(cmd);
  m.grid_pipe.bind_set(cmd, m.grid_set);
  const uint64_t counts[3] = {node_count, cell_count,
                              (grid.count() + gpu::shader::kRigMapChunk - 1) / gpu::shader::kRigMapChunk};
  for (uint32_t pass = 0; pass < 3; ++pass) {
    gpu::shader::RigMapGridPush push{};
    push.dims = glm::uvec4(grid.dims, pass);
    push.stride = glm::uvec4(grid.stride, 0u);
    push.nodes = glm::uvec4(nodes, 0u);
    m.grid_pipe.push(cmd, push);
    auto n = gpu::dispatch_1d(ctx, cmd, m.grid_pipe, uint32_t(counts[pass]), gpu::shader::kRigMapLocalSize);
    if (!n) return n.error();
    if (pass < 2) gpu::compute_barrier(cmd);
  }
  return ok_status();
}

Result<std::vector<glm::vec4>> RigPointMapping::map_points(gpu::Context& ctx, const std::vector<glm::vec4>& points,
                                                           const PointGrid* grid) {
  if (grid && grid->count() != points.size())
    return fail(ErrorCode::InvalidArgument, "RigPointMapping::map_points: the grid has ", grid->count(),
                " points, the list ", points.size());
  if (points.empty()) return std::vector<glm::vec4>{};
  const VkDeviceSize bytes = points.size() * sizeof(glm::vec4);
  auto buf = gpu::Buffer::create(ctx, {.size = bytes, .debug_name = "rig map points"});
  if (!buf) return buf.error();
  SVX_TRY(gpu::upload(ctx, *buf, points.data(), bytes));
  Status st = ctx.submit_and_wait([&](VkCommandBuffer cmd) {
    return grid ? record_grid(ctx, cmd, *buf, *grid) : record(ctx, cmd, *buf, uint32_t(points.size()));
  });
  if (!st) return st.error();
  std::vector<glm::vec4> out(points.size());
  SVX_TRY(gpu::readback(ctx, *buf, out.data(), bytes));
  impl_->bound = impl_->grid_bound = 0;  // the temporary buffer is gone; rebind next time
  return out;
}

}  // namespace sonovox
