#pragma once
// The ultrasound probe: its geometry (convex, linear, phased), imaging parameters with units in their
// names, its placement in posed-space mm, and the fan's place in the output image.
//
//   ProbeDesc probe = probe_preset(ProbeType::Convex);      // 50 mm radius, 60°, 3.5 MHz, 160 mm deep
//   probe.depth_mm = 120;
//   ProbePlacement at{.position_mm = {120, -60, 1150}, .beam = {-1, 0, 0}, .lateral = {0, 0, 1}};
//   if (Status st = validate(probe, at); !st) ...
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>

#include "sonovox/result.h"

namespace sonovox {

class LabelVolume;

enum class ProbeType { Convex, Linear, Phased };

const char* to_string(ProbeType type);
// "convex" | "linear" | "phased"; an error naming the text and the choices otherwise.
Result<ProbeType> parse_probe_type(std::string_view text);

// Limits checked by validate().
inline constexpr uint32_t kMaxScanLines = 1024;
inline constexpr uint32_t kMaxSamplesPerLine = 4096;
inline constexpr uint64_t kMaxLineSamples = 1u << 20;  // lines * samples
inline constexpr uint32_t kMaxElevationSamples = 7;
inline constexpr uint32_t kMaxImageSide = 4096;

struct ProbeDesc {
  ProbeType type = ProbeType::Convex;
  // Geometry: convex uses radius_mm and field_of_view_deg; phased field_of_view_deg (lines fan from the
  // face centre); linear width_mm (parallel lines).
  double radius_mm = 50.0;
  double field_of_view_deg = 60.0;
  double width_mm = 38.0;
  double aperture_mm = 20.0;        // active aperture: the two-way beam at the focus is 0.886 lambda * focus / aperture wide (-6 dB)
  // Imaging.
  double depth_mm = 160.0;
  double frequency_mhz = 3.5;
  // Pulse-echo -6 dB fractional bandwidth (0.6 = 60 % of the centre frequency): sets the pulse length, i.e.
  // the axial resolution and the axial speckle size (Gaussian pulse: envelope sigma = 0.1874 lambda / bandwidth).
  double bandwidth = 0.6;
  double gain_db = 0.0;
  std::array<double, 8> tgc_db{};   // per depth band, band b centred at (b + 0.5) * depth_mm / 8
  double dynamic_range_db = 60.0;
  double focal_depth_mm = 70.0;
  uint32_t lines = 256;
  uint32_t samples = 1024;          // display samples per line
  double slice_thickness_mm = 3.0;  // elevational
  uint32_t elevation_samples = 3;   // samples across the slice thickness, averaged
  uint32_t seed = 1;                // scatterer field seed
  // Output image (scan conversion): the fan fitted into width x height square pixels.
  uint32_t image_width = 512;
  uint32_t image_height = 512;
};

// Sensible presets: convex abdominal (3.5 MHz, 50 mm radius, 60°, 160 mm), linear small-parts (7.5 MHz,
// 38 mm wide, 50 mm), phased cardiac (2.5 MHz, 90°, 160 mm); bandwidths in probe.cpp.
ProbeDesc probe_preset(ProbeType type);

// Where the probe is: the face centre and its orientation, in posed-space mm.
struct ProbePlacement {
  glm::dvec3 position_mm{0.0};
  glm::dvec3 beam{0.0, 0.0, -1.0};    // into the body
  glm::dvec3 lateral{1.0, 0.0, 0.0};  // image +x; made orthogonal to beam
};

// An orthonormal probe frame.
struct ProbeFrame {
  glm::dvec3 position_mm{0.0};
  glm::dvec3 beam{0.0, 0.0, -1.0};
  glm::dvec3 lateral{1.0, 0.0, 0.0};
  glm::dvec3 elevation{0.0, 1.0, 0.0};  // lateral x beam
};

// Checks every parameter; errors name the parameter, the value and the allowed range.
Status validate(const ProbeDesc& probe);
Status validate(const ProbePlacement& placement);
Status validate(const ProbeDesc& probe, const ProbePlacement& placement);
// Precondition: validate(placement) passed.
ProbeFrame make_probe_frame(const ProbePlacement& placement);

// Moves the probe along its beam axis so the face touches the skin: where the beam line enters the body
// (searched forward when the face is in air, backward when it is inside the body), in steps of a quarter
// voxel and then bisected to 1e-6 mm. The skin is the smooth surface body_occupancy = 1/2 (the one marching
// cubes draws), not the voxels' staircase, so the face follows a skin that moves or slides continuously (a
// breathing or posed body) instead of jumping between terraces. NotFound when no skin lies within search_mm.
Result<ProbePlacement> snap_to_skin(const LabelVolume& body, const ProbePlacement& placement,
                                    double search_mm = 1000.0);
// The body's indicator (label != 0) interpolated trilinearly between voxel centres at p: 0 in air, 1 deep in
// the body, 1/2 on the smooth skin surface.
double body_occupancy(const LabelVolume& body, const glm::dvec3& p_mm);
// The inside end of the bracket left after bisecting the segment in_mm (inside) -> out_mm (outside) until it
// is under 1e-6 mm long: the surface point of `inside` on the segment, never outside.
glm::dvec3 bisect_surface(const std::function<bool(const glm::dvec3&)>& inside, glm::dvec3 in_mm, glm::dvec3 out_mm);

// The fan's place in the output image (what `sonovox scan --json` reports as "fan"). Plane coordinates:
// u along the lateral axis, v along the beam from the face centre; pixel (x, y)'s centre is at
// u = u0_mm + x * mm_per_px, v = v0_mm + y * mm_per_px.
struct FanGeometry {
  double mm_per_px = 1.0;
  double u0_mm = 0.0;
  double v0_mm = 0.0;
  // Convex and phased: apex in pixels, radius range (pixels), angle range (degrees from the image's
  // downward axis, positive toward +x).
  std::array<double, 2> apex_px{};
  std::array<double, 2> radius_px{};
  std::array<double, 2> angle_deg{};
  // Linear: the fan is the rectangle x_px x y_px.
  std::array<double, 2> x_px{};
  std::array<double, 2> y_px{};
};
FanGeometry fan_geometry(const ProbeDesc& probe);

// One scan line: where it starts (on the probe face) and its direction, in probe-plane coordinates
// (u lateral, v depth) and in posed space. The CPU reference of us_points.comp.
struct ScanLine {
  double u_mm = 0, v_mm = 0;    // start in the plane
  double du = 0, dv = 1;        // unit direction in the plane
  glm::dvec3 origin_mm{0.0};
  glm::dvec3 direction{0.0};
};
ScanLine scan_line(const ProbeDesc& probe, const ProbeFrame& frame, uint32_t line);
// Lateral distance between neighbouring lines at true depth depth_mm along the line.
double line_spacing_mm(const ProbeDesc& probe, double depth_mm);

}  // namespace sonovox
