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

// The two-way beam at the focus: a uniformly weighted aperture A focused at F gives sinc^2, whose -6 dB
// width is 0.886 lambda F / A (e.g. Szabo, Diagnostic Ultrasound Imaging, 2nd ed., ch. 7; SIMUS's focused
// L11-5v: 0.92, bench/ultrasound/pymust_compare.py); the Gaussian of that FWHM.
double lateral_sigma0_mm(const ProbeDesc& p) {
  const double fwhm = 0.886 * wavelength_mm(p) * p.focal_depth_mm / p.aperture_mm;
  return fwhm / (2.0 * std::sqrt(2.0 * std::log(2.0)));
}

double rayleigh_range_mm(const ProbeDesc& p) {
  const double f_number = p.focal_depth_mm / p.aperture_mm;
  return std::max(7.0 * wavelength_mm(p) * f_number * f_number, 1.0);
}

// A Gaussian pulse-echo spectrum of -6 dB full width B f0 has sigma_f = B f0 / (2 sqrt(2 ln 2)); its
// envelope's sigma in time is 1 / (2 pi sigma_f), in depth (two-way) c sigma_t / 2:
// lambda sqrt(2 ln 2) / (2 pi B) = 0.1874 lambda / B (e.g. Szabo, Diagnostic Ultrasound Imaging, 2nd ed., ch. 3).
double axial_sigma_mm(const ProbeDesc& p) {
  return std::sqrt(2.0 * std::log(2.0)) / (2.0 * kPi * p.bandwidth) * wavelength_mm(p);
}

double lateral_sigma_mm(const ProbeDesc& p, double depth_mm) {
  const double dz = (depth_mm - p.focal_depth_mm) / rayleigh_range_mm(p);
  return lateral_sigma0_mm(p) * std::sqrt(1.0 + dz * dz);
}

SpeckleModel speckle_model(const ProbeDesc& p) {
  SpeckleModel m;
  const double axial = axial_sigma_mm(p);
  m.axial_sigma_mm = std::min(kSpeckleAxialSamples * display_sample_mm(p), kSpeckleCap * axial);
  // The probe's slice thickness is the elevational two-way -6 dB width (FWHM = 2.3548 sigma); a probe
  // without one still gets a slice as thick as the pulse is long.
  m.elevation_sigma_mm = std::max(p.slice_thickness_mm / 2.3548200450309493, axial);
  const double cell_volume = std::pow(2.0 * kPi, 1.5) * axial * lateral_sigma0_mm(p) * m.elevation_sigma_mm;
  m.cell_mm = std::clamp(std::cbrt(cell_volume / kSpeckleScatterersPerCell), 0.02, 2.0);
  return m;
}

double speckle_lateral_sigma_mm(const ProbeDesc& p, double depth_mm) {
  const double spacing = line_spacing_mm(p, std::max(depth_mm, 0.0));
  return std::max(std::min(kSpeckleLateralLines * spacing, kSpeckleCap * lateral_sigma_mm(p, depth_mm)), 1e-3);
}

namespace {
// Variance gain of a real kernel w (taps -half..half, spacing `step` mm) over an input whose field
// correlation is that of the Gaussian pre-filter of sigma `pre`: sum_t sum_u w_t w_u rho(t - u), with
// rho(d) = exp(-(d step)^2 / 4 pre^2) (the autocorrelation of a Gaussian of sigma pre, normalised).
double correlated_energy(const std::vector<double>& w, double step, double pre) {
  const int n = int(w.size());
  std::vector<double> rho(static_cast<size_t>(n));  // per lag |t - u|: one exp each, not one per pair
  for (int lag = 0; lag < n; ++lag) {
    const double d = lag * step;
    rho[size_t(lag)] = std::exp(-d * d / (4.0 * pre * pre));
  }
  double e = 0.0;
  for (int t = 0; t < n; ++t)
    for (int u = 0; u < n; ++u) e += w[t] * w[u] * rho[size_t(std::abs(t - u))];
  return e;
}

// 4 pi int_0^R (exp(-q^2 / 2) - cutoff)^2 q^2 dq (pi^1.5 for an uncut Gaussian), by the midpoint rule:
// the cut pre-filter's integral of w^2 in units of sigma_a sigma_l sigma_e. A constant: computed once.
double speckle_window_energy() {
  static const double energy = [] {
    const double cutoff = std::exp(-0.5 * kSpeckleReachSigmas * kSpeckleReachSigmas);
    double sum = 0.0;
    const int steps = 2000;
    for (int i = 0; i < steps; ++i) {
      const double q = (i + 0.5) * kSpeckleReachSigmas / steps;
      const double w = std::exp(-0.5 * q * q) - cutoff;
      sum += w * w * q * q;
    }
    return 4.0 * kPi * sum * kSpeckleReachSigmas / steps;
  }();
  return energy;
}
}  // namespace

AxialKernel axial_kernel(const ProbeDesc& p) {
  const double dz = display_sample_mm(p);
  const double lambda = wavelength_mm(p);
  const double sigma = axial_sigma_mm(p);
  const double pre = speckle_model(p).axial_sigma_mm;
  const double diffuse_sigma = std::sqrt(std::max(sigma * sigma - pre * pre, 1e-12));
  const int max_half = int(gpu::shader::kUsMaxAxialTaps / 2);
  const int half = std::clamp(int(std::ceil(3.0 * sigma / dz)), 1, max_half);
  AxialKernel k;
  std::vector<double> envelope;
  for (int t = -half; t <= half; ++t) {
    const double z = t * dz;
    const double a = std::exp(-z * z / (2.0 * sigma * sigma));
    const double d = std::exp(-z * z / (2.0 * diffuse_sigma * diffuse_sigma));
    const double phase = 4.0 * kPi * z / lambda;  // two-way: the echo's delay is 2 z / c
    k.taps.emplace_back(float(a * std::cos(phase)), float(a * std::sin(phase)), float(d * std::cos(phase)),
                        float(d * std::sin(phase)));
    envelope.push_back(d);
  }
  k.diffuse_scale = float(1.0 / std::sqrt(correlated_energy(envelope, dz, pre)));
  return k;
}

std::vector<float> lateral_weights(const ProbeDesc& p) {
  namespace sh = gpu::shader;
  const uint32_t stride = sh::kUsLateralStride;
  const int max_half = int(sh::kUsMaxLateralHalf);
  std::vector<float> w(size_t(p.samples) * stride, 0.0f);
  for (uint32_t j = 0; j < p.samples; ++j) {
    float* row = w.data() + size_t(j) * stride;
    const double z = (j + 0.5) * display_sample_mm(p);
    const double spacing = line_spacing_mm(p, z);
    const double beam = lateral_sigma_mm(p, z), pre = speckle_lateral_sigma_mm(p, z);
    const double spec = std::max(beam / spacing, 0.25);
    const double diff = std::max(std::sqrt(std::max(beam * beam - pre * pre, 0.0)) / spacing, 0.25);
    const int spec_half = std::min(int(std::ceil(3.0 * spec)), max_half);
    const int diff_half = std::min(int(std::ceil(3.0 * diff)), max_half);
    for (int t = 0; t <= spec_half; ++t) row[t] = float(std::exp(-0.5 * t * t / (spec * spec)));
    row[sh::kUsLateralSpecHalf] = float(spec_half);
    std::vector<double> kernel;
    double energy = 0.0;
    for (int t = -diff_half; t <= diff_half; ++t) {
      const double v = std::exp(-0.5 * t * t / (diff * diff));
      if (t >= 0) row[sh::kUsLateralDiffuse + t] = float(v);
      kernel.push_back(v);
      energy += v * v;
    }
    row[sh::kUsLateralDiffuseHalf] = float(diff_half);
    row[sh::kUsLateralDiffuseScale] = float(1.0 / std::sqrt(correlated_energy(kernel, spacing, pre)));
    row[sh::kUsLateralDiffuseEnergy] = float(energy);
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
  const SpeckleModel speckle = speckle_model(p);
  u.scatter_cell_mm = float(speckle.cell_mm);
  u.speckle_axial_sigma_mm = float(speckle.axial_sigma_mm);
  u.speckle_elevation_sigma_mm = float(speckle.elevation_sigma_mm);
  u.speckle_lateral_lines = float(kSpeckleLateralLines);
  u.speckle_lateral_cap = float(kSpeckleCap);
  u.speckle_reach_sigmas = float(kSpeckleReachSigmas);
  u.speckle_cutoff = float(std::exp(-0.5 * kSpeckleReachSigmas * kSpeckleReachSigmas));
  u.speckle_window_energy = float(speckle_window_energy());
  // exp(-q^2 / 2) - cutoff halves at q = sqrt(-2 ln((1 + cutoff) / 2)); a Gaussian at sqrt(2 ln 2).
  u.speckle_cut_scale = float(std::sqrt(2.0 * std::log(2.0)) / std::sqrt(-2.0 * std::log(0.5 * (1.0 + double(u.speckle_cutoff)))));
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
  // Outside the body (label 0) the probe meets coupling gel, not air: sound crosses it at the scanner's
  // speed without loss (us_line treats it so before the skin). Its impedance stays the table's, so a beam
  // leaving the body still ends at air. Without this, a sample whose elevation samples straddle the skin
  // averaged in 343 m/s and delayed the rest of its line by a step that changed as the probe moved.
  out[0].slowness_us_mm = float(1.0 / kAssumedSpeedMmUs);
  out[0].attenuation_db_cm_mhz = 0.0f;
  return out;
}

}  // namespace sonovox::ultrasound_internal
