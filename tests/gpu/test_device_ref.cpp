// Lifetimes (gpu::DeviceRef): objects made on a Context keep its device alive, so any destruction order is
// safe; work that outlasted the submit timeout is waited for before anything it uses is freed (validation
// would report vkDestroyBuffer / vkFreeMemory of an object in use); the timeout is an ErrorCode::Timeout
// naming the setting; SONOVOX_GPU_TIMEOUT is parsed and validated.
#include <cstdlib>
#include <optional>

#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "sonovox/shaders/test_fill_comp.h"

namespace sg = sonovox::gpu;
namespace sh = sonovox::gpu::shader;

namespace {

sg::Context make_context(std::chrono::milliseconds timeout) {
  auto ctx = sg::Context::create({.validation = true, .app_name = "sonovox-tests", .submit_timeout = timeout});
  if (!ctx) FAIL("gpu::Context::create failed: " << ctx.error().message);
  return std::move(ctx).value();
}

}  // namespace

TEST_CASE("objects outlive their Context safely: the device goes with the last of them", "[vulkan][lifetime]") {
  std::optional<sg::Context> ctx = make_context(std::chrono::minutes(10));
  const VkDevice device = ctx->device();
  auto buf = SVX_REQUIRE_OK(sg::Buffer::create(*ctx, {.size = 4096, .memory = sg::MemoryKind::HostVisible}));
  auto pool = SVX_REQUIRE_OK(sg::CommandPool::create(*ctx));
  buf.mapped_span<uint32_t>()[7] = 0xC0FFEEu;
  CHECK(sg::DeviceRef(device).shared());
  ctx.reset();  // the host drops its Context first (what `sonovox batch` did before: SIGABRT in vkDestroyBuffer)
  // The Context's state lives on for the objects made on it: the device and the memory are still there.
  CHECK(sg::DeviceRef(device).shared());
  CHECK(buf.mapped_span<uint32_t>()[7] == 0xC0FFEEu);
  {
    sg::Buffer moved = std::move(buf);  // moving keeps the share
    pool = sg::CommandPool();           // one object gone: the device stays for the buffer
    CHECK(sg::DeviceRef(device).shared());
  }
  // The last object is gone: so is the Context's state (its device was destroyed after the buffer).
  CHECK_FALSE(sg::DeviceRef(device).shared());
}

TEST_CASE("a submission that outlasts the timeout: a Timeout error, and nothing it uses is freed early",
          "[vulkan][lifetime][timeout]") {
  auto ctx = make_context(std::chrono::milliseconds(1));
  const uint32_t count = 8u << 20;  // 32 MiB written 24 times: far longer than 1 ms on any driver
  {
    auto pipe = SVX_REQUIRE_OK(sg::ComputePipeline::create(
        ctx, {.spirv = kTestFillCompSpv, .storage_buffer_count = 1, .push_constant_size = sizeof(sh::TestFillPush),
              .specialization = {64}, .debug_name = "test_fill"}));
    auto out = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = count * 4ull}));
    auto dpool = SVX_REQUIRE_OK(sg::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 1}));
    const VkDescriptorSet set = SVX_REQUIRE_OK(dpool.allocate_storage_set(ctx, pipe, {{sh::kTestFillBindingOut, &out}}));
    sonovox::Status st = ctx.submit_and_wait([&](VkCommandBuffer cmd) -> sonovox::Status {
      pipe.bind(cmd);
      pipe.bind_set(cmd, set);
      for (uint32_t k = 0; k < 24; ++k) {
        sh::TestFillPush push{};
        push.seed = k;
        pipe.push(cmd, push);
        auto n = sg::dispatch_1d(ctx, cmd, pipe, count, 64);
        if (!n) return n.error();
        sg::compute_barrier(cmd);
      }
      return sonovox::ok_status();
    });
    REQUIRE_FALSE(st);
    CHECK(st.error().code == sonovox::ErrorCode::Timeout);
    CHECK(st.error().message.find("did not finish within") != std::string::npos);
    CHECK(st.error().message.find("SONOVOX_GPU_TIMEOUT") != std::string::npos);
    // `out`, the set's pool and the pipeline are destroyed here while the GPU may still be filling `out`:
    // each waits for the queue first, or validation reports the destruction of an object in use.
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
  // The context stays usable once the work is over (with a sane timeout the next submit succeeds).
  auto small = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 64, .memory = sg::MemoryKind::HostVisible}));
  CHECK(small.size() == 64);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("SONOVOX_GPU_TIMEOUT sets the default submit timeout; a bad value is refused by name", "[vulkan][timeout]") {
  const char* old = std::getenv("SONOVOX_GPU_TIMEOUT");
  const std::string saved = old ? old : "";
  setenv("SONOVOX_GPU_TIMEOUT", "2.5", 1);
  CHECK(sg::submit_timeout_from_env() == std::chrono::milliseconds(2500));
  CHECK(sg::ContextDesc{}.submit_timeout == std::chrono::milliseconds(2500));
  setenv("SONOVOX_GPU_TIMEOUT", "soon", 1);
  CHECK(sg::submit_timeout_from_env() == sg::kDefaultSubmitTimeout);
  auto bad = sg::Context::create({.validation = true});
  REQUIRE_FALSE(bad);
  CHECK(bad.error().code == sonovox::ErrorCode::InvalidArgument);
  CHECK(bad.error().message.find("SONOVOX_GPU_TIMEOUT='soon'") != std::string::npos);
  setenv("SONOVOX_GPU_TIMEOUT", "-3", 1);
  CHECK(sg::submit_timeout_from_env() == sg::kDefaultSubmitTimeout);
  if (old) setenv("SONOVOX_GPU_TIMEOUT", saved.c_str(), 1); else unsetenv("SONOVOX_GPU_TIMEOUT");
  CHECK(sg::ContextDesc{}.submit_timeout == sg::submit_timeout_from_env());
}
