// Buffers: upload/readback round trips (device-local via staging, host-visible via memcpy), odd sizes
// and offsets, range errors, device addresses, and move/release/wrap without double destruction.
#include <cstdint>
#include <numeric>
#include <vector>

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>

#include "gpu_test_util.h"

namespace sg = sonovox::gpu;
using sg::test::make_test_context;

namespace {

std::vector<uint8_t> pattern(size_t n, uint32_t seed) {
  std::vector<uint8_t> v(n);
  uint32_t x = seed * 2654435761u + 1;
  for (auto& b : v) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = static_cast<uint8_t>(x >> 24);
  }
  return v;
}

const char* kind_name(sg::MemoryKind k) { return k == sg::MemoryKind::HostVisible ? "host-visible" : "device-local"; }

}  // namespace

TEST_CASE("upload/readback round trip any size at any offset", "[vulkan][buffer]") {
  auto ctx = make_test_context();
  const auto kind = GENERATE(sg::MemoryKind::DeviceLocal, sg::MemoryKind::HostVisible);
  const VkDeviceSize size = GENERATE(1, 3, 4, 1001, 65536 + 7);
  const VkDeviceSize offset = GENERATE(0, 3);
  INFO(kind_name(kind) << " buffer, " << size << " bytes at offset " << offset);

  const VkDeviceSize capacity = size + offset + 5;  // bytes after the range must survive too
  auto buf = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = capacity, .memory = kind, .debug_name = "round trip"}));
  REQUIRE(buf.size() == capacity);
  REQUIRE(buf.host_visible() == (kind == sg::MemoryKind::HostVisible));

  const std::vector<uint8_t> background = pattern(capacity, 1);
  const std::vector<uint8_t> data = pattern(size, 2);
  SVX_REQUIRE_OK(sg::upload(ctx, buf, background.data(), capacity));
  SVX_REQUIRE_OK(sg::upload(ctx, buf, data.data(), size, offset));

  std::vector<uint8_t> whole(capacity, 0);
  SVX_REQUIRE_OK(sg::readback(ctx, buf, whole.data(), capacity));
  for (VkDeviceSize i = 0; i < capacity; ++i) {
    const uint8_t expected = (i >= offset && i < offset + size) ? data[i - offset] : background[i];
    if (whole[i] != expected) FAIL("byte " << i << " is " << int(whole[i]) << ", expected " << int(expected));
  }
  std::vector<uint8_t> part(size, 0);
  SVX_REQUIRE_OK(sg::readback(ctx, buf, part.data(), size, offset));
  CHECK(part == data);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("a transfer larger than the staging chunk goes in pieces", "[vulkan][buffer]") {
  auto ctx = make_test_context();
  const VkDeviceSize size = (64ull << 20) + 12345;  // staging is 64 MiB: two copies each way
  auto buf = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = size, .usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT}));
  std::vector<uint32_t> data(size / 4);
  std::iota(data.begin(), data.end(), 17u);
  SVX_REQUIRE_OK(sg::upload(ctx, buf, std::span<const uint32_t>(data)));
  std::vector<uint32_t> back(data.size(), 0);
  SVX_REQUIRE_OK(sg::readback(ctx, buf, std::span<uint32_t>(back)));
  CHECK(back == data);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("bad sizes and ranges are refused with a reason", "[vulkan][buffer]") {
  auto ctx = make_test_context();
  auto zero = sg::Buffer::create(ctx, {.size = 0});
  REQUIRE_FALSE(zero.ok());
  CHECK(zero.error().code == sonovox::ErrorCode::InvalidArgument);

  auto buf = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 100}));
  std::vector<uint8_t> bytes(200);
  auto past_end = sg::upload(ctx, buf, bytes.data(), 50, 51);
  REQUIRE_FALSE(past_end.ok());
  CHECK(past_end.error().code == sonovox::ErrorCode::InvalidArgument);
  CHECK(past_end.error().message.find("100-byte buffer") != std::string::npos);
  CHECK_FALSE(sg::readback(ctx, buf, bytes.data(), 101).ok());
  CHECK_FALSE(sg::upload(ctx, buf, nullptr, 4).ok());
  CHECK(sg::upload(ctx, buf, bytes.data(), 0, 100).ok());  // empty range at the end: nothing to do

  if (!ctx.features().buffer_device_address) {
    auto addr = sg::Buffer::create(ctx, {.size = 64, .device_address = true});
    CHECK(addr.error().code == sonovox::ErrorCode::Unsupported);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("device addresses when requested", "[vulkan][buffer]") {
  auto ctx = make_test_context();
  if (!ctx.features().buffer_device_address) SKIP("bufferDeviceAddress not supported on " << ctx.info().name);
  auto a = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 4096, .device_address = true}));
  auto b = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 4096, .memory = sg::MemoryKind::HostVisible,
                                                   .device_address = true}));
  auto c = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 4096}));
  CHECK(a.device_address() != 0);
  CHECK(b.device_address() != 0);
  CHECK(a.device_address() != b.device_address());
  CHECK(c.device_address() == 0);
  CHECK((a.usage() & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) != 0);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("host-visible buffers are mapped", "[vulkan][buffer]") {
  auto ctx = make_test_context();
  auto buf = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 40, .memory = sg::MemoryKind::HostVisible}));
  auto words = buf.mapped_span<uint32_t>();
  REQUIRE(words.size() == 10);
  std::iota(words.begin(), words.end(), 100u);
  uint32_t back[10] = {};
  SVX_REQUIRE_OK(sg::readback(ctx, buf, back, sizeof back));
  CHECK(back[9] == 109u);
  auto device_local = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 40}));
  CHECK(device_local.mapped() == nullptr);
  CHECK_THROWS_AS(device_local.mapped_span<uint32_t>(), std::logic_error);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("moving, releasing and wrapping wrappers destroys each handle exactly once", "[vulkan][buffer]") {
  // A second destroy of a handle, or a destroy of a released one, is a validation error; so is a leak
  // at device destruction (checked by the borrowed-device test, whose messenger outlives the Context).
  auto ctx = make_test_context();
  auto a = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 64, .memory = sg::MemoryKind::HostVisible}));
  const VkBuffer handle = a.handle();

  sg::Buffer b = std::move(a);
  CHECK_FALSE(a);  // NOLINT(bugprone-use-after-move): checking the moved-from state is the point
  CHECK(a.handle() == VK_NULL_HANDLE);
  CHECK(b.handle() == handle);
  CHECK(b.mapped() != nullptr);

  auto c = SVX_REQUIRE_OK(sg::Buffer::create(ctx, {.size = 32}));
  c = std::move(b);  // destroys c's first buffer, takes b's
  CHECK(c.handle() == handle);
  CHECK_FALSE(b);  // NOLINT(bugprone-use-after-move)

  // release(): the wrapper forgets, the caller destroys.
  const sg::Buffer::Released raw = c.release();
  CHECK_FALSE(c);
  REQUIRE(raw.buffer == handle);

  {  // Borrowed: using the raw handles through a wrapper does not destroy them.
    sg::Buffer borrowed = sg::Buffer::wrap(ctx.device(), raw.buffer, raw.memory, 64, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                           sg::MemoryKind::DeviceLocal);
    CHECK_FALSE(borrowed.owned());
    const uint32_t v = 42;
    SVX_REQUIRE_OK(sg::upload(ctx, borrowed, &v, 4));
    sg::Buffer moved = std::move(borrowed);
    CHECK(moved.handle() == raw.buffer);
  }
  {  // Owned: the wrapper adopts them and destroys them (once).
    sg::Buffer adopted = sg::Buffer::wrap(ctx.device(), raw.buffer, raw.memory, 64, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                          sg::MemoryKind::DeviceLocal, nullptr, 0, sg::Ownership::Owned);
    CHECK(adopted.owned());
    uint32_t back = 0;
    SVX_REQUIRE_OK(sg::readback(ctx, adopted, &back, 4));
    CHECK(back == 42u);
  }

  // The same for the other wrappers.
  auto pool = SVX_REQUIRE_OK(sg::CommandPool::create(ctx));
  sg::CommandPool pool2 = std::move(pool);
  CHECK_FALSE(pool);  // NOLINT(bugprone-use-after-move)
  auto cmd = SVX_REQUIRE_OK(pool2.allocate());
  pool2.free(cmd);
  auto fence = SVX_REQUIRE_OK(sg::Fence::create(ctx, true));
  sg::Fence fence2 = std::move(fence);
  SVX_REQUIRE_OK(fence2.wait(std::chrono::milliseconds(10)));
  CHECK(SVX_REQUIRE_OK(fence2.signaled()));
  const VkFence raw_fence = fence2.release();
  vkDestroyFence(ctx.device(), raw_fence, nullptr);
  auto timer = SVX_REQUIRE_OK(sg::TimestampPool::create(ctx, 2));
  sg::TimestampPool timer2 = std::move(timer);
  CHECK_FALSE(timer);  // NOLINT(bugprone-use-after-move)
  const VkQueryPool raw_queries = timer2.release();
  {
    sg::TimestampPool borrowed_timer = sg::TimestampPool::wrap(ctx, raw_queries, 2);
    CHECK(borrowed_timer.handle() == raw_queries);
  }
  vkDestroyQueryPool(ctx.device(), raw_queries, nullptr);
  auto dpool = SVX_REQUIRE_OK(sg::DescriptorPool::create(ctx));
  sg::DescriptorPool dpool2;
  dpool2 = std::move(dpool);
  CHECK(dpool2);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
