#pragma once
// Marching cubes over the sparse label grid: the skin (body vs external air) or tissue surfaces (every
// selected label in one pass). A cube corner is inside when its voxel belongs to the surface's set (the
// case); the vertex on a crossed edge is placed where the 3x3x3 box-filtered membership crosses 1/2
// (interpolated between the edge's ends). One vertex per crossed cube edge and surface (an indexed,
// welded mesh), normals from the membership gradient.
//
// The 256-case table is generated from one face rule (on an ambiguous face the two inside corners are
// kept apart) that both cubes sharing a face apply alike, so surfaces have no holes: the skin of a body
// that does not touch the grid border is closed. Only the 8^3 blocks of the sparse tree that can
// straddle the surface are visited. The CPU implementation is the reference of the GPU one.
#include <string>
#include <vector>

#include "sonovox/mesh/surface_mesh.h"
#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

namespace gpu {
class Context;
}

struct MarchingCubesDesc {
  LayerSelection selection = LayerSelection::skin_only();
};

Result<MeshSet> marching_cubes_cpu(const LabelVolume& volume, const MarchingCubesDesc& desc);

struct GpuMeshTiming {
  double gpu_ms = 0.0;               // the GPU's own time (timestamps) for all stages
  std::vector<std::pair<std::string, double>> stages_ms;  // per stage
  // The emit pass wrote straight into the layers' arrays (VK_EXT_external_memory_host); otherwise into
  // shared buffers that were then copied out.
  bool outputs_in_place = false;
};

// Same triangles as marching_cubes_cpu (up to order), computed in compute shaders.
Result<MeshSet> marching_cubes_gpu(gpu::Context& ctx, const LabelVolume& volume, const MarchingCubesDesc& desc,
                                   GpuMeshTiming* timing = nullptr);

}  // namespace sonovox
