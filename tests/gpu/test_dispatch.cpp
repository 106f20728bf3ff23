// Compute: f(i) over 200k+ elements checked one by one, the split beyond maxComputeWorkGroupCount,
// three storage buffers + push constants, per-stage timestamps, the binding-range limit.
#include <cstdint>
#include <numeric>
#include <vector>

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>

#include "gpu_test_util.h"
#include "sonovox/shaders/test_fill_comp.h"
#include "sonovox/shaders/test_saxpy_comp.h"

namespace sg = sonovox::gpu;
namespace sh = sonovox::gpu::shader;
using sg::test::make_test_context;

namespace {

uint32_t fill_value(uint32_t i, uint32_t seed) { return (i * 2654435761u) ^ seed; }

sg::ComputePipeline make_fill(const sg::Context& ctx, uint32_t local_size) {
  return SVX_REQUIRE_OK(sg::ComputePipeline::create(ctx, {.spirv = kTestFillCompSpv,
                                                          .storage_buffer_count = 1,
                                                          .push_constant_size = sizeof(sh::TestFillPush),
                                                          .specialization = {local_size},
                                                          .debug_name = "test_fill"}));
}

struct FillRun {
  uint32_t dispatches = 0;
  double ms = -1.0;
};

// Runs test_fill over `count` elements of `out` and times it.
FillRun run_fill(sg::Context& ctx, const sg::ComputePipeline& pipe, sg::Buffer& out, uint32_t count,
                 uint32_t local_size, uint32_t seed) {
  auto pool = SVX_REQUIRE_OK(sg::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 1}));
  const VkDescriptorSet set =
      SVX_REQUIRE_OK(pool.allocate_storage_set(ctx, pipe, {{sh::kTestFillBindingOut, &out}}));
  auto timer = SVX_REQUIRE_OK(sg::TimestampPool::create(ctx, 1));
  FillRun run;
  SVX_REQUIRE_OK(ctx.submit_and_wait([&](VkCommandBuffer cmd) -> sonovox::Status {
    timer.reset(cmd);
    const uint32_t scope = timer.begin(cmd, "fill");
    pipe.bind(cmd);
    pipe.bind_set(cmd, set);
    sh::TestFillPush push{};
    push.seed = seed;
    pipe.push(cmd, push);  // the whole block once; dispatch_1d rewrites its first 16 bytes per piece
    auto n = sg::dispatch_1d(ctx, cmd, pipe, count, local_size);
    if (!n) return n.error();
    run.dispatches = *n;
    timer.end(cmd, scope);
    return sonovox::ok_status();
  }));
  run.ms = SVX_REQUIRE_OK(timer.milliseconds(0));
  return run;
}

}  // namespace

TEST_CASE("a compute kernel writes f(i) to every element", "[vulkan][dispatch]") {
  auto ctx = make_test_context();
  const uint32_t count = 200'003;  // not a multiple of the local size
  const auto kind = GENERATE(sg::MemoryKind::DeviceLocal, sg::MemoryKind::HostVisible);
  auto pipe = make_fill(ctx, 64);
  // One word more than needed: the guard `i >= count` must leave it alone.
  auto out = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = (count + 1) * 4ull, .memory = kind}));
  const uint32_t sentinel = 0xDEADBEEFu;
  std::vector<uint32_t> init(count + 1, 0);
  init[count] = sentinel;
  SVX_REQUIRE_OK(sg::upload(ctx, out, std::span<const uint32_t>(init)));

  const FillRun run = run_fill(ctx, pipe, out, count, 64, 0x5A5A1234u);
  CHECK(run.dispatches == 1);
  CHECK(run.ms >= 0.0);

  std::vector<uint32_t> got(count + 1);
  SVX_REQUIRE_OK(sg::readback(ctx, out, std::span<uint32_t>(got)));
  for (uint32_t i = 0; i < count; ++i) {
    if (got[i] != fill_value(i, 0x5A5A1234u)) FAIL("element " << i << " is " << got[i]);
  }
  CHECK(got[count] == sentinel);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("dispatch_1d splits launches beyond maxComputeWorkGroupCount[0]", "[vulkan][dispatch]") {
  auto ctx = make_test_context();
  const uint32_t max_groups = ctx.limits().max_compute_work_group_count[0];
  // Local size 1 splits cheaply; local size 64 is the real case (> 65535 x 64 elements).
  const uint32_t local_size = GENERATE(1u, 64u);
  const uint64_t wanted = static_cast<uint64_t>(max_groups) * local_size * (local_size == 1 ? 3 : 1) + 12'345;
  if (wanted * 4 > ctx.limits().max_storage_buffer_range) SKIP("the device's group limit is too large to test");
  const auto count = static_cast<uint32_t>(wanted);
  INFO(count << " elements, local size " << local_size << ", max " << max_groups << " groups");

  auto pipe = make_fill(ctx, local_size);
  auto out = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = count * 4ull, .debug_name = "split out"}));
  const FillRun run = run_fill(ctx, pipe, out, count, local_size, 99u);
  const uint64_t groups = (wanted + local_size - 1) / local_size;
  CHECK(run.dispatches == (groups + max_groups - 1) / max_groups);
  CHECK(run.dispatches >= 2);
  CHECK(run.ms >= 0.0);

  std::vector<uint32_t> got(count);
  SVX_REQUIRE_OK(sg::readback(ctx, out, std::span<uint32_t>(got)));
  for (uint32_t i = 0; i < count; ++i) {
    if (got[i] != fill_value(i, 99u)) FAIL("element " << i << " is " << got[i] << " (piece " << i / (max_groups * local_size) << ")");
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("three storage buffers, push constants and per-stage timings", "[vulkan][dispatch]") {
  auto ctx = make_test_context();
  const uint32_t count = 300'000;
  const uint32_t local_size = 128;
  auto pipe = SVX_REQUIRE_OK(sg::ComputePipeline::create(ctx, {.spirv = kTestSaxpyCompSpv,
                                                               .storage_buffer_count = 3,
                                                               .push_constant_size = sizeof(sh::TestSaxpyPush),
                                                               .specialization = {local_size},
                                                               .debug_name = "test_saxpy"}));
  auto fill = make_fill(ctx, 64);
  auto a = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = count * 4ull, .debug_name = "a"}));
  auto b = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = count * 4ull, .debug_name = "b"}));
  auto out = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = count * 4ull, .debug_name = "out"}));
  std::vector<uint32_t> host_a(count);
  std::iota(host_a.begin(), host_a.end(), 1000u);
  SVX_REQUIRE_OK(sg::upload(ctx, a, std::span<const uint32_t>(host_a)));

  auto pool = SVX_REQUIRE_OK(sg::DescriptorPool::create(ctx, {.max_sets = 2, .max_storage_buffers = 4}));
  const VkDescriptorSet fill_set = SVX_REQUIRE_OK(pool.allocate_storage_set(ctx, fill, {{sh::kTestFillBindingOut, &b}}));
  const VkDescriptorSet set = SVX_REQUIRE_OK(pool.allocate_storage_set(
      ctx, pipe, {{sh::kTestSaxpyBindingA, &a}, {sh::kTestSaxpyBindingB, &b}, {sh::kTestSaxpyBindingOut, &out}}));

  auto timer = SVX_REQUIRE_OK(sg::TimestampPool::create(ctx, 2));
  SVX_REQUIRE_OK(ctx.submit_and_wait([&](VkCommandBuffer cmd) -> sonovox::Status {
    timer.reset(cmd);
    const uint32_t s0 = timer.begin(cmd, "fill b");
    fill.bind(cmd);
    fill.bind_set(cmd, fill_set);
    fill.push(cmd, sh::TestFillPush{.seed = 7u});
    if (auto n = sg::dispatch_1d(ctx, cmd, fill, count, 64); !n) return n.error();
    timer.end(cmd, s0);
    sg::compute_barrier(cmd);  // saxpy reads b
    const uint32_t s1 = timer.begin(cmd, "saxpy");
    pipe.bind(cmd);
    pipe.bind_set(cmd, set);
    pipe.push(cmd, sh::TestSaxpyPush{.scale = 3u, .bias = 11u});
    if (auto n = sg::dispatch_1d(ctx, cmd, pipe, count, local_size); !n) return n.error();
    timer.end(cmd, s1);
    return sonovox::ok_status();
  }));

  std::vector<uint32_t> got(count);
  SVX_REQUIRE_OK(sg::readback(ctx, out, std::span<uint32_t>(got)));
  for (uint32_t i = 0; i < count; ++i) {
    const uint32_t expected = host_a[i] * 3u + fill_value(i, 7u) + 11u;
    if (got[i] != expected) FAIL("element " << i << " is " << got[i] << ", expected " << expected);
  }
  const auto stages = SVX_REQUIRE_OK(timer.read());
  REQUIRE(stages.size() == 2);
  CHECK(stages[0].label == "fill b");
  CHECK(stages[1].label == "saxpy");
  for (const sg::StageTiming& s : stages) {
    INFO(s.label << ": " << s.ms << " ms");
    CHECK(s.ms >= 0.0);
    CHECK(s.ms < 60'000.0);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("dispatch_1d refuses what the shader or device cannot take", "[vulkan][dispatch]") {
  auto ctx = make_test_context();
  auto pipe = make_fill(ctx, 64);
  auto small_push = SVX_REQUIRE_OK(sg::ComputePipeline::create(
      ctx, {.spirv = kTestFillCompSpv, .storage_buffer_count = 1, .push_constant_size = 32, .specialization = {64}}));
  const auto try_dispatch = [&](const sg::ComputePipeline& p, uint32_t count, uint32_t local, uint32_t offset) {
    return ctx.submit_and_wait([&](VkCommandBuffer cmd) -> sonovox::Status {
      auto n = sg::dispatch_1d(ctx, cmd, p, count, local, offset);
      return n ? sonovox::ok_status() : sonovox::Status(n.error());
    });
  };
  CHECK(try_dispatch(pipe, 0, 64, 0).ok());  // nothing to do is fine
  auto zero_local = try_dispatch(pipe, 100, 0, 0);
  REQUIRE_FALSE(zero_local.ok());
  CHECK(zero_local.error().code == sonovox::ErrorCode::InvalidArgument);
  auto no_room = try_dispatch(small_push, 100, 64, 24);  // DispatchBase would end at byte 40 > 32
  REQUIRE_FALSE(no_room.ok());
  CHECK(no_room.error().message.find("DispatchBase") != std::string::npos);
  CHECK_FALSE(try_dispatch(pipe, UINT32_MAX - 10, 64, 0).ok());

  auto bad_spirv = sg::ComputePipeline::create(ctx, {.spirv = std::span<const uint32_t>(kTestFillCompSpv).subspan(1)});
  CHECK(bad_spirv.error().code == sonovox::ErrorCode::InvalidArgument);
  auto huge_push = sg::ComputePipeline::create(ctx, {.spirv = kTestFillCompSpv, .push_constant_size = 100'000});
  CHECK(huge_push.error().code == sonovox::ErrorCode::InvalidArgument);
  // More storage buffers than one stage may bind: refused with the limit named, before any Vulkan call.
  const uint32_t max_buffers = ctx.limits().max_per_stage_storage_buffers;
  CHECK(max_buffers >= 19);  // marching cubes binds 19
  if (max_buffers < UINT32_MAX) {
    auto too_many = sg::ComputePipeline::create(ctx, {.spirv = kTestFillCompSpv, .storage_buffer_count = max_buffers + 1});
    REQUIRE_FALSE(too_many.ok());
    CHECK(too_many.error().code == sonovox::ErrorCode::Unsupported);
    CHECK(too_many.error().message.find("maxPerStageDescriptorStorageBuffers") != std::string::npos);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("a storage binding above maxStorageBufferRange is refused", "[vulkan][descriptor]") {
  auto ctx = make_test_context();
  const uint64_t limit = ctx.limits().max_storage_buffer_range;
  CHECK(sg::check_storage_buffer_range(ctx, limit).ok());
  auto over = sg::check_storage_buffer_range(ctx, limit + 1, "volume");
  REQUIRE_FALSE(over.ok());
  CHECK(over.error().code == sonovox::ErrorCode::InvalidArgument);
  CHECK(over.error().message.find("maxStorageBufferRange") != std::string::npos);
  CHECK(over.error().message.find("volume") != std::string::npos);

  if (limit > (512ull << 20)) SKIP("maxStorageBufferRange is " << limit << " bytes: too large to allocate in a test");
  // A real buffer one MiB past the limit (lavapipe: 129 MiB): whole-buffer binding refused, a binding of
  // exactly the limit, or of the tail, accepted.
  auto pipe = make_fill(ctx, 64);
  auto big = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = limit + (1ull << 20), .debug_name = "too big"}));
  auto pool = SVX_REQUIRE_OK(sg::DescriptorPool::create(ctx, {.max_sets = 4, .max_storage_buffers = 4}));
  auto whole = pool.allocate_storage_set(ctx, pipe, {{0, &big}});
  REQUIRE_FALSE(whole.ok());
  INFO(whole.error().message);
  CHECK(whole.error().code == sonovox::ErrorCode::InvalidArgument);
  CHECK(whole.error().message.find("storage binding 0") != std::string::npos);
  CHECK(pool.allocate_storage_set(ctx, pipe, {{0, &big, 0, limit}}).ok());
  CHECK(pool.allocate_storage_set(ctx, pipe, {{0, &big, 1ull << 20, VK_WHOLE_SIZE}}).ok());
  if (ctx.limits().min_storage_buffer_offset_alignment > 1) {
    CHECK_FALSE(pool.allocate_storage_set(ctx, pipe, {{0, &big, 1, 16}}).ok());  // misaligned offset
  }
  CHECK_FALSE(pool.allocate_storage_set(ctx, pipe, std::span<const sg::StorageBinding>()).ok());  // binding 0 missing
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
