// The GPU grid matches the CPU grid exactly: random points sampled in a compute shader through PNanoVDB
// (shaders/nano_labels.glsl) against OpenVDB on the CPU, on the phantom and on a random label grid.
#include <random>
#include <vector>

#include <catch2/catch_test_macros.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/shaders/nano_sample_bda_comp.h"
#include "sonovox/shaders/nano_sample_comp.h"
#include "sonovox/volume/png_stack.h"
#include "test_support.h"
#include "sonovox/volume/nano_grid.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;

namespace {

enum class GridAccess { Binding, DeviceAddress };

// Samples `points` on the GPU; returns the labels. The grid is reached through a storage-buffer binding or
// through its buffer device address (needed above maxStorageBufferRange).
std::vector<uint32_t> gpu_sample(gpu::Context& ctx, const NanoLabelGrid& nano, const std::vector<glm::ivec4>& points,
                                 GridAccess access) {
  const bool bda = access == GridAccess::DeviceAddress;
  auto pipe = bda ? gpu::ComputePipeline::create(ctx, {.spirv = kNanoSampleBdaCompSpv,
                                                       .storage_buffer_count = 2,
                                                       .push_constant_size = sizeof(gpu::shader::NanoSampleBdaPush),
                                                       .specialization = {gpu::shader::kNanoSampleLocalSize},
                                                       .debug_name = "nano_sample_bda"})
                  : gpu::ComputePipeline::create(ctx, {.spirv = kNanoSampleCompSpv,
                                                       .storage_buffer_count = 3,
                                                       .push_constant_size = sizeof(gpu::shader::NanoSamplePush),
                                                       .specialization = {gpu::shader::kNanoSampleLocalSize},
                                                       .debug_name = "nano_sample"});
  REQUIRE(pipe.ok());
  const VkDeviceSize grid_bytes = nano.words.size() * 4;
  auto grid = gpu::Buffer::create(ctx, {.size = grid_bytes, .device_address = bda, .debug_name = "nano grid"});
  auto pts = gpu::Buffer::create(ctx, {.size = points.size() * sizeof(glm::ivec4), .debug_name = "points"});
  auto out = gpu::Buffer::create(ctx, {.size = points.size() * 4, .debug_name = "labels"});
  REQUIRE(grid.ok());
  REQUIRE(pts.ok());
  REQUIRE(out.ok());
  REQUIRE(gpu::upload(ctx, *grid, nano.words.data(), grid_bytes).ok());
  REQUIRE(gpu::upload(ctx, *pts, points.data(), points.size() * sizeof(glm::ivec4)).ok());
  auto pool = gpu::DescriptorPool::create(ctx, {.max_sets = 1, .max_storage_buffers = 3});
  REQUIRE(pool.ok());
  auto set = bda ? pool->allocate_storage_set(ctx, *pipe, {{gpu::shader::kNanoSampleBdaBindingPoints, &*pts},
                                                           {gpu::shader::kNanoSampleBdaBindingOut, &*out}})
                 : pool->allocate_storage_set(ctx, *pipe, {{gpu::shader::kNanoSampleBindingGrid, &*grid},
                                                           {gpu::shader::kNanoSampleBindingPoints, &*pts},
                                                           {gpu::shader::kNanoSampleBindingOut, &*out}});
  REQUIRE(set.ok());
  Status st = ctx.submit_and_wait([&](VkCommandBuffer cmd) -> Status {
    pipe->bind(cmd);
    pipe->bind_set(cmd, *set);
    if (bda) {
      gpu::shader::NanoSampleBdaPush push{};
      const uint64_t address = grid->device_address();
      push.grid_address = {uint32_t(address), uint32_t(address >> 32), 0u, 0u};
      pipe->push(cmd, push);
    }
    auto n = gpu::dispatch_1d(ctx, cmd, *pipe, uint32_t(points.size()), gpu::shader::kNanoSampleLocalSize);
    if (!n) return n.error();
    return ok_status();
  });
  REQUIRE(st.ok());
  std::vector<uint32_t> labels(points.size());
  REQUIRE(gpu::readback(ctx, *out, labels.data(), labels.size() * 4).ok());
  return labels;
}

// Random points over the bounding box grown by `margin` voxels (outside points must read 0).
std::vector<glm::ivec4> random_points(const IndexBox& box, int n, int margin, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<glm::ivec4> pts(n);
  std::uniform_int_distribution<int> dx(box.min.x - margin, box.max.x + margin);
  std::uniform_int_distribution<int> dy(box.min.y - margin, box.max.y + margin);
  std::uniform_int_distribution<int> dz(box.min.z - margin, box.max.z + margin);
  for (auto& p : pts) p = {dx(rng), dy(rng), dz(rng), 0};
  return pts;
}

void check_matches(gpu::Context& ctx, const LabelVolume& vol, int n, uint32_t seed,
                   GridAccess access = GridAccess::Binding) {
  auto nano = make_nano_grid(vol);
  REQUIRE(nano.ok());
  const auto pts = random_points(vol.active_bbox(), n, 12, seed);
  const auto labels = gpu_sample(ctx, *nano, pts, access);
  size_t mismatches = 0, non_air = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const glm::ivec3 ijk(pts[i]);
    const uint32_t cpu = vol.label_at(ijk);
    non_air += cpu != 0;
    if (labels[i] != cpu || nano->label_at(ijk) != cpu) {
      if (++mismatches <= 5) {
        UNSCOPED_INFO("at " << ijk.x << "," << ijk.y << "," << ijk.z << " gpu " << labels[i] << " cpu " << cpu);
      }
    }
  }
  CHECK(mismatches == 0);
  CHECK(non_air > size_t(n) / 10);  // the points really probe the body, not only air
  INFO(ctx.validation_report());
  CHECK(ctx.validation_message_count() == 0);
}

}  // namespace

TEST_CASE("GPU samples of the phantom's NanoVDB grid equal the CPU grid at 250k random points") {
  auto ctx = gpu::Context::create({.validation = true});
  REQUIRE(ctx.ok());
  auto phantom = make_phantom({.voxel_mm = 4.0});
  REQUIRE(phantom.ok());
  check_matches(*ctx, *phantom, 250'000, 1234);
}

TEST_CASE("GPU samples of a random label grid (leaves, tiles and air) equal the CPU grid") {
  auto ctx = gpu::Context::create({.validation = true});
  REQUIRE(ctx.ok());
  const uint8_t labels[] = {84, 92, 108, 136, 180, 204, 2, 128};
  SliceStackGeometry g{70, 45, 60, 1.0, {-3, 5, 7}};
  auto vol = LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
    std::mt19937 rng(uint32_t(k) * 7919u + 17u);
    for (int y = 0; y < g.height; ++y) {
      for (int x = 0; x < g.width; ++x) {
        uint8_t v;
        if (x < 24 && y < 16 && k < 32) v = 180;                 // uniform blocks → tiles
        else if (x > 60 || (k > 40 && y > 30)) v = 0;            // air
        else v = labels[rng() % 8];                              // random → leaves
        out[y * g.width + x] = v;
      }
    }
    return ok_status();
  });
  REQUIRE(vol.ok());
  check_matches(*ctx, *vol, 200'000, 99);
}

TEST_CASE("the grid read through its buffer device address matches too (phantom, 4 mm)") {
  auto ctx = gpu::Context::create({.validation = true});
  REQUIRE(ctx.ok());
  REQUIRE(ctx->features().buffer_device_address);
  auto phantom = make_phantom({.voxel_mm = 4.0});
  REQUIRE(phantom.ok());
  check_matches(*ctx, *phantom, 100'000, 4321, GridAccess::DeviceAddress);
}

TEST_CASE("AustinMan 1 mm: a grid larger than one storage binding is sampled exactly through its address") {
  SVX_REQUIRE_AUSTINMAN(folder, "1mm");
  auto ctx = gpu::Context::create({.validation = true});
  REQUIRE(ctx.ok());
  auto body = load_png_stack({folder});
  REQUIRE(body.ok());
  auto nano = make_nano_grid(*body);
  REQUIRE(nano.ok());
  // The point of the test: this grid does not fit one binding on lavapipe (128 MiB).
  CHECK(nano->words.size() * 4 > ctx->limits().max_storage_buffer_range);
  check_matches(*ctx, *body, 300'000, 777, GridAccess::DeviceAddress);
}
