// GpuSkinner: the skin mesh's compact rest vertices (24 bytes: position, octahedral normal, 4 x uint8
// joints, 4 x unorm8 weights) are uploaded once; each pose update writes the joint table (host-visible,
// a few KiB) and runs shaders/rig_skin.comp, one invocation per vertex, into the posed buffer
// (SkinVertexGpu, the renderer's RenderVertexGpu layout). Meshes above one storage binding's range are
// skinned in chunks bound at offsets.
//
// Weights are stored at 8 bits: skin_weights() already rounds them to multiples of 1/255, so skin_cpu()
// on the same SkinnedMesh is the exact reference; other weights are rounded the same way here.
#include <algorithm>
#include <cstring>

#include "rig/rig_skin_internal.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/rig/skinning.h"
#include "sonovox/shaders/rig_skin_comp.h"
#include "sonovox/shaders/rig_test_weights_comp.h"

namespace sonovox {

namespace sh = gpu::shader;
using namespace rig_internal;

struct GpuSkinner::Impl {
  gpu::Context* ctx = nullptr;
  gpu::ComputePipeline pipe;
  gpu::DescriptorPool pool;
  gpu::Buffer joints, rest, posed, indices;
  gpu::TimestampPool timer;
  struct Chunk {
    VkDescriptorSet set;
    uint32_t count;
  };
  std::vector<Chunk> chunks;
  uint32_t vertex_count = 0, index_count = 0;
  uint32_t max_joint = 0;  // largest joint index an influence uses
  std::vector<sh::RigJointGpu> table;
};

namespace {

Result<sh::SkinRestVertexGpu> pack_vertex(const SkinnedMesh& mesh, size_t v) {
  JointWeights w = vertex_influence(mesh.influences, v);
  if (w.count == 0) return fail(ErrorCode::InvalidArgument, "GpuSkinner: vertex ", v, " has no influence");
  float sum = 0.0f;
  for (int i = 0; i < w.count; ++i) sum += w.weights[size_t(i)];
  for (int i = 0; i < w.count; ++i) w.weights[size_t(i)] /= sum;
  quantize_weights(w);
  sh::SkinRestVertexGpu out{};
  const glm::vec3 p = mesh.mesh.positions_mm[v];
  out.px = p.x, out.py = p.y, out.pz = p.z;
  out.normal_oct = pack_normal_oct(mesh.mesh.normals[v]);
  for (int i = 0; i < w.count; ++i) {
    const uint32_t j = w.joints[size_t(i)];
    if (j >= uint32_t(kMaxJoints))
      return fail(ErrorCode::InvalidArgument, "GpuSkinner: vertex ", v, " uses joint ", j, " (at most ",
                  kMaxJoints, " joints)");
    out.joints |= j << (8 * i);
    out.weights |= uint32_t(std::lround(w.weights[size_t(i)] * 255.0f)) << (8 * i);
  }
  return out;
}

}  // namespace

Result<GpuSkinner> GpuSkinner::create(gpu::Context& ctx, const SkinnedMesh& mesh) {
  const size_t n = mesh.mesh.positions_mm.size();
  if (n == 0) return fail(ErrorCode::InvalidArgument, "GpuSkinner: the skin mesh has no vertices");
  if (mesh.mesh.normals.size() != n || mesh.influences.size() != n)
    return fail(ErrorCode::InvalidArgument, "GpuSkinner: ", n, " positions, ", mesh.mesh.normals.size(),
                " normals and ", mesh.influences.size(), " influences must agree");
  if (n > size_t(0x7FFFFFFF)) return fail(ErrorCode::InvalidArgument, "GpuSkinner: too many vertices (", n, ")");
  auto impl = std::make_unique<Impl>();
  impl->ctx = &ctx;
  impl->vertex_count = uint32_t(n);
  impl->index_count = uint32_t(mesh.mesh.indices.size());
  std::vector<sh::SkinRestVertexGpu> rest(n);
  for (size_t v = 0; v < n; ++v) {
    auto packed = pack_vertex(mesh, v);
    if (!packed) return packed.error();
    rest[v] = *packed;
    for (int i = 0; i < 4; ++i)
      if ((rest[v].weights >> (8 * i)) & 0xFFu) impl->max_joint = std::max(impl->max_joint, (rest[v].joints >> (8 * i)) & 0xFFu);
  }
  for (uint32_t idx : mesh.mesh.indices)
    if (idx >= n) return fail(ErrorCode::InvalidArgument, "GpuSkinner: index ", idx, " >= vertex count ", n);
  auto pipe = gpu::ComputePipeline::create(ctx, {.spirv = kRigSkinCompSpv, .storage_buffer_count = 3,
                                                 .push_constant_size = sizeof(sh::RigSkinPush),
                                                 .specialization = {sh::kRigSkinLocalSize},
                                                 .debug_name = "rig_skin"});
  if (!pipe) return pipe.error();
  impl->pipe = std::move(pipe).value();
  auto make = [&](VkDeviceSize size, VkBufferUsageFlags usage, gpu::MemoryKind kind, const char* name) {
    return gpu::Buffer::create(ctx, {.size = std::max<VkDeviceSize>(size, 16), .usage = usage, .memory = kind,
                                     .debug_name = name});
  };
  auto joints = make(sizeof(sh::RigJointGpu) * kMaxJoints, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                     gpu::MemoryKind::HostVisible, "rig_skin joints");
  auto rest_buf = make(sizeof(sh::SkinRestVertexGpu) * n, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                       gpu::MemoryKind::DeviceLocal, "rig_skin rest vertices");
  auto posed = make(sizeof(sh::SkinVertexGpu) * n,
                    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                    gpu::MemoryKind::DeviceLocal, "rig_skin posed vertices");
  auto indices = make(sizeof(uint32_t) * mesh.mesh.indices.size(),
                      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                      gpu::MemoryKind::DeviceLocal, "rig_skin indices");
  if (!joints) return joints.error();
  if (!rest_buf) return rest_buf.error();
  if (!posed) return posed.error();
  if (!indices) return indices.error();
  impl->joints = std::move(joints).value();
  impl->rest = std::move(rest_buf).value();
  impl->posed = std::move(posed).value();
  impl->indices = std::move(indices).value();
  SVX_TRY(gpu::upload(ctx, impl->rest, std::span<const sh::SkinRestVertexGpu>(rest)));
  if (!mesh.mesh.indices.empty()) {
    SVX_TRY(gpu::upload(ctx, impl->indices, std::span<const uint32_t>(mesh.mesh.indices)));
  }
  // Chunks: as many vertices as one binding of the posed buffer holds, a multiple of 256 so that every
  // chunk's offsets meet any storage offset alignment.
  const uint64_t range = ctx.limits().max_storage_buffer_range;
  const uint64_t per_chunk = std::max<uint64_t>(256, (range / sizeof(sh::SkinVertexGpu)) / 256 * 256);
  const uint32_t chunk_count = uint32_t((n + per_chunk - 1) / per_chunk);
  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = chunk_count, .max_storage_buffers = 3 * chunk_count,
                                                .debug_name = "rig_skin"});
  if (!pool) return pool.error();
  impl->pool = std::move(pool).value();
  for (uint32_t c = 0; c < chunk_count; ++c) {
    const uint64_t first = uint64_t(c) * per_chunk, count = std::min<uint64_t>(per_chunk, n - first);
    auto set = impl->pool.allocate_storage_set(
        ctx, impl->pipe,
        {{sh::kRigSkinBindingJoints, &impl->joints},
         {sh::kRigSkinBindingRest, &impl->rest, first * sizeof(sh::SkinRestVertexGpu), count * sizeof(sh::SkinRestVertexGpu)},
         {sh::kRigSkinBindingPosed, &impl->posed, first * sizeof(sh::SkinVertexGpu), count * sizeof(sh::SkinVertexGpu)}});
    if (!set) return set.error();
    impl->chunks.push_back({*set, uint32_t(count)});
  }
  auto timer = gpu::TimestampPool::create(ctx, 1);
  if (!timer) return timer.error();
  impl->timer = std::move(timer).value();
  return GpuSkinner(std::move(impl));
}

GpuSkinner::GpuSkinner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GpuSkinner::GpuSkinner(GpuSkinner&&) noexcept = default;
GpuSkinner& GpuSkinner::operator=(GpuSkinner&&) noexcept = default;
GpuSkinner::~GpuSkinner() = default;

Status GpuSkinner::record(VkCommandBuffer cmd, const Deformation& deformation, SkinningMethod method) {
  Impl& m = *impl_;
  const size_t joints = deformation.skinning.size();
  if (joints <= m.max_joint || joints > size_t(kMaxJoints))
    return fail(ErrorCode::InvalidArgument, "GpuSkinner: the deformation has ", joints,
                " skinning matrices; the mesh uses joints up to ", m.max_joint, " (at most ", kMaxJoints, ")");
  m.table.assign(joints, sh::RigJointGpu{});
  set_pose(m.table, deformation);
  std::memcpy(m.joints.mapped(), m.table.data(), joints * sizeof(sh::RigJointGpu));
  sh::RigSkinPush push{};
  push.method = method == SkinningMethod::DualQuaternion ? sh::kRigSkinDualQuaternion : sh::kRigSkinLinearBlend;
  push.joint_count = uint32_t(joints);
  push.breath = deformation.breath.amount != 0.0 ? 1u : 0u;
  if (push.breath) {
    const sh::RigBreathGpu field = to_gpu(deformation.breath);
    static_assert(sizeof(field) == sizeof(push.breath_params));
    std::memcpy(push.breath_params, &field, sizeof(field));
  }
  m.pipe.bind(cmd);
  for (const Impl::Chunk& c : m.chunks) {
    m.pipe.bind_set(cmd, c.set);
    m.pipe.push(cmd, push);
    auto pieces = gpu::dispatch_1d(*m.ctx, cmd, m.pipe, c.count, sh::kRigSkinLocalSize);
    if (!pieces) return pieces.error();
  }
  return ok_status();
}

Result<double> GpuSkinner::update(const Deformation& deformation, SkinningMethod method) {
  Impl& m = *impl_;
  Status st = m.ctx->submit_and_wait([&](VkCommandBuffer cmd) -> Status {
    m.timer.reset(cmd);
    const uint32_t t = m.timer.begin(cmd, "rig_skin");
    if (auto s = record(cmd, deformation, method); !s) return s;
    m.timer.end(cmd, t);
    return ok_status();
  });
  if (!st) return st.error();
  return m.timer.milliseconds(0);
}

const gpu::Buffer& GpuSkinner::posed_vertices() const { return impl_->posed; }
const gpu::Buffer& GpuSkinner::indices() const { return impl_->indices; }
uint32_t GpuSkinner::vertex_count() const { return impl_->vertex_count; }
uint32_t GpuSkinner::index_count() const { return impl_->index_count; }

Result<PosedMesh> GpuSkinner::read_back() const {
  std::vector<sh::SkinVertexGpu> verts(impl_->vertex_count);
  SVX_TRY(gpu::readback(*impl_->ctx, impl_->posed, std::span<sh::SkinVertexGpu>(verts)));
  PosedMesh out;
  out.positions_mm.resize(verts.size());
  out.normals.resize(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) {
    out.positions_mm[i] = glm::vec3(verts[i].position_mm);
    out.normals[i] = glm::vec3(verts[i].normal);
  }
  return out;
}

Result<std::vector<JointWeights>> rig_internal::weights_gpu(gpu::Context& ctx, const std::vector<sh::RigJointGpu>& table,
                                                          const std::vector<glm::vec4>& points_owner) {
  if (table.empty() || points_owner.empty()) return std::vector<JointWeights>{};
  const uint32_t n = uint32_t(points_owner.size());
  auto pipe = gpu::ComputePipeline::create(ctx, {.spirv = kRigTestWeightsCompSpv, .storage_buffer_count = 3,
                                                 .push_constant_size = sizeof(sh::DispatchBase),
                                                 .specialization = {64}, .debug_name = "rig_test_weights"});
  if (!pipe) return pipe.error();
  auto host = [&](VkDeviceSize size, const char* name) {
    return gpu::Buffer::create(ctx, {.size = size, .memory = gpu::MemoryKind::HostVisible, .debug_name = name});
  };
  auto joints = host(table.size() * sizeof(sh::RigJointGpu), "weights joints");
  auto points = host(n * sizeof(glm::vec4), "weights points");
  auto out = host(n * 2 * sizeof(glm::uvec4), "weights out");
  if (!joints) return joints.error();
  if (!points) return points.error();
  if (!out) return out.error();
  std::memcpy(joints->mapped(), table.data(), table.size() * sizeof(sh::RigJointGpu));
  std::memcpy(points->mapped(), points_owner.data(), n * sizeof(glm::vec4));
  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 3});
  if (!pool) return pool.error();
  auto set = pool->allocate_storage_set(ctx, *pipe, {{0, &*joints}, {1, &*points}, {2, &*out}});
  if (!set) return set.error();
  Status st = ctx.submit_and_wait([&](VkCommandBuffer cmd) -> Status {
    pipe->bind(cmd);
    pipe->bind_set(cmd, *set);
    auto pieces = gpu::dispatch_1d(ctx, cmd, *pipe, n, 64);
    if (!pieces) return pieces.error();
    return ok_status();
  });
  if (!st) return st.error();
  const glm::uvec4* words = static_cast<const glm::uvec4*>(out->mapped());
  std::vector<JointWeights> result(n);
  for (uint32_t i = 0; i < n; ++i) {
    const glm::uvec4 j = words[2 * i], w = words[2 * i + 1];
    for (int k = 0; k < 4; ++k) {
      float wk;
      std::memcpy(&wk, &w[k], 4);
      result[i].joints[size_t(k)] = uint16_t(j[k]);
      result[i].weights[size_t(k)] = wk;
      if (wk > 0.0f) result[i].count = k + 1;
    }
  }
  return result;
}

}  // namespace sonovox
