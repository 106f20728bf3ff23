#pragma once
// Internals of engine/ultrasound that tests reach directly: the model's constants, the parameter block
// the kernels read, the axial PSF taps and the tissue block.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec4.hpp>

#include "us_layout.h"
#include "sonovox/ultrasound/probe.h"
#include "sonovox/volume/tissue_table.h"

namespace sonovox::ultrasound_internal {

// The scanner's assumed speed of sound, 1540 m/s = 1.54 mm/us (the soft-tissue convention every
// B-mode scanner uses to turn time into depth).
inline constexpr double kAssumedSpeedMmUs = 1.54;
// Physical samples run past the display depth by this fraction, so tissue faster than 1540 m/s still
// fills the display (display depth = true depth * 1540 / c).
inline constexpr double kPhysicalDepthMargin = 0.125;
// Diffuse scatter amplitude relative to a specular echo of pressure reflection coefficient r: chosen so
// liver (sigma 0.3) lies about 10 dB below a fat/muscle interface (r = 0.10), as on clinical images.
inline constexpr double kBackscatterGain = 0.12;
// Specular echo amplitude ~ |cos(incidence)|^2: a smooth interface returns little beyond ~30 degrees.
inline constexpr double kSpecularExponent = 2.0;
// External air between the face and the skin is coupling gel (water-like, 1.48 MRayl [N]).
inline constexpr double kGelImpedanceMrayl = 1.48;
// Half window (samples) of the box-filtered impedance gradient giving interface normals.
inline constexpr uint32_t kGradientHalfWindow = 2;
// Tissue-fixed speckle (docs/ARCHITECTURE.md, "Speckle"): every sample gathers the rest-space scatterers
// around it through a Gaussian pre-filter in the probe frame, wide enough that the sample grid resolves
// it (so any move, not only whole sample spacings, moves the speckle continuously), narrower than the PSF;
// the image-space kernels then add the rest of the axial and lateral PSF (Gaussian widths add in
// quadrature). Elevation has no image-space kernel: the pre-filter there is the whole elevational PSF.
// Effective scatterers per resolution cell at mu0 = 1 ((2 pi)^1.5 sigma_a sigma_l sigma_e at the focus):
// the scatterer lattice's cell is sized for it (>= 10 gives Rayleigh statistics; Wagner et al. 1983).
inline constexpr double kSpeckleScatterersPerCell = 8.0;
// Pre-filter sigmas: axial in physical sample spacings, lateral in line spacings, each at most
// kSpeckleCap of the PSF's sigma there (the rest is left to the image-space kernel).
inline constexpr double kSpeckleAxialSamples = 0.7;
inline constexpr double kSpeckleLateralLines = 0.75;
inline constexpr double kSpeckleCap = 0.8;
// The pre-filter exp(-q/2) - exp(-R^2/2) is cut at R sigmas where it reaches 0 continuously.
inline constexpr double kSpeckleReachSigmas = 2.2;

double wavelength_mm(const ProbeDesc& probe);
uint32_t physical_samples(const ProbeDesc& probe);
double display_sample_mm(const ProbeDesc& probe);
// Lateral PSF sigma at the focus: FWHM = lambda * focal depth / aperture.
double lateral_sigma0_mm(const ProbeDesc& probe);
// Depth over which the lateral sigma grows by sqrt(2): the 7 lambda F^2 depth of field (F = focus / aperture).
double rayleigh_range_mm(const ProbeDesc& probe);

// The PSF's axial sigma (the pulse envelope) and lateral sigma at a true depth (the Gaussian beam).
double axial_sigma_mm(const ProbeDesc& probe);
double lateral_sigma_mm(const ProbeDesc& probe, double depth_mm);

// The speckle pre-filter (see kSpeckle*): scatterer lattice cell, axial and elevational sigmas, and the
// lateral sigma at a depth (us_sample.comp computes the same from the parameter block).
struct SpeckleModel {
  double cell_mm = 0, axial_sigma_mm = 0, elevation_sigma_mm = 0;
};
SpeckleModel speckle_model(const ProbeDesc& probe);
double speckle_lateral_sigma_mm(const ProbeDesc& probe, double depth_mm);

// The peak-normalised analytic axial PSF on the display grid, t = -half..half: xy the specular kernel
// exp(-(t dz)^2 / 2 s^2) exp(i 4 pi t dz / lambda) (s = axial_sigma_mm), zw the diffuse kernel, the same
// with s^2 less the speckle pre-filter's sigma^2. `diffuse_scale` makes the diffuse output's variance
// that of its input, for the pre-filtered (correlated) input the gather produces.
struct AxialKernel {
  std::vector<glm::vec4> taps;
  float diffuse_scale = 1.0f;
};
AxialKernel axial_kernel(const ProbeDesc& probe);

// The lateral PSF per display sample (layout: kUsLateral* in shaders/us_shared.h): specular weights
// exp(-t^2 / 2 sigma^2), sigma the beam's at that depth in line spacings; diffuse weights with the
// pre-filter's share taken out, their variance-preserving scale and their sum of squares.
std::vector<float> lateral_weights(const ProbeDesc& probe);

// The kernels' parameter block. `volume_origin_mm` / `voxel_mm`: the label grid's index frame.
gpu::shader::UsParams make_params(const ProbeDesc& probe, const ProbeFrame& frame, const glm::dvec3& volume_origin_mm,
                                  double voxel_mm);

// One UsTissue per label value; labels absent from the table read as external air.
std::array<gpu::shader::UsTissue, 256> tissue_block(const TissueTable& table);

}  // namespace sonovox::ultrasound_internal
