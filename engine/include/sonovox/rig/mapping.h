#pragma once
// Mapping sample points of the posed body back to the rest pose, where the label grid lives.
//
// Three methods, selectable everywhere (slice, scan, simulator, C ABI):
//   sphere   the seed's first approach: spheres along each bone (rest pose, moved with the bone); a posed
//            point inside a bone's sphere gets that bone's inverse transform.
//   hull     the seed's final approach: one convex collider per bone, the convex hull of the posed skin
//            vertices whose dominant weight is that bone, rebuilt whenever the pose changes; the inverse
//            transform of the containing collider's bone.
//   inverse  (default) invert the blended deformation itself per sample: start from the candidate bones'
//            inverse transforms and refine q <- (sum_j w_j(q) M_j)^-1 p - breath(q) with the ownership
//            field's weights, accepting a candidate only when it maps back onto p.
// A point that maps outside the body reads as air.
//
//   RestMapper mapper = *RestMapper::create(field, deformation, MappingMode::Inverse, &skin);
//   std::optional<glm::dvec3> q = mapper.map(p);       // CPU reference
//   auto gpu_map = *RigPointMapping::create(ctx, field); gpu_map->set(mapper);  // GPU, for the Scanner
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "sonovox/result.h"
#include "sonovox/rig/deformation.h"
#include "sonovox/rig/skeleton.h"
#include "sonovox/rig/weights.h"
#include "sonovox/gpu/point_mapping.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

enum class MappingMode { Sphere, Hull, Inverse };

std::string_view mapping_mode_name(MappingMode mode);
Result<MappingMode> parse_mapping_mode(std::string_view name);  // "sphere" | "hull" | "inverse"

// A bone sphere in the rest pose (sphere mapping).
struct BoneSphere {
  int joint = 0;
  glm::dvec3 center_mm{0.0};
  double radius_mm = 0.0;
};

// A bone's convex collider in posed space: inside when dot(n, x) <= d for every plane (n, d).
struct BoneHull {
  int joint = 0;
  std::vector<glm::dvec4> planes;  // xyz unit outward normal, w offset (mm)
  glm::dvec3 center_mm{0.0};       // centroid of the hull's points
  double bound_radius_mm = 0.0;    // every hull point lies within this of center_mm
};

// Tuning of the inverse mapping (defaults meet the accuracy targets on the shipped rigs).
struct InverseOptions {
  int iterations = 6;              // fixed-point steps per candidate
  int max_candidates = 4;          // bones tried per sample
  int newton_steps = 6;            // damped Newton steps after the fixed point when it did not converge
  double accept_voxels = 0.25;     // |F(q) - p| must be below this many field voxels
  // An accepted rest point whose residual is above this many field voxels is refined by up to
  // polish_steps more Newton steps: where the pose crushes tissue (the inner side of a 90-degree hip) a
  // quarter-voxel residual in posed space is most of a rest voxel. 0 steps: off.
  double converge_voxels = 0.02;
  int polish_steps = 2;
};

// What a mapper gathers from the rest-pose ownership field once (per-joint reach, bone spheres): pass it
// back to create() for the next pose of the same field and skip that pass (RestMapper::rest_data()).
struct MappingRestData;

// The CPU reference of every mapping method for one deformation.
class RestMapper {
 public:
  // `skin` (rest skin mesh with influences) is needed by MappingMode::Hull only.
  static Result<RestMapper> create(const OwnershipField& field, const Deformation& deformation, MappingMode mode,
                                   const SkinnedMesh* skin = nullptr, const InverseOptions& options = {},
                                   std::shared_ptr<const MappingRestData> rest = nullptr);
  std::shared_ptr<const MappingRestData> rest_data() const;
  RestMapper(RestMapper&&) noexcept;
  RestMapper& operator=(RestMapper&&) noexcept;
  ~RestMapper();

  MappingMode mode() const;
  // The rest point the deformation moved to `posed_mm`; nullopt when it maps outside the body (air).
  std::optional<glm::dvec3> map(const glm::dvec3& posed_mm) const;
  // The forward deformation F(q) = sum_j w_j(q) M_j (q + breath(q)) with the field's weights.
  glm::dvec3 forward(const glm::dvec3& rest_mm) const;
  // The rest point q with F_owner(q) = posed_mm, where F_owner weighs q as if `owner` (a joint index) owned
  // it: one smooth map, defined in the air beside the body too (map() answers only inside it). Fixed-point
  // iteration from `start_mm` (a nearby rest point) to 1e-9 mm. For surfaces near a known body point.
  glm::dvec3 map_as_owner(const glm::dvec3& posed_mm, int owner, const glm::dvec3& start_mm) const;

  const std::vector<BoneSphere>& spheres() const;  // sphere mode
  const std::vector<BoneHull>& hulls() const;      // hull mode
  const Deformation& deformation() const;
  const OwnershipField& field() const;
  const InverseOptions& options() const;

  struct Impl;

 private:
  friend class RigPointMapping;  // uploads the per-joint segments (engine/rig/mapping_gpu.cpp)
  explicit RestMapper(std::unique_ptr<Impl> impl);
  const Impl& impl() const { return *impl_; }
  std::unique_ptr<Impl> impl_;
};

// Builds the rest-pose bone spheres from the ownership field (spheres along each bone covering the
// voxels it owns) and the posed hulls from a posed skin.
std::vector<BoneSphere> build_bone_spheres(const OwnershipField& field);
Result<std::vector<BoneHull>> build_bone_hulls(const SkinnedMesh& skin, const Deformation& deformation,
                                               const OwnershipField& field);

// The GPU mapping stage (shaders/rig_map.comp) for the Scanner and GPU slices: rewrites posed points into
// rest points with the mapper's method; points that map outside the body are moved far outside the grid.
class RigPointMapping final : public PointMapping {
 public:
  static Result<std::unique_ptr<RigPointMapping>> create(gpu::Context& ctx, const OwnershipField& field);
  ~RigPointMapping() override;
  const char* name() const override;
  // Takes the mapper's method, deformation and colliders (call again after every pose/breath change).
  Status set(const RestMapper& mapper);
  Status record(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points, uint32_t count) override;
  // Inverse mode: the exact inversion on the lattice nodes (every stride-th point per axis), trilinear
  // interpolation inside cells whose corners agree (one owner bone, inside, not stretched, the middle
  // point round-trips within half the accepted residual), the exact inversion elsewhere
  // (shaders/rig_map_grid.comp). Sphere and hull modes, and stride 1, map every point.
  Status record_grid(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points,
                     const PointGrid& grid) override;
  // Node spacing asked of record_grid callers: 2 voxels of the ownership field unless set (0: off).
  double grid_spacing_mm() const override;
  void set_grid_spacing_mm(double mm);
  // Maps `points` (xyz mm) on the GPU, waits, and returns rest points (w = 0 when outside the body);
  // with `grid`, through record_grid (points.size() must equal grid->count()).
  Result<std::vector<glm::vec4>> map_points(gpu::Context& ctx, const std::vector<glm::vec4>& points,
                                            const PointGrid* grid = nullptr);

  struct Impl;

 private:
  RigPointMapping();
  std::unique_ptr<Impl> impl_;
};

}  // namespace sonovox
