// Marching cubes in compute shaders against the CPU reference: same triangles, vertex positions within
// 1e-4 voxel, on random label grids (skin and all tissues at once) and on the phantom. Validation on.
#include <catch2/catch_test_macros.hpp>
#include <glm/geometric.hpp>

#include "gpu_test_util.h"
#include "mesh/mesh_internal.h"
#include "mesh_test_util.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;

namespace {

void require_same(const MeshSet& gpu, const MeshSet& cpu, double voxel_mm) {
  REQUIRE(gpu.layers.size() == cpu.layers.size());
  for (size_t i = 0; i < cpu.layers.size(); ++i) {
    const SurfaceMesh &g = gpu.layers[i], &c = cpu.layers[i];
    INFO("layer " << int(c.label));
    CHECK(g.label == c.label);
    CHECK(g.name == c.name);
    REQUIRE(g.vertex_count() == c.vertex_count());
    REQUIRE(g.indices == c.indices);  // same triangles, here even in the same order
    size_t far = 0, normal_off = 0;
    for (size_t v = 0; v < c.vertex_count(); ++v) {
      far += glm::length(glm::dvec3(g.positions_mm[v]) - glm::dvec3(c.positions_mm[v])) > 1e-4 * voxel_mm;
      normal_off += glm::length(g.normals[v] - c.normals[v]) > 1e-4f;
    }
    CHECK(far == 0);
    CHECK(normal_off == 0);
  }
}

}  // namespace

TEST_CASE("GPU marching cubes equals the CPU reference on a random label grid", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const LabelVolume v = mesh_test::make_random({45, 37, 40}, 21, {180, 84, 136, 92}, 2, 0.2);
  for (const LayerSelection& sel : {LayerSelection::skin_only(), LayerSelection::all_labels(), LayerSelection{false, {136, 92}}}) {
    auto cpu = marching_cubes_cpu(v, {sel});
    REQUIRE(cpu.ok());
    GpuMeshTiming timing;
    auto gpu = marching_cubes_gpu(ctx, v, {sel}, &timing);
    if (!gpu) FAIL(gpu.error().message);
    CHECK(cpu->triangle_count() > 1000);
    require_same(*gpu, *cpu, v.voxel_mm());
    CHECK(timing.gpu_ms > 0);
    CHECK(timing.stages_ms.size() == 4);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("GPU marching cubes of the phantom's tissues equals the CPU reference and is closed", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  auto phantom = make_phantom({.voxel_mm = 4.0});
  REQUIRE(phantom.ok());
  for (const LayerSelection& sel : {LayerSelection::skin_only(), LayerSelection::all_labels()}) {
    auto cpu = marching_cubes_cpu(*phantom, {sel});
    REQUIRE(cpu.ok());
    auto gpu = marching_cubes_gpu(ctx, *phantom, {sel});
    if (!gpu) FAIL(gpu.error().message);
    require_same(*gpu, *cpu, phantom->voxel_mm());
    if (sel.skin) CHECK(mesh_stats(*gpu).watertight);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("GPU marching cubes emitted in many chunks, keys over two bindings, equals the CPU reference", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const LabelVolume v = mesh_test::make_random({45, 37, 40}, 22, {180, 84, 136}, 2, 0.2);
  auto cpu = marching_cubes_cpu(v, {LayerSelection::all_labels()});
  REQUIRE(cpu.ok());
  mesh_internal::gpu_output_chunk_bytes_for_tests() = 256 * 1024;  // ~8k vertices, ~21k triangles a chunk
  mesh_internal::gpu_key_split_for_tests() = uint32_t(cpu->vertex_count() / 2);
  auto gpu = marching_cubes_gpu(ctx, v, {LayerSelection::all_labels()});
  mesh_internal::gpu_output_chunk_bytes_for_tests() = 0;
  mesh_internal::gpu_key_split_for_tests() = 0;
  if (!gpu) FAIL(gpu.error().message);
  CHECK(cpu->triangle_count() > 100'000);  // several chunks
  require_same(*gpu, *cpu, v.voxel_mm());
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("GPU marching cubes of an all-air grid is empty", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  auto v = LabelVolume::from_slices({16, 16, 16, 1.0, {}}, [](int, uint8_t* out) {
    std::fill(out, out + 256, uint8_t(0));
    return ok_status();
  });
  REQUIRE(v.ok());
  auto gpu = marching_cubes_gpu(ctx, *v, {});
  REQUIRE(gpu.ok());
  CHECK(gpu->triangle_count() == 0);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
