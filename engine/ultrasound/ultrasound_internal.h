#pragma once
// Internals of engine/ultrasound that tests reach directly: the model's constants, the parameter block
// the kernels read, the axial PSF taps and the tissue block.
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "sonovox/gpu/shared.h"
#include "sonovox/ultrasound/probe.h"
#include "sonovox/volume/tissue_table.h"

namespace sonovox::ultrasound_internal {

// The scanner's assumed speed of sound, 1540 m/s = 1.54 mm/us (the soft-tissue convention every
// B-mode scanner uses to turn time into depth).
inline constexpr double kAssumedSpeedMmUs = 1.54;
// Physical samples run past the display depth by this fraction, so tissue faster than 1540 m/s still
// fills the display (display depth = true depth * 1540 / c).
inline constexpr double kPhysicalDepthMargin = 0.125;
// Edge of the rest-space scatterer lattice cell: finer than any sample spacing we use, so neighbouring
// samples read independent scatterers and the speckle size is set by the PSF, not by the lattice.
inline constexpr double kScatterCellMm = 0.05;
// Diffuse scatter amplitude relative to a specular echo of pressure reflection coefficient r: chosen so
// liver (sigma 0.3) lies about 10 dB below a fat/muscle interface (r = 0.10), as on clinical images.
inline constexpr double kBackscatterGain = 0.12;
// Specular echo amplitude ~ |cos(incidence)|^2: a smooth interface returns little beyond ~30 degrees.
inline constexpr double kSpecularExponent = 2.0;
// External air between the face and the skin is coupling gel (water-like, 1.48 MRayl [N]).
inline constexpr double kGelImpedanceMrayl = 1.48;
// Half window (samples) of the box-filtered impedance gradient giving interface normals.
inline constexpr uint32_t kGradientHalfWindow = 2;
// Axial PSF envelope sigma in wavelengths (a ~2.5-cycle two-way pulse: FWHM 1.18 lambda).
inline constexpr double kAxialSigmaWavelengths = 0.5;

double wavelength_mm(const ProbeDesc& probe);
uint32_t physical_samples(const ProbeDesc& probe);
double display_sample_mm(const ProbeDesc& probe);
// Lateral PSF sigma at the focus: FWHM = lambda * focal depth / aperture.
double lateral_sigma0_mm(const ProbeDesc& probe);
// Depth over which the lateral sigma grows by sqrt(2): the 7 lambda F^2 depth of field (F = focus / aperture).
double rayleigh_range_mm(const ProbeDesc& probe);

// The peak-normalised analytic axial PSF on the display grid: h(t) = exp(-(t dz)^2 / 2 s^2) exp(i 4 pi t dz / lambda),
// t = -half..half; `diffuse_scale` = 1 / sqrt(sum |h|^2).
struct AxialKernel {
  std::vector<glm::vec2> taps;
  float diffuse_scale = 1.0f;
};
AxialKernel axial_kernel(const ProbeDesc& probe);

// The lateral PSF per display sample: kUsLateralStride floats each, weights exp(-t^2 / 2 sigma^2) for
// t = 0..half (sigma in lines: the Gaussian beam's sigma at that depth over the line spacing), the last
// float = half.
std::vector<float> lateral_weights(const ProbeDesc& probe);

// The kernels' parameter block. `volume_origin_mm` / `voxel_mm`: the label grid's index frame.
gpu::shader::UsParams make_params(const ProbeDesc& probe, const ProbeFrame& frame, const glm::dvec3& volume_origin_mm,
                                  double voxel_mm);

// One UsTissue per label value; labels absent from the table read as external air.
std::array<gpu::shader::UsTissue, 256> tissue_block(const TissueTable& table);

}  // namespace sonovox::ultrasound_internal
