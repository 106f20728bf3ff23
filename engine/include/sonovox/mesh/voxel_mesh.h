#pragma once
// Simple voxelization: a quad for every voxel face whose neighbour across it has another label
// (interior faces never), one SurfaceMesh per layer. Greedy meshing merges coplanar faces of one layer
// and one facing into rectangles (within each 8^3 block or uniform tile of the sparse grid); raw cubes
// emit every unit face. Both cover exactly the same surface. Cost follows the surface: only leaves and
// tiles of the sparse tree are visited, never the bounding box.
//
// Quads are not welded: each keeps its four corners and its flat face normal (what flat shading needs).
#include <array>
#include <cstdint>

#include "sonovox/mesh/surface_mesh.h"
#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

enum class VoxelMethod { Cubes, Greedy };

struct VoxelMeshDesc {
  VoxelMethod method = VoxelMethod::Greedy;
  LayerSelection selection = LayerSelection::skin_only();
};

Result<MeshSet> mesh_voxels(const LabelVolume& volume, const VoxelMeshDesc& desc);

// Exposed unit faces per layer without building a mesh: counts[label] (counts[0] is the skin in skin
// mode). In labels mode a face between two different non-air labels counts once for each side, and a
// non-air face on the grid border (against the background) counts once.
std::array<uint64_t, 256> count_exposed_faces(const LabelVolume& volume, const LayerSelection& selection);

}  // namespace sonovox
