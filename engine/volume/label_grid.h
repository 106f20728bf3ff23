#pragma once
// Private to the engine (and its tests): the OpenVDB types behind LabelVolume.
#include <openvdb/openvdb.h>

#include "sonovox/volume/label_volume.h"

namespace sonovox {

// OpenVDB 10 registers no uint8 grid: this is ours. Leaf 8^3, internal 16^3 and 32^3 (the standard
// 5-4-3 configuration).
using LabelTree = openvdb::tree::Tree4<uint8_t, 5, 4, 3>::Type;
using LabelGrid = openvdb::Grid<LabelTree>;
using LabelLeaf = LabelTree::LeafNodeType;

struct LabelVolume::Impl {
  LabelGrid::Ptr grid;
  TissueTable tissues;
  VolumeMetadata meta;
};

namespace volume_internal {
// The OpenVDB side of a LabelVolume, for engine/volume's own files and its white-box tests.
struct GridAccess {
  static LabelVolume::Impl& of(LabelVolume& v) { return v.impl(); }
  static const LabelVolume::Impl& of(const LabelVolume& v) { return v.impl(); }
};
// openvdb::initialize() and LabelGrid::registerGrid(), once per process; thread-safe.
void ensure_openvdb();
// A linear transform: voxel size and the world position of voxel (0,0,0)'s centre.
openvdb::math::Transform::Ptr make_transform(double voxel_mm, const glm::dvec3& origin_mm);
// Adopts a grid (its transform must be linear and uniform).
LabelVolume adopt(LabelGrid::Ptr grid, TissueTable tissues, VolumeMetadata meta);
}  // namespace volume_internal

}  // namespace sonovox
