// Marching cubes in compute shaders against the CPU reference: same triangles up to order, vertex
// positions within 1e-4 voxel, on random label grids (skin and all tissues at once) and on the phantom. Validation on.
#include <algorithm>
#include <map>
#include <numeric>

#include <catch2/catch_test_macros.hpp>
#include <glm/geometric.hpp>

#include "gpu_test_util.h"
#include "mesh/mesh_internal.h"
#include "mesh_test_util.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;

namespace {

// A marching-cubes vertex sits on one grid edge: the two coordinates across it are whole voxels, the one
// along it is 0.1-0.9 of the way. (x, y, z, axis) with the along-coordinate floored names the edge.
std::array<int64_t, 4> edge_of(glm::vec3 p_mm, const glm::dvec3& origin_mm, double voxel_mm) {
  const glm::dvec3 ijk = (glm::dvec3(p_mm) - origin_mm) / voxel_mm;
  int axis = 0;
  for (int a = 1; a < 3; ++a) {
    if (std::abs(ijk[a] - std::round(ijk[a])) > std::abs(ijk[axis] - std::round(ijk[axis]))) axis = a;
  }
  std::array<int64_t, 4> e{};
  for (int a = 0; a < 3; ++a) e[size_t(a)] = int64_t(a == axis ? std::floor(ijk[a]) : std::round(ijk[a]));
  e[3] = axis;
  return e;
}

// Triangles as sorted lists of vertex numbers in `to`, each rotated to start at its smallest (winding kept).
std::vector<std::array<uint32_t, 3>> canonical(const std::vector<uint32_t>& indices, const std::vector<uint32_t>& to) {
  std::vector<std::array<uint32_t, 3>> t;
  for (size_t i = 0; i + 2 < indices.size(); i += 3) {
    std::array<uint32_t, 3> a{to[indices[i]], to[indices[i + 1]], to[indices[i + 2]]};
    std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end());
    t.push_back(a);
  }
  std::sort(t.begin(), t.end());
  return t;
}

// Same layers, the same vertex on every crossed edge (positions and normals within 1e-4 voxel) and the
// same triangles with the same winding, in whatever order either side emits them.
void require_same(const MeshSet& gpu, const MeshSet& cpu, const LabelVolume& volume) {
  const double voxel_mm = volume.voxel_mm();
  REQUIRE(gpu.layers.size() == cpu.layers.size());
  for (size_t i = 0; i < cpu.layers.size(); ++i) {
    const SurfaceMesh &g = gpu.layers[i], &c = cpu.layers[i];
    INFO("layer " << int(c.label));
    CHECK(g.label == c.label);
    CHECK(g.name == c.name);
    REQUIRE(g.vertex_count() == c.vertex_count());
    REQUIRE(g.indices.size() == c.indices.size());
    std::map<std::array<int64_t, 4>, uint32_t> cpu_vertex;
    for (size_t v = 0; v < c.vertex_count(); ++v) {
      cpu_vertex.emplace(edge_of(c.positions_mm[v], volume.origin_mm(), voxel_mm), uint32_t(v));
    }
    REQUIRE(cpu_vertex.size() == c.vertex_count());  // one vertex per edge and layer
    std::vector<uint32_t> to_cpu(g.vertex_count()), identity(c.vertex_count());
    std::iota(identity.begin(), identity.end(), 0u);
    size_t unmatched = 0, far = 0, normal_off = 0;
    for (size_t v = 0; v < g.vertex_count(); ++v) {
      const auto it = cpu_vertex.find(edge_of(g.positions_mm[v], volume.origin_mm(), voxel_mm));
      if (it == cpu_vertex.end()) { ++unmatched; continue; }
      to_cpu[v] = it->second;
      far += glm::length(glm::dvec3(g.positions_mm[v]) - glm::dvec3(c.positions_mm[it->second])) > 1e-4 * voxel_mm;
      normal_off += glm::length(g.normals[v] - c.normals[it->second]) > 1e-4f;
    }
    REQUIRE(unmatched == 0);
    CHECK(far == 0);
    CHECK(normal_off == 0);
    CHECK(canonical(g.indices, to_cpu) == canonical(c.indices, identity));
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
    require_same(*gpu, *cpu, v);
    CHECK(timing.gpu_ms > 0);
    CHECK(timing.stages_ms.size() == (sel.skin ? 3u : 4u));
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
    require_same(*gpu, *cpu, *phantom);
    if (sel.skin) CHECK(mesh_stats(*gpu).watertight);
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("GPU marching cubes emitted in many chunks, row masks over two bindings, equals the CPU reference", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const LabelVolume v = mesh_test::make_random({45, 37, 40}, 22, {180, 84, 136}, 2, 0.2);
  // In place (the layers' own arrays imported as buffers; lavapipe has VK_EXT_external_memory_host) and
  // through the shared buffers that are copied out; written through buffer device addresses and through
  // storage-buffer bindings.
  for (int variant = 0; variant < 4; ++variant) {
    const bool copy = variant & 1, bindings = variant & 2;
    for (const LayerSelection& sel : {LayerSelection::all_labels(), LayerSelection::skin_only()}) {
      INFO((copy ? "shared buffers, " : "in place, ") << (bindings ? "bindings, " : "device addresses, ")
                                                       << (sel.skin ? "skin" : "all labels"));
      mesh_internal::gpu_emit_bindings_for_tests() = bindings;
      auto cpu = marching_cubes_cpu(v, {sel});
      REQUIRE(cpu.ok());
      mesh_internal::gpu_output_chunk_bytes_for_tests() = sel.skin ? 32 * 1024 : 256 * 1024;  // several chunks
      mesh_internal::gpu_mask_split_for_tests() = 40;  // most pairs' row masks in the second binding
      mesh_internal::gpu_copy_outputs_for_tests() = copy;
      GpuMeshTiming timing;
      auto gpu = marching_cubes_gpu(ctx, v, {sel}, &timing);
      mesh_internal::gpu_output_chunk_bytes_for_tests() = 0;
      mesh_internal::gpu_mask_split_for_tests() = 0;
      mesh_internal::gpu_copy_outputs_for_tests() = false;
      mesh_internal::gpu_emit_bindings_for_tests() = false;
      if (!gpu) FAIL(gpu.error().message);
      CHECK(timing.outputs_in_place == (!copy && ctx.features().external_memory_host));
      CHECK(cpu->triangle_count() > (sel.skin ? 5'000u : 100'000u));  // more than one chunk holds
      require_same(*gpu, *cpu, v);
    }
  }
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("GPU marching cubes writes its layers in place where the device imports host memory", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  // lavapipe (the CI's driver) offers VK_EXT_external_memory_host: the in-place path must be the one taken.
  if (ctx.info().driver_id == VK_DRIVER_ID_MESA_LLVMPIPE) REQUIRE(ctx.features().external_memory_host);
  if (!ctx.features().external_memory_host) SKIP("the device does not offer VK_EXT_external_memory_host");
  REQUIRE(ctx.limits().min_imported_host_pointer_alignment > 0);
  const LabelVolume v = mesh_test::make_random({30, 28, 26}, 23, {180, 84}, 2, 0.2);
  GpuMeshTiming timing;
  auto gpu = marching_cubes_gpu(ctx, v, {LayerSelection::all_labels()}, &timing);
  if (!gpu) FAIL(gpu.error().message);
  CHECK(timing.outputs_in_place);
  auto cpu = marching_cubes_cpu(v, {LayerSelection::all_labels()});
  REQUIRE(cpu.ok());
  require_same(*gpu, *cpu, v);
  // An import whose pointer or size is off the alignment is refused with the alignment named.
  const uint64_t align = ctx.limits().min_imported_host_pointer_alignment;
  std::vector<uint8_t> bytes(size_t(align) * 3);
  uint8_t* aligned = reinterpret_cast<uint8_t*>((reinterpret_cast<uintptr_t>(bytes.data()) + align - 1) / align * align);
  auto bad = gpu::Buffer::import_host(ctx, aligned + 4, align, {.debug_name = "misaligned"});
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.find("minImportedHostPointerAlignment (" + std::to_string(align) + ")") != std::string::npos);
  auto good = gpu::Buffer::import_host(ctx, aligned, align, {.debug_name = "aligned"});
  REQUIRE(good.ok());
  CHECK(good->mapped() == aligned);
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
