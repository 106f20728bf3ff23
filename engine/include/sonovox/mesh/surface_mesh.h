#pragma once
// SurfaceMesh: one tissue layer's triangle mesh in the body's world frame (mm), and MeshSet, the layers
// a mesher made from one LabelVolume. Layer label 0 is the skin (the surface of "not air"); any other
// label L is the surface of the voxels labelled L.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace sonovox {

inline constexpr uint8_t kSkinLayer = 0;  // MeshLayer::label of the skin ("not air") surface

struct SurfaceMesh {
  uint8_t label = kSkinLayer;            // kSkinLayer or the tissue's gray value
  std::string name;                      // "skin" or the tissue table's name
  std::array<uint8_t, 3> color_rgb{};    // display colour (tissue table)
  std::vector<glm::vec3> positions_mm;   // world frame
  std::vector<glm::vec3> normals;        // unit, outward; one per position
  std::vector<uint32_t> indices;         // three per triangle, counter-clockwise seen from outside
  size_t triangle_count() const { return indices.size() / 3; }
  size_t vertex_count() const { return positions_mm.size(); }
};

struct MeshSet {
  std::vector<SurfaceMesh> layers;  // in increasing label order (skin first)
  double voxel_mm = 1.0;
  size_t triangle_count() const;
  size_t vertex_count() const;
  const SurfaceMesh* find(uint8_t label) const;
};

// Which surfaces to mesh: the skin, or the labels in `labels` (empty: every label present).
struct LayerSelection {
  bool skin = false;
  std::vector<uint8_t> labels;  // gray values; ignored when skin
  static LayerSelection skin_only() { return {true, {}}; }
  static LayerSelection all_labels() { return {false, {}}; }
  // A 256-entry table: wanted[g] for labels mode (every non-zero g when `labels` is empty).
  std::array<bool, 256> wanted() const;
};

// Topological and metric facts about a mesh (the tests' properties, the CLI's JSON).
struct MeshStats {
  uint64_t triangles = 0;
  uint64_t vertices = 0;        // referenced by a triangle
  uint64_t edges = 0;           // distinct undirected edges
  uint64_t boundary_edges = 0;  // used by one triangle
  uint64_t nonmanifold_edges = 0;  // used by three or more
  uint64_t misoriented_edges = 0;  // used twice in the same direction
  bool watertight = false;      // every edge shared by exactly two triangles (and at least one triangle)
  int64_t euler_characteristic = 0;  // V - E + F
  double area_mm2 = 0.0;
};

MeshStats mesh_stats(const SurfaceMesh& mesh);
// Over all layers: sums, and watertight only when every layer is.
MeshStats mesh_stats(const MeshSet& set);

// Fills name and colour of each layer from the volume's tissue table ("skin" for kSkinLayer).
class TissueTable;
void name_layers(MeshSet& set, const TissueTable& tissues);

}  // namespace sonovox
