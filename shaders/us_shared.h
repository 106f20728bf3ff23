// The ultrasound stage's GPU structs and constants, shared between shaders/us_*.comp (GLSL) and
// engine/ultrasound (C++; engine/ultrasound/us_layout.h static_asserts their std430 layout). Kept apart from
// shaders/sonovox_shared.h so a change here rebuilds only the ultrasound stage.
#ifndef SONOVOX_US_SHARED_H
#define SONOVOX_US_SHARED_H

#include "sonovox_shared.h"  // DispatchBase, kSpecLocalSizeX

#include "shared_begin.h"

// --- ultrasound (engine/ultrasound, shaders/us_*.comp) --------------------------------------------
// Every ultrasound kernel reads one UsParams at binding 0 and gets only a DispatchBase as push constants.
SVX_CONST(uint, kUsLocalSize, 64u);
SVX_CONST(uint, kUsSampleChunk, 64u);    // us_sample: consecutive physical samples per invocation
SVX_CONST(uint, kUsAxialRun, 8u);        // us_axial: consecutive display samples per invocation
SVX_CONST(uint, kUsLateralRun, 8u);      // us_lateral: neighbouring lines per invocation
SVX_CONST(uint, kUsProbeConvex, 0u);
SVX_CONST(uint, kUsProbeLinear, 1u);
SVX_CONST(uint, kUsProbePhased, 2u);
SVX_CONST(uint, kUsMaxAxialTaps, 129u);    // axial PSF kernel length limit (odd)
SVX_CONST(uint, kUsMaxLateralHalf, 12u);   // lateral PSF half-width limit, in lines
// Lateral weight table, kUsLateralStride floats per display sample: specular weights t = 0..half at
// [0, kUsMaxLateralHalf], the specular half at kUsLateralSpecHalf; diffuse weights at
// kUsLateralDiffuse + t, the diffuse half, the diffuse scale and the diffuse kernel's sum of squares after.
SVX_CONST(uint, kUsLateralStride, 32u);
SVX_CONST(uint, kUsLateralSpecHalf, 13u);
SVX_CONST(uint, kUsLateralDiffuse, 16u);
SVX_CONST(uint, kUsLateralDiffuseHalf, 29u);
SVX_CONST(uint, kUsLateralDiffuseScale, 30u);
SVX_CONST(uint, kUsLateralDiffuseEnergy, 31u);
SVX_CONST(uint, kUsTissueCount, 256u);     // one UsTissue per label value

struct UsParams {
  vec4 position_mm;   // probe face centre (posed space)
  vec4 beam;          // unit beam axis (into the body)
  vec4 lateral;       // unit lateral axis (image +x)
  vec4 elevation;     // unit elevation axis (across the slice)
  vec4 volume_origin_mm;  // xyz: world position of voxel (0,0,0)'s centre; w: voxel size (mm)
  vec4 tgc_db_lo;     // TGC bands 0..3 (dB), band b centred at (b + 0.5) * depth / 8
  vec4 tgc_db_hi;     // TGC bands 4..7
  uint probe_type;    // kUsProbe*
  uint lines;
  uint phys_samples;  // samples along each line in physical (true-distance) steps of sample_mm
  uint samples;       // display samples per line, display_sample_mm apart at 1540 m/s
  uint elevation_samples;
  uint seed;
  uint axial_taps;    // odd, <= kUsMaxAxialTaps
  uint image_width;
  uint image_height;
  uint gradient_half_window;  // samples either side used for the interface normal
  uint pad0;
  uint pad1;
  float radius_mm;    // convex: radius of curvature; phased: 0; linear: unused
  float angle0_rad;   // first line's angle from the beam axis (toward +lateral)
  float dangle_rad;   // angle step between lines
  float x0_mm;        // linear: first line's lateral offset
  float dx_mm;        // linear: line spacing
  float sample_mm;    // physical sample spacing
  float display_sample_mm;  // display sample spacing (depth_mm / samples)
  float elevation_step_mm;  // spacing of the elevation samples
  float depth_mm;
  float frequency_mhz;
  float c0_mm_us;           // the scanner's assumed speed of sound (1.54 mm/us)
  float scatter_cell_mm;    // edge of the rest-space scatterer lattice cell (one candidate scatterer each)
  float backscatter_gain;   // diffuse scatter amplitude scale relative to specular sqrt(R)
  float specular_exponent;  // specular echo amplitude falls as |cos(incidence)|^specular_exponent
  float gel_impedance_mrayl;  // external air before the first tissue is coupling gel of this Z
  float lateral_sigma0_mm;  // lateral PSF sigma at the focus
  float focal_depth_mm;
  float rayleigh_range_mm;  // lateral sigma grows as sqrt(1 + ((z - focus) / rayleigh_range)^2)
  float axial_diffuse_scale;  // 1/sqrt(sum |h|^2) of the peak-normalised axial kernel
  float gain_db;
  float dynamic_range_db;
  float mm_per_px;          // scan conversion: square pixels
  float image_u0_mm;        // lateral plane coordinate of pixel column 0's centre
  float image_v0_mm;        // depth plane coordinate of pixel row 0's centre (0 = face centre)
  // Tissue-fixed speckle (us_sample.comp): each sample gathers the rest-space scatterers around it through
  // a Gaussian pre-filter in the probe frame; the image-space axial and lateral kernels add the rest.
  float speckle_axial_sigma_mm;      // pre-filter sigma along the beam
  float speckle_elevation_sigma_mm;  // across the slice: the whole elevational PSF (two-way)
  float speckle_lateral_lines;       // lateral pre-filter sigma in line spacings ...
  float speckle_lateral_cap;         // ... at most this fraction of the beam's lateral sigma
  float speckle_reach_sigmas;        // the pre-filter is cut (smoothly, to 0) at this many sigmas
  float speckle_cutoff;              // exp(-reach^2 / 2): subtracted so the weight reaches 0 continuously
  float speckle_window_energy;       // integral of the cut pre-filter's square over sigma_a sigma_l sigma_e
  float speckle_cut_scale;           // the cut pre-filter's sigma over the Gaussian's of the same FWHM
};

// Acoustic properties of one label, from the tissue table.
struct UsTissue {
  float impedance_mrayl;
  float slowness_us_mm;     // 1 / speed of sound
  float attenuation_db_cm_mhz;
  float speckle_density;    // mu0: probability that a scatterer cell holds a scatterer
  float speckle_sigma;      // scatterer amplitude spread
  float pad0;
  float pad1;
  float pad2;
};

// us_sample.comp output, one per (line, physical sample): elevation-averaged properties.
struct UsSample {
  float impedance_mrayl;
  float slowness_us_mm;
  float attenuation_db_cm_mhz;
  float impedance_elevation_gradient;  // dZ / d(elevation) in MRayl/mm
  float scatter_re;         // rest-space scatterer sum (complex), already scaled by the tissue's sigma
  float scatter_im;
  uint label;               // the centre elevation sample's label
  float edge_frac;          // where the labels changed between the previous sample and this one: 0 at the
                            // previous sample's centre, 1 at this one's (impedance-step weighted over the
                            // elevation samples; 0.5 where nothing changed)
};

struct UsPush {
  DispatchBase dispatch;
};
// us_map_translate.comp (TranslationMapping): rest = posed - offset_mm.xyz.
struct UsTranslatePush {
  DispatchBase dispatch;
  vec4 offset_mm;
};
// --- end ultrasound -------------------------------------------------------------------------------

#include "shared_end.h"
#endif
