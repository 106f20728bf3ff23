#pragma once
// Meshes as the renderer sees them: a vertex buffer of positions + normals (RenderVertexGpu of
// shaders/render_shared.h: vec4 position_mm, vec4 normal) and a uint32 index buffer, triangles
// counter-clockwise seen from outside. The renderer pulls vertices from the buffer as a storage
// buffer, so any buffer with STORAGE usage in this layout draws directly (the rig's posed skin:
// GpuSkinner::posed_vertices()); an index buffer without INDEX usage is copied once by the renderer.
#include <cstdint>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/mesh/surface_mesh.h"
#include "sonovox/result.h"
#include "sonovox/ultrasound/probe.h"

namespace sonovox::render {

// Borrowed buffers of one mesh; they must outlive every frame that draws them.
struct MeshView {
  const gpu::Buffer* vertices = nullptr;  // RenderVertexGpu per vertex
  const gpu::Buffer* indices = nullptr;   // uint32 per corner
  uint32_t index_count = 0;
  explicit operator bool() const { return vertices && indices && index_count > 0; }
};

// A mesh the renderer owns on the GPU (device-local vertex + index buffers).
class GpuMesh {
 public:
  // InvalidArgument when positions and normals differ in count, an index is out of range or the
  // index count is not a multiple of 3.
  static Result<GpuMesh> upload(gpu::Context& ctx, const std::vector<glm::vec3>& positions_mm,
                                const std::vector<glm::vec3>& normals, const std::vector<uint32_t>& indices,
                                const char* debug_name = nullptr);
  static Result<GpuMesh> upload(gpu::Context& ctx, const SurfaceMesh& mesh);

  GpuMesh() = default;
  MeshView view() const { return {&vertices_, &indices_, index_count_}; }
  uint32_t vertex_count() const { return vertex_count_; }
  uint32_t triangle_count() const { return index_count_ / 3; }

 private:
  gpu::Buffer vertices_;
  gpu::Buffer indices_;
  uint32_t vertex_count_ = 0;
  uint32_t index_count_ = 0;
};

// Vertex-clustering decimation (Rossignac & Borrel 1993): vertices are merged per cubic cell of
// cell_mm, placed at their cells' mean, triangles that collapse are dropped, normals are the
// area-weighted face normals of the result (flipped to agree with the input's). cell_mm <= 0 returns
// the mesh as it is. Each output vertex also reports the input vertex nearest to it
// (`representative`), so skinning weights of the full mesh carry over.
struct DecimatedMesh {
  SurfaceMesh mesh;
  std::vector<uint32_t> representative;  // per output vertex: an input vertex index
};
// `parts` (one per input vertex, e.g. the owner bone; empty: none) keeps vertices of different parts in
// different clusters, so surfaces that touch but move apart are never merged.
DecimatedMesh decimate_clustered(const SurfaceMesh& mesh, double cell_mm, const std::vector<int>& parts = {});
// The cell size that brings `mesh` near `target_triangles` (0 when it already has no more).
double cell_for_triangle_budget(const SurfaceMesh& mesh, size_t target_triangles);
// Smooth shading for voxel-derived display meshes: each pass replaces every vertex normal by the
// normalised sum of the normals of the vertices that share a triangle with it (itself included), so the
// one-band-per-voxel-layer terraces of a marching-cubes surface no longer show in the lighting. Positions
// are not touched: the body does not shrink. Used on the display meshes only (BodyScene).
void smooth_normals(SurfaceMesh& mesh, int passes);
inline constexpr int kDisplayNormalPasses = 6;

// A simple probe body in probe coordinates (mm): x lateral, y along the beam (into the body, the face
// at y = 0 and the handle at y < 0), z elevation. Convex: an arc-faced head of the probe's radius and
// field of view; linear: a flat rectangular head as wide as the array; phased: a small square head.
SurfaceMesh make_probe_mesh(const ProbeDesc& probe);
// Probe coordinates -> world: columns lateral, beam, elevation, position.
glm::mat4 probe_model_matrix(const ProbeFrame& frame);

namespace internal {
// Appends a closed box [lo, hi] (outward normals, CCW) to `mesh`.
void append_box(SurfaceMesh& mesh, const glm::vec3& lo, const glm::vec3& hi);
}  // namespace internal

}  // namespace sonovox::render
