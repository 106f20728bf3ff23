#pragma once
// Skinning of the rest-pose skin mesh into the posed vertex buffer the renderer draws.
//
//   auto skinner = GpuSkinner::create(ctx, skinned_mesh);   // uploads compact vertices + influences
//   skinner->update(deformation);                           // one compute dispatch, waits for it
//   skinner->posed_vertices();                              // gpu::Buffer of SkinVertexGpu (pos, normal)
//
// Linear blend skinning by default, dual quaternions as an option; skin_cpu() is the reference the GPU
// is tested against. Breathing's rest-space field (deformation.h) is applied before the blend.
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/gpu/gpu.h"
#include "sonovox/result.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/skeleton.h"
#include "sonovox/rig/weights.h"

namespace sonovox {

enum class SkinningMethod { LinearBlend, DualQuaternion };

struct PosedMesh {
  std::vector<glm::vec3> positions_mm;
  std::vector<glm::vec3> normals;
};

PosedMesh skin_cpu(const SkinnedMesh& mesh, const Deformation& deformation,
                   SkinningMethod method = SkinningMethod::LinearBlend);
// One point with given weights (the forward deformation of deformation.h).
glm::dvec3 deform_point(const Deformation& deformation, const JointWeights& weights, const glm::dvec3& q_mm,
                        SkinningMethod method = SkinningMethod::LinearBlend);

class GpuSkinner {
 public:
  static Result<GpuSkinner> create(gpu::Context& ctx, const SkinnedMesh& mesh);
  GpuSkinner(GpuSkinner&&) noexcept;
  GpuSkinner& operator=(GpuSkinner&&) noexcept;
  ~GpuSkinner();

  // Records the skinning dispatch into `cmd` (the caller submits and puts a barrier before reading).
  Status record(VkCommandBuffer cmd, const Deformation& deformation,
                SkinningMethod method = SkinningMethod::LinearBlend);
  // Records, submits and waits. Returns the GPU milliseconds of the dispatch (timestamps).
  Result<double> update(const Deformation& deformation, SkinningMethod method = SkinningMethod::LinearBlend);

  // Posed vertices: SkinVertexGpu (shaders/rig_shared.h) per vertex; the index buffer is the mesh's.
  const gpu::Buffer& posed_vertices() const;
  const gpu::Buffer& indices() const;
  uint32_t vertex_count() const;
  uint32_t index_count() const;
  Result<PosedMesh> read_back() const;

  struct Impl;

 private:
  explicit GpuSkinner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sonovox
