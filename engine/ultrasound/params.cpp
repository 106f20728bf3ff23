// The model's derived quantities and the parameter block the ultrasound kernels read.
#include <algorithm>
#include <cmath>

#include "ultrasound_internal.h"

namespace sonovox::ultrasound_internal {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

double wavelength_mm(const ProbeDesc& p) { return kAssumedSpeedMmUs / p.frequency_mhz; }

uint32_t physical_samples(const ProbeDesc& p) {
  return p.samples + uint32_t(std::ceil(p.samples * kPhysicalDepthMargin));
}

double display_sample_mm(const ProbeDesc& p) { return p.depth_mm / p.samples; }

double lateral_sigma0_mm(const ProbeDesc& p) {
  const double fwhm = wavelength_mm(p) * p.focal_depth_mm / p.aperture_mm;
  return fwhm / (2.0 * std::sqrt(2.0 * std::log(2.0)));
}

double rayleigh_range_mm(const ProbeDesc& p) {
  const double f_number = p.focal_depth_mm / p.aperture_mm;
  return std::max(7.0 * wavelength_mm(p) * f_number * f_number, 1.0);
}

AxialKernel axial_kernel(const ProbeDesc& p) {
  const double dz = display_sample_mm(p);
  const double lambda = wavelength_mm(p);
  const double sigma = kAxialSigmaWavelengths * lambda;
  const int max_half = int(gpu::shader::kUsMaxAxialTaps / 2);
  const int half = std::clamp(int(std::ceil(3.0 * sigma / dz)), 1, max_half);
  AxialKernel k;
  double energy = 0.0;
  for (int t = -half; t <= half; ++t) {
    const double z = t * dz;
    const double a = std::exp(-z * z / (2.0 * sigma * sigma));
    const double phase = 4.0 * kPi * z / lambda;  // two-way: the echo's delay is 2 z / c
    k.taps.emplace_back(float(a * std::cos(phase)), float(a * std::sin(phase)));
    energy += a * a;
  }
  k.diffuse_scale = float(1.0 / std::sqrt(energy));
  return k;
}

std::vector<float> lateral_weights(const ProbeDesc& p) {
  const uint32_t stride = gpu::shader::kUsLateralStride;
  std::vector<float> w(size_t(p.samples) * stride, 0.0f);
  const double s0 = lateral_sigma0_mm(p), zr = rayleigh_range_mm(p);
  for (uint32_t j = 0; j < p.samples; ++j) {
    const double z = (j + 0.5) * display_sample_mm(p);
    const double dz = (z - p.focal_depth_mm) / zr;
    const double sigma = std::max(s0 * std::sqrt(1.0 + dz * dz) / line_spacing_mm(p, z), 0.25);
    const int half = std::min(int(std::ceil(3.0 * sigma)), int(gpu::shader::kUsMaxLateralHalf));
    for (int t = 0; t <= half; ++t) w[size_t(j) * stride + t] = float(std::exp(-0.5 * t * t / (sigma * sigma)));
    w[size_t(j) * stride + stride - 1] = float(half);
  }
  return w;
}

gpu::shader::UsParams make_params(const ProbeDesc& p, const ProbeFrame& f, const glm::dvec3& origin, double voxel_mm) {
  gpu::shader::UsParams u{};
  u.position_mm = glm::vec4(glm::vec3(f.position_mm), 1.0f);
  u.beam = glm::vec4(glm::vec3(f.beam), 0.0f);
  u.lateral = glm::vec4(glm::vec3(f.lateral), 0.0f);
  u.elevation = glm::vec4(glm::vec3(f.elevation), 0.0f);
  u.volume_origin_mm = glm::vec4(glm::vec3(origin), float(voxel_mm));
  for (int b = 0; b < 4; ++b) {
    u.tgc_db_lo[b] = float(p.tgc_db[b]);
    u.tgc_db_hi[b] = float(p.tgc_db[b + 4]);
  }
  u.probe_type = p.type == ProbeType::Convex ? gpu::shader::kUsProbeConvex
                 : p.type == ProbeType::Linear ? gpu::shader::kUsProbeLinear
                                               : gpu::shader::kUsProbePhased;
  u.lines = p.lines;
  u.phys_samples = physical_samples(p);
  u.samples = p.samples;
  u.elevation_samples = p.elevation_samples;
  u.seed = p.seed;
  u.axial_taps = uint32_t(axial_kernel(p).taps.size());
  u.image_width = p.image_width;
  u.image_height = p.image_height;
  u.gradient_half_window = kGradientHalfWindow;
  const double half_fov = 0.5 * p.field_of_view_deg * kPi / 180.0;
  u.radius_mm = p.type == ProbeType::Convex ? float(p.radius_mm) : 0.0f;
  u.angle0_rad = float(-half_fov);
  u.dangle_rad = float(2.0 * half_fov / double(p.lines - 1));
  u.x0_mm = float(-0.5 * p.width_mm);
  u.dx_mm = float(p.width_mm / double(p.lines - 1));
  u.sample_mm = float(display_sample_mm(p));
  u.display_sample_mm = float(display_sample_mm(p));
  u.elevation_step_mm = float(p.slice_thickness_mm / p.elevation_samples);
  u.depth_mm = float(p.depth_mm);
  u.frequency_mhz = float(p.frequency_mhz);
  u.c0_mm_us = float(kAssumedSpeedMmUs);
  u.scatter_cell_mm = float(kScatterCellMm);
  u.backscatter_gain = float(kBackscatterGain);
  u.specular_exponent = float(kSpecularExponent);
  u.gel_impedance_mrayl = float(kGelImpedanceMrayl);
  u.lateral_sigma0_mm = float(lateral_sigma0_mm(p));
  u.focal_depth_mm = float(p.focal_depth_mm);
  u.rayleigh_range_mm = float(rayleigh_range_mm(p));
  u.axial_diffuse_scale = axial_kernel(p).diffuse_scale;
  u.gain_db = float(p.gain_db);
  u.dynamic_range_db = float(p.dynamic_range_db);
  const FanGeometry fan = fan_geometry(p);
  u.mm_per_px = float(fan.mm_per_px);
  u.image_u0_mm = float(fan.u0_mm);
  u.image_v0_mm = float(fan.v0_mm);
  return u;
}

std::array<gpu::shader::UsTissue, 256> tissue_block(const TissueTable& table) {
  std::array<gpu::shader::UsTissue, 256> out{};
  const TissueProperties* air = table.find(uint8_t(0));
  for (int g = 0; g < 256; ++g) {
    const TissueProperties* t = table.find(uint8_t(g));
    if (!t) t = air;
    gpu::shader::UsTissue& u = out[g];
    if (!t) {  // a table without external air: 343 m/s, 0.0004 MRayl (shared/acoustics.md)
      u.impedance_mrayl = 0.0004116f;
      u.slowness_us_mm = float(1.0 / 0.343);
      u.attenuation_db_cm_mhz = 7.5f;
      continue;
    }
    u.impedance_mrayl = t->impedance_mrayl;
    u.slowness_us_mm = float(1000.0 / t->speed_m_s);
    u.attenuation_db_cm_mhz = t->attenuation_db_cm_mhz;
    u.speckle_density = t->speckle_density;
    u.speckle_sigma = t->speckle_sigma;
  }
  return out;
}

}  // namespace sonovox::ultrasound_internal
