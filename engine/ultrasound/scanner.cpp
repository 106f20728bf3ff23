// Scanner: the GPU resources of the ultrasound pass and the order its kernels run in.
#include "sonovox/ultrasound/scanner.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "sonovox/shaders/us_axial_comp.h"
#include "sonovox/shaders/us_lateral_comp.h"
#include "sonovox/shaders/us_line_comp.h"
#include "sonovox/shaders/us_points_comp.h"
#include "sonovox/shaders/us_sample_comp.h"
#include "sonovox/shaders/us_scan_convert_comp.h"
#include "sonovox/volume/nano_grid.h"
#include "ultrasound_internal.h"

namespace sonovox {

namespace shader = gpu::shader;
namespace usi = ultrasound_internal;

namespace {

// The sample points as a lattice for the mapping: points[(line * phys_samples + k) * E + e] is
// (x = elevation e, y = sample k, z = line), with node strides that space the exactly mapped points at most
// `spacing_mm` apart (the lateral step taken at the deepest sample, where lines are furthest apart).
PointGrid fan_lattice(const shader::UsParams& u, double spacing_mm) {
  PointGrid g{.dims = {u.elevation_samples, u.phys_samples, u.lines}};
  if (spacing_mm <= 0.0) return g;
  const double line_mm = u.probe_type == shader::kUsProbeLinear
                             ? double(u.dx_mm)
                             : (double(u.radius_mm) + double(u.depth_mm)) * std::abs(double(u.dangle_rad));
  g.stride.x = uint32_t(std::clamp(std::floor(spacing_mm / std::max(double(u.elevation_step_mm), 1e-3)), 1.0, 1.0e6));
  g.stride.y = uint32_t(std::clamp(std::floor(spacing_mm / std::max(double(u.sample_mm), 1e-3)), 1.0, 1.0e6));
  g.stride.z = uint32_t(std::clamp(std::floor(spacing_mm / std::max(line_mm, 1e-3)), 1.0, 1.0e6));
  return g;
}

// kSampleInline: us_sample with inline_points (identity mapping); it is not a stage of its own.
enum Stage { kPoints, kSample, kLine, kAxial, kLateral, kScanConvert, kSampleInline, kStageCount };

struct KernelDesc {
  std::span<const uint32_t> spirv;
  uint32_t bindings;
  const char* name;
};

const KernelDesc kKernels[kStageCount] = {
    {kUsPointsCompSpv, 2, "us_points"}, {kUsSampleCompSpv, 5, "us_sample"},   {kUsLineCompSpv, 4, "us_line"},
    {kUsAxialCompSpv, 4, "us_axial"},   {kUsLateralCompSpv, 5, "us_lateral"}, {kUsScanConvertCompSpv, 4, "us_scan_convert"},
    {kUsSampleCompSpv, 5, "us_sample_inline"},
};

// Buffer sizes of one configuration; buffers are made again when any changes.
struct Shape {
  uint64_t points = 0, samples = 0, bins = 0, pixels = 0, display_samples = 0;
  bool operator==(const Shape&) const = default;
};

}  // namespace

double UltrasoundFrame::total_gpu_ms() const {
  double t = 0;
  for (const StageTime& s : stages) t += s.gpu_ms;
  return t;
}

struct Scanner::Impl {
  gpu::Context* ctx = nullptr;
  glm::dvec3 origin_mm{0.0};
  double voxel_mm = 1.0;
  gpu::Buffer grid, tissues, params, taps;
  gpu::ComputePipeline pipes[kStageCount];
  gpu::DescriptorPool pool;
  VkDescriptorSet sets[kStageCount] = {};
  gpu::TimestampPool timer;
  Shape shape;
  gpu::Buffer points, samples, iq_a, iq_b, line_labels, envelope, baseband, pixels, weights;
  std::shared_ptr<PointMapping> mapping = std::make_shared<IdentityMapping>();

  Status ensure_buffers(const Shape& s);
  Status record(VkCommandBuffer cmd, const shader::UsParams& u);
};

Scanner::Scanner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Scanner::Scanner(Scanner&&) noexcept = default;
Scanner& Scanner::operator=(Scanner&&) noexcept = default;
Scanner::~Scanner() = default;

void Scanner::set_mapping(std::shared_ptr<PointMapping> mapping) {
  impl_->mapping = mapping ? std::move(mapping) : std::make_shared<IdentityMapping>();
}
const PointMapping& Scanner::mapping() const { return *impl_->mapping; }

Result<Scanner> Scanner::create(gpu::Context& ctx, const LabelVolume& body) {
  auto impl = std::make_unique<Impl>();
  impl->ctx = &ctx;
  auto nano = make_nano_grid(body);
  if (!nano) return nano.error();
  impl->origin_mm = nano->origin_mm;
  impl->voxel_mm = nano->voxel_mm;
  const VkDeviceSize grid_bytes = nano->words.size() * 4;
  if (Status st = gpu::check_storage_buffer_range(ctx, grid_bytes, "the body's NanoVDB label grid"); !st) {
    return st.error();
  }
  auto grid = gpu::Buffer::create(ctx, {.size = grid_bytes, .debug_name = "us nano grid"});
  if (!grid) return grid.error();
  impl->grid = std::move(*grid);
  SVX_TRY(gpu::upload(ctx, impl->grid, nano->words.data(), grid_bytes));
  const auto block = usi::tissue_block(body.tissues());
  auto tissues = gpu::Buffer::create(ctx, {.size = sizeof(block), .debug_name = "us tissues"});
  if (!tissues) return tissues.error();
  impl->tissues = std::move(*tissues);
  SVX_TRY(gpu::upload(ctx, impl->tissues, block.data(), sizeof(block)));
  auto params = gpu::Buffer::create(ctx, {.size = sizeof(shader::UsParams), .memory = gpu::MemoryKind::HostVisible,
                                          .debug_name = "us params"});
  if (!params) return params.error();
  impl->params = std::move(*params);
  auto taps = gpu::Buffer::create(ctx, {.size = shader::kUsMaxAxialTaps * sizeof(glm::vec4),
                                        .memory = gpu::MemoryKind::HostVisible, .debug_name = "us axial taps"});
  if (!taps) return taps.error();
  impl->taps = std::move(*taps);
  for (int s = 0; s < kStageCount; ++s) {
    auto pipe = gpu::ComputePipeline::create(ctx, {.spirv = kKernels[s].spirv,
                                                   .storage_buffer_count = kKernels[s].bindings,
                                                   .push_constant_size = sizeof(shader::UsPush),
                                                   .specialization = {shader::kUsLocalSize, s == kSampleInline},
                                                   .debug_name = kKernels[s].name});
    if (!pipe) return pipe.error();
    impl->pipes[s] = std::move(*pipe);
  }
  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = kStageCount, .max_storage_buffers = 32});
  if (!pool) return pool.error();
  impl->pool = std::move(*pool);
  auto timer = gpu::TimestampPool::create(ctx, kStageCount + 1);
  if (!timer) return timer.error();
  impl->timer = std::move(*timer);
  return Scanner(std::move(impl));
}

Status Scanner::Impl::ensure_buffers(const Shape& s) {
  if (s == shape && points) return ok_status();
  struct B { gpu::Buffer* dst; uint64_t size; gpu::MemoryKind kind; const char* name; };
  const B list[] = {
      {&points, s.points * 16, gpu::MemoryKind::DeviceLocal, "us points"},
      {&samples, s.samples * sizeof(shader::UsSample), gpu::MemoryKind::DeviceLocal, "us samples"},
      {&iq_a, s.bins * 16, gpu::MemoryKind::DeviceLocal, "us iq a"},
      {&iq_b, s.bins * 16, gpu::MemoryKind::DeviceLocal, "us iq b"},
      {&line_labels, s.bins * 4, gpu::MemoryKind::HostVisible, "us line labels"},
      {&envelope, s.bins * 4, gpu::MemoryKind::HostVisible, "us envelope"},
      {&baseband, s.bins * 8, gpu::MemoryKind::DeviceLocal, "us baseband"},
      {&pixels, s.pixels * 4, gpu::MemoryKind::HostVisible, "us pixels"},
      {&weights, s.display_samples * shader::kUsLateralStride * 4, gpu::MemoryKind::HostVisible, "us lateral weights"},
  };
  shape = {};
  if (Status st = pool.reset(); !st) return st;
  for (const B& b : list) {
    *b.dst = gpu::Buffer{};
    if (Status st = gpu::check_storage_buffer_range(*ctx, b.size, b.name); !st) return st;
    auto buf = gpu::Buffer::create(*ctx, {.size = b.size, .memory = b.kind, .debug_name = b.name});
    if (!buf) return buf.error();
    *b.dst = std::move(*buf);
  }
  const std::initializer_list<gpu::StorageBinding> bindings[kStageCount] = {
      {{0, &params}, {1, &points}},
      {{0, &params}, {1, &grid}, {2, &tissues}, {3, &points}, {4, &samples}},
      {{0, &params}, {1, &samples}, {2, &iq_a}, {3, &line_labels}},
      {{0, &params}, {1, &taps}, {2, &iq_a}, {3, &iq_b}},
      {{0, &params}, {1, &iq_b}, {2, &envelope}, {3, &baseband}, {4, &weights}},
      {{0, &params}, {1, &baseband}, {2, &line_labels}, {3, &pixels}},
      {{0, &params}, {1, &grid}, {2, &tissues}, {3, &points}, {4, &samples}},
  };
  for (int k = 0; k < kStageCount; ++k) {
    auto set = pool.allocate_storage_set(*ctx, pipes[k], bindings[k]);
    if (!set) return set.error();
    sets[k] = *set;
  }
  shape = s;
  return ok_status();
}

Status Scanner::Impl::record(VkCommandBuffer cmd, const shader::UsParams& u) {
  // us_sample: one invocation per kUsSampleChunk consecutive physical samples of a line.
  const uint32_t sample_chunks = u.lines * ((u.phys_samples + shader::kUsSampleChunk - 1) / shader::kUsSampleChunk);
  // us_axial: kUsAxialRun consecutive display samples per invocation; us_lateral: kUsLateralRun lines.
  const uint32_t axial_runs = u.lines * ((u.samples + shader::kUsAxialRun - 1) / shader::kUsAxialRun);
  const uint32_t lateral_runs = u.samples * ((u.lines + shader::kUsLateralRun - 1) / shader::kUsLateralRun);
  const uint32_t counts[kStageCount] = {
      uint32_t(shape.points), sample_chunks, u.lines,
      axial_runs,             lateral_runs,  uint32_t(shape.pixels), sample_chunks};
  const char* labels[kStageCount] = {"points", "sample", "line", "axial", "lateral", "scan_convert", "sample"};
  const bool fused = mapping->is_identity();
  timer.reset(cmd);
  auto run = [&](int k) -> Status {
    if (k == kSample && fused) k = kSampleInline;
    const uint32_t scope = timer.begin(cmd, labels[k]);
    if (k == kPoints && fused) {  // the points are computed inside us_sample
      timer.end(cmd, scope);
      return ok_status();
    }
    pipes[k].bind(cmd);
    pipes[k].bind_set(cmd, sets[k]);
    auto n = gpu::dispatch_1d(*ctx, cmd, pipes[k], counts[k], shader::kUsLocalSize);
    timer.end(cmd, scope);
    gpu::compute_barrier(cmd);
    if (!n) return n.error();
    return ok_status();
  };
  if (Status st = run(kPoints); !st) return st;
  const uint32_t scope = timer.begin(cmd, "mapping");
  if (Status st = mapping->record_grid(*ctx, cmd, points, fan_lattice(u, mapping->grid_spacing_mm())); !st) {
    return fail(st.error().code, "point mapping '", mapping->name(), "': ", st.error().message);
  }
  timer.end(cmd, scope);
  gpu::compute_barrier(cmd);
  for (int k = kSample; k <= kScanConvert; ++k) {
    if (Status st = run(k); !st) return st;
  }
  return ok_status();
}

Result<UltrasoundFrame> Scanner::scan(const ProbeDesc& probe, const ProbePlacement& placement,
                                      const ScanOptions& options) {
  SVX_TRY(validate(probe, placement));
  Impl& m = *impl_;
  UltrasoundFrame f;
  f.frame = make_probe_frame(placement);
  f.fan = fan_geometry(probe);
  const shader::UsParams u = usi::make_params(probe, f.frame, m.origin_mm, m.voxel_mm);
  const Shape shape{uint64_t(u.lines) * u.phys_samples * u.elevation_samples, uint64_t(u.lines) * u.phys_samples,
                    uint64_t(u.lines) * u.samples, uint64_t(u.image_width) * u.image_height, u.samples};
  SVX_TRY(m.ensure_buffers(shape));
  std::memcpy(m.params.mapped(), &u, sizeof(u));
  const usi::AxialKernel kernel = usi::axial_kernel(probe);
  std::memcpy(m.taps.mapped(), kernel.taps.data(), kernel.taps.size() * sizeof(glm::vec4));
  const std::vector<float> weights = usi::lateral_weights(probe);
  std::memcpy(m.weights.mapped(), weights.data(), weights.size() * sizeof(float));
  if (Status st = m.ctx->submit_and_wait([&](VkCommandBuffer cmd) { return m.record(cmd, u); }); !st) {
    return st.error();
  }
  auto timings = m.timer.read();
  if (!timings) return timings.error();
  for (const gpu::StageTiming& t : *timings) f.stages.push_back({t.label, t.ms});

  f.width = probe.image_width;
  f.height = probe.image_height;
  const auto px = m.pixels.mapped_span<const uint32_t>();
  f.image.resize(shape.pixels);
  f.labels.resize(shape.pixels);
  f.mask.resize(shape.pixels);
  for (size_t i = 0; i < shape.pixels; ++i) {
    f.image[i] = uint8_t(px[i] & 0xFF);
    f.labels[i] = uint8_t((px[i] >> 8) & 0xFF);
    f.mask[i] = uint8_t((px[i] >> 16) & 0xFF);
  }
  f.lines = probe.lines;
  f.samples = probe.samples;
  if (options.read_envelope) {
    const auto env = m.envelope.mapped_span<const float>();
    f.envelope.assign(env.begin(), env.begin() + shape.bins);
    const auto lab = m.line_labels.mapped_span<const uint32_t>();
    f.line_labels.resize(shape.bins);
    for (size_t i = 0; i < shape.bins; ++i) f.line_labels[i] = uint8_t(lab[i]);
  }
  return f;
}

}  // namespace sonovox
