// Probe presets, validation, frames, scan-line geometry and the fan's place in the image.
#include "sonovox/ultrasound/probe.h"
#include "sonovox/enum_names.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "sonovox/volume/label_volume.h"

namespace sonovox {
namespace {

constexpr double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }
bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

Status check_range(const char* name, double value, double lo, double hi, const char* unit) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    return fail(ErrorCode::InvalidArgument, name, " must be a finite number in [", lo, ", ", hi, "] ", unit,
                ", got ", value);
  }
  return ok_status();
}

// Half the angular extent of the fan (convex, phased).
double half_fov_rad(const ProbeDesc& p) { return 0.5 * rad(p.field_of_view_deg); }
// Distance from the apex to the face (convex: radius; phased: 0).
double apex_radius(const ProbeDesc& p) { return p.type == ProbeType::Convex ? p.radius_mm : 0.0; }

}  // namespace

constexpr EnumName<ProbeType> kProbeTypes[] = {
    {ProbeType::Convex, "convex"}, {ProbeType::Linear, "linear"}, {ProbeType::Phased, "phased"}};

const char* to_string(ProbeType type) { return enum_name(kProbeTypes, type).data(); }

Result<ProbeType> parse_probe_type(std::string_view text) { return parse_enum(kProbeTypes, text, "probe type"); }

// Bandwidths: the Gaussian pulse with the envelope FWHM of SIMUS's two-way pulse (pymust 0.1.9,
// getpulse(getparam(name), 2): 0.334 mm at 3.57 MHz, 0.160 mm at 7.6 MHz, 0.464 mm at 2.72 MHz) for the
// C5-2v, L11-5v and P4-2v, whose nominal pulse-echo bandwidths are 79, 77 and 74 % (Garcia, MUST).
ProbeDesc probe_preset(ProbeType type) {
  ProbeDesc p;
  p.type = type;
  switch (type) {
    case ProbeType::Convex:  // abdominal curvilinear (e.g. a C5-2 class probe)
      p.radius_mm = 50.0; p.field_of_view_deg = 60.0; p.aperture_mm = 20.0;
      p.depth_mm = 160.0; p.frequency_mhz = 3.5; p.focal_depth_mm = 70.0; p.bandwidth = 0.57;
      break;
    case ProbeType::Linear:  // small parts / vascular (e.g. an L12-5 class probe at 7.5 MHz)
      p.width_mm = 38.0; p.aperture_mm = 12.0;
      p.depth_mm = 50.0; p.frequency_mhz = 7.5; p.focal_depth_mm = 20.0; p.slice_thickness_mm = 1.5;
      p.bandwidth = 0.56;
      break;
    case ProbeType::Phased:  // cardiac sector (e.g. a P4-2 class probe)
      p.field_of_view_deg = 90.0; p.aperture_mm = 16.0;
      p.depth_mm = 160.0; p.frequency_mhz = 2.5; p.focal_depth_mm = 80.0; p.bandwidth = 0.54;
      break;
  }
  // TGC that compensates an average soft-tissue attenuation of 0.5 dB/cm/MHz (liver [A]) two-way.
  for (size_t b = 0; b < p.tgc_db.size(); ++b) {
    const double band_centre_cm = (double(b) + 0.5) * p.depth_mm / 8.0 / 10.0;
    p.tgc_db[b] = 0.5 * p.frequency_mhz * 2.0 * band_centre_cm;
  }
  return p;
}

Status validate(const ProbeDesc& p) {
  if (p.type != ProbeType::Convex && p.type != ProbeType::Linear && p.type != ProbeType::Phased) {
    return fail(ErrorCode::InvalidArgument, "unknown probe type ", int(p.type));
  }
  struct R { const char* name; double v, lo, hi; const char* unit; };
  const R ranges[] = {
      {"depth_mm", p.depth_mm, 1.0, 400.0, "mm"},
      {"frequency_mhz", p.frequency_mhz, 0.5, 30.0, "MHz"},
      {"bandwidth", p.bandwidth, 0.05, 2.0, "(fraction of the centre frequency)"},
      {"gain_db", p.gain_db, -120.0, 120.0, "dB"},
      {"dynamic_range_db", p.dynamic_range_db, 1.0, 200.0, "dB"},
      {"focal_depth_mm", p.focal_depth_mm, 0.1, 1000.0, "mm"},
      {"slice_thickness_mm", p.slice_thickness_mm, 0.0, 50.0, "mm"},
      {"aperture_mm", p.aperture_mm, 0.5, 200.0, "mm"},
  };
  for (const R& r : ranges) {
    if (Status st = check_range(r.name, r.v, r.lo, r.hi, r.unit); !st) return st;
  }
  for (size_t b = 0; b < p.tgc_db.size(); ++b) {
    if (!std::isfinite(p.tgc_db[b]) || std::abs(p.tgc_db[b]) > 120.0) {
      return fail(ErrorCode::InvalidArgument, "tgc_db[", b, "] must be finite and within +-120 dB, got ", p.tgc_db[b]);
    }
  }
  if (p.type == ProbeType::Convex) {
    if (Status st = check_range("radius_mm", p.radius_mm, 1.0, 500.0, "mm"); !st) return st;
  }
  if (p.type == ProbeType::Convex) {
    if (Status st = check_range("field_of_view_deg", p.field_of_view_deg, 1.0, 150.0, "degrees"); !st) return st;
  } else if (p.type == ProbeType::Phased) {
    if (Status st = check_range("field_of_view_deg", p.field_of_view_deg, 1.0, 90.0, "degrees"); !st) return st;
  } else {
    if (Status st = check_range("width_mm", p.width_mm, 1.0, 500.0, "mm"); !st) return st;
  }
  if (p.lines < 2 || p.lines > kMaxScanLines) {
    return fail(ErrorCode::InvalidArgument, "lines must be in [2, ", kMaxScanLines, "], got ", p.lines);
  }
  if (p.samples < 16 || p.samples > kMaxSamplesPerLine) {
    return fail(ErrorCode::InvalidArgument, "samples must be in [16, ", kMaxSamplesPerLine, "], got ", p.samples);
  }
  if (uint64_t(p.lines) * p.samples > kMaxLineSamples) {
    return fail(ErrorCode::InvalidArgument, "lines x samples = ", uint64_t(p.lines) * p.samples,
                " exceeds the limit of ", kMaxLineSamples);
  }
  if (p.elevation_samples < 1 || p.elevation_samples > kMaxElevationSamples) {
    return fail(ErrorCode::InvalidArgument, "elevation_samples must be in [1, ", kMaxElevationSamples, "], got ",
                p.elevation_samples);
  }
  if (p.image_width < 16 || p.image_height < 16 || p.image_width > kMaxImageSide || p.image_height > kMaxImageSide) {
    return fail(ErrorCode::InvalidArgument, "image size must be in [16, ", kMaxImageSide, "] per side, got ",
                p.image_width, "x", p.image_height);
  }
  return ok_status();
}

Status validate(const ProbePlacement& a) {
  if (!finite3(a.position_mm)) return fail(ErrorCode::InvalidArgument, "probe position must be finite (NaN/Inf given)");
  if (!finite3(a.beam)) return fail(ErrorCode::InvalidArgument, "beam axis must be finite (NaN/Inf given)");
  if (!finite3(a.lateral)) return fail(ErrorCode::InvalidArgument, "lateral axis must be finite (NaN/Inf given)");
  if (glm::length(a.beam) < 1e-9) return fail(ErrorCode::InvalidArgument, "beam axis must not be zero");
  if (glm::length(a.lateral) < 1e-9) return fail(ErrorCode::InvalidArgument, "lateral axis must not be zero");
  const double s = glm::length(glm::cross(glm::normalize(a.beam), glm::normalize(a.lateral)));
  if (s < 1e-3) return fail(ErrorCode::InvalidArgument, "lateral axis must not be parallel to the beam axis");
  return ok_status();
}

Status validate(const ProbeDesc& probe, const ProbePlacement& placement) {
  if (Status st = validate(probe); !st) return st;
  return validate(placement);
}

ProbeFrame make_probe_frame(const ProbePlacement& a) {
  ProbeFrame f;
  f.position_mm = a.position_mm;
  f.beam = glm::normalize(a.beam);
  f.lateral = glm::normalize(a.lateral - glm::dot(a.lateral, f.beam) * f.beam);
  f.elevation = glm::cross(f.lateral, f.beam);
  return f;
}

ScanLine scan_line(const ProbeDesc& p, const ProbeFrame& f, uint32_t line) {
  ScanLine s;
  const double t = p.lines > 1 ? double(line) / double(p.lines - 1) : 0.5;
  if (p.type == ProbeType::Linear) {
    s.u_mm = -0.5 * p.width_mm + t * p.width_mm;
    s.v_mm = 0.0;
    s.du = 0.0;
    s.dv = 1.0;
  } else {
    const double th = -half_fov_rad(p) + t * 2.0 * half_fov_rad(p);
    const double r = apex_radius(p);
    s.du = std::sin(th);
    s.dv = std::cos(th);
    s.u_mm = r * s.du;
    s.v_mm = r * s.dv - r;  // the apex sits r behind the face centre
  }
  s.origin_mm = f.position_mm + s.u_mm * f.lateral + s.v_mm * f.beam;
  s.direction = s.du * f.lateral + s.dv * f.beam;
  return s;
}

double line_spacing_mm(const ProbeDesc& p, double depth_mm) {
  if (p.type == ProbeType::Linear) return p.width_mm / double(p.lines - 1);
  const double dth = 2.0 * half_fov_rad(p) / double(p.lines - 1);
  return std::max(apex_radius(p) + depth_mm, 1e-3) * dth;
}

FanGeometry fan_geometry(const ProbeDesc& p) {
  // Bounding box of the fan in plane coordinates.
  double umin, umax, vmin, vmax;
  if (p.type == ProbeType::Linear) {
    umin = -0.5 * p.width_mm; umax = 0.5 * p.width_mm; vmin = 0.0; vmax = p.depth_mm;
  } else {
    const double h = half_fov_rad(p), r = apex_radius(p), R = r + p.depth_mm;
    umax = R * std::sin(std::min(h, kPi / 2));
    umin = -umax;
    vmin = r * std::cos(h) - r;                        // the face's edge (convex) or the apex (phased)
    vmax = R - r;                                      // the centre line's end
  }
  FanGeometry g;
  const double w = umax - umin, h = vmax - vmin;
  g.mm_per_px = std::max(w / p.image_width, h / p.image_height);
  // Centre the fan horizontally; top at row 0.
  const double used_w = w / g.mm_per_px;
  g.u0_mm = umin - 0.5 * (p.image_width - used_w) * g.mm_per_px + 0.5 * g.mm_per_px;
  g.v0_mm = vmin + 0.5 * g.mm_per_px;
  auto px_x = [&](double u) { return (u - g.u0_mm) / g.mm_per_px; };
  auto px_y = [&](double v) { return (v - g.v0_mm) / g.mm_per_px; };
  if (p.type == ProbeType::Linear) {
    g.x_px = {px_x(umin), px_x(umax)};
    g.y_px = {px_y(vmin), px_y(vmax)};
  } else {
    const double r = apex_radius(p);
    g.apex_px = {px_x(0.0), px_y(-r)};
    g.radius_px = {r / g.mm_per_px, (r + p.depth_mm) / g.mm_per_px};
    g.angle_deg = {-0.5 * p.field_of_view_deg, 0.5 * p.field_of_view_deg};
  }
  return g;
}

double body_occupancy(const LabelVolume& body, const glm::dvec3& p_mm) {
  const glm::dvec3 g = body.world_to_index(p_mm);
  const glm::dvec3 f0 = glm::floor(g);
  const glm::ivec3 i0(f0);
  const glm::dvec3 t = g - f0;
  double occ = 0.0;
  for (int c = 0; c < 8; ++c) {
    const glm::ivec3 o(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    const double w = (o.x ? t.x : 1.0 - t.x) * (o.y ? t.y : 1.0 - t.y) * (o.z ? t.z : 1.0 - t.z);
    if (w > 0.0 && body.label_at(i0 + o) != 0) occ += w;
  }
  return occ;
}

glm::dvec3 bisect_surface(const std::function<bool(const glm::dvec3&)>& inside, glm::dvec3 in_mm, glm::dvec3 out_mm) {
  while (glm::length(out_mm - in_mm) > 1e-6) {
    const glm::dvec3 mid = 0.5 * (in_mm + out_mm);
    (inside(mid) ? in_mm : out_mm) = mid;
  }
  return in_mm;
}

Result<ProbePlacement> snap_to_skin(const LabelVolume& body, const ProbePlacement& placement, double search_mm) {
  SVX_TRY(validate(placement));
  const glm::dvec3 b = glm::normalize(placement.beam);
  const double step = 0.25 * body.voxel_mm();
  const glm::dvec3 p0 = placement.position_mm;
  auto is_body = [&](const glm::dvec3& p) { return body_occupancy(body, p) >= 0.5; };
  const bool inside = is_body(p0);
  // Forward from air to the first non-air point, or backward from inside to the first air point; then the
  // bracket of that step is bisected to the surface.
  const double dir = inside ? -1.0 : 1.0;
  for (double s = step; s <= search_mm; s += step) {
    const glm::dvec3 q = p0 + dir * s * b;
    if (is_body(q) == inside) continue;
    const glm::dvec3 prev = q - dir * step * b;
    ProbePlacement out = placement;
    out.position_mm = inside ? bisect_surface(is_body, prev, q) : bisect_surface(is_body, q, prev);
    return out;
  }
  return fail(ErrorCode::NotFound, "snap to skin: no skin surface within ", search_mm, " mm of (", p0.x, ", ", p0.y,
              ", ", p0.z, ") along the beam axis");
}

}  // namespace sonovox
