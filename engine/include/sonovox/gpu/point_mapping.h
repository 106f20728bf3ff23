#pragma once
// The posed -> rest point mapping interface: the seam between the stage that knows how a body moved (the
// rig: RigPointMapping) and the stages that sample the rest-pose labels (ultrasound: the Scanner's mapping
// stage; GPU slices). It lives here, below both, so the stages read volume -> mesh -> rig -> ultrasound ->
// render with no arrow back up.
#include <cstdint>

#include <glm/vec3.hpp>
#include <vulkan/vulkan.h>

#include "sonovox/gpu/buffer.h"
#include "sonovox/gpu/context.h"
#include "sonovox/result.h"

namespace sonovox {

// A lattice of points in a buffer: points[x + dims.x * (y + dims.y * z)], neighbours along each axis close
// in space. `stride`: a mapping may map every stride-th point per axis exactly and interpolate between
// them where that is exact enough (RigPointMapping); one that cannot maps every point.
struct PointGrid {
  glm::uvec3 dims{1u};
  glm::uvec3 stride{1u};
  uint64_t count() const { return uint64_t(dims.x) * dims.y * dims.z; }
};

// The per-sample posed -> rest mapping stage. It rewrites, on the GPU, `count` points of `points`
// (std430 vec4: xyz posed-space mm, w unused) into rest-space mm. record() is called inside the caller's
// command buffer, after the points are written and before they are read (the caller puts the barriers);
// the buffer is the same object between calls until its size changes.
class PointMapping {
 public:
  virtual ~PointMapping() = default;
  virtual const char* name() const = 0;
  // True when rest == posed: the scanner then computes the points inside the sample kernel (no points
  // pass, no points buffer traffic; the same result).
  virtual bool is_identity() const { return false; }
  virtual Status record(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points, uint32_t count) = 0;
  // The same for a lattice of points; the default maps them one by one.
  virtual Status record_grid(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points,
                             const PointGrid& grid) {
    return record(ctx, cmd, points, uint32_t(grid.count()));
  }
  // The spacing (mm) between exactly mapped lattice points this mapping wants from record_grid callers;
  // 0 when it maps every point by itself (then stride 1 everywhere).
  virtual double grid_spacing_mm() const { return 0.0; }
};

// Rest pose: posed space is rest space; records nothing.
class IdentityMapping final : public PointMapping {
 public:
  const char* name() const override { return "identity"; }
  bool is_identity() const override { return true; }
  Status record(gpu::Context&, VkCommandBuffer, const gpu::Buffer&, uint32_t) override { return ok_status(); }
};

}  // namespace sonovox
