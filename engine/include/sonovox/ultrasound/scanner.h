#pragma once
// Scanner: forms B-mode frames of a body on the GPU.
//
//   auto scanner = Scanner::create(ctx, body);            // uploads the NanoVDB labels + tissue table
//   auto frame = scanner->scan(probe, placement);         // UltrasoundFrame: image, mask, labels, envelope
//
// Stages (one compute kernel each, GPU time of each in UltrasoundFrame::stages):
//   points   posed-space sample points (line, physical sample, elevation sample)  us_points.comp
//   mapping  posed -> rest point mapping, a pluggable PointMapping (identity by default; with the
//            identity both run inside the sample kernel and these two stages read ~0 ms)
//   sample   label + acoustic properties + rest-space scatterers, elevation-averaged us_sample.comp
//   line     along-line attenuation, reflection, transmission, time of flight    us_line.comp
//   axial    axial PSF (Gaussian-modulated cosine, analytic form)                us_axial.comp
//   lateral  lateral PSF, envelope detection, TGC, gain, log compression          us_lateral.comp
//   scan_convert  polar -> Cartesian (bilinear), fan mask, label image             us_scan_convert.comp
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "sonovox/gpu/gpu.h"
#include "sonovox/gpu/point_mapping.h"
#include "sonovox/result.h"
#include "sonovox/ultrasound/probe.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

// PointGrid, PointMapping and IdentityMapping: sonovox/gpu/point_mapping.h.

// rest = posed - offset_mm: a rigidly moved body (the whole body shifted by offset_mm). A real GPU pass
// (us_map_translate.comp); tests use it to check that speckle moves with the tissue.
class TranslationMapping final : public PointMapping {
 public:
  static Result<std::unique_ptr<TranslationMapping>> create(gpu::Context& ctx);
  ~TranslationMapping() override;
  const char* name() const override { return "translation"; }
  glm::dvec3 offset_mm{0.0};
  Status record(gpu::Context& ctx, VkCommandBuffer cmd, const gpu::Buffer& points, uint32_t count) override;

 private:
  TranslationMapping();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct StageTime {
  std::string stage;
  double gpu_ms = 0.0;
};

struct UltrasoundFrame {
  uint32_t width = 0, height = 0;   // image
  std::vector<uint8_t> image;       // B-mode, 8-bit gray, black outside the fan
  std::vector<uint8_t> mask;        // 255 inside the fan, 0 outside
  std::vector<uint8_t> labels;      // tissue gray value shown at each pixel, 0 outside the fan
  uint32_t lines = 0, samples = 0;  // envelope shape
  std::vector<float> envelope;      // detected envelope before log compression, lines x samples, row-major
  std::vector<uint8_t> line_labels; // tissue at each (line, display sample), lines x samples
  FanGeometry fan;
  ProbeFrame frame;                 // where the probe was (after snapping)
  std::vector<StageTime> stages;    // GPU milliseconds per stage
  double total_gpu_ms() const;
};

struct ScanOptions {
  bool read_envelope = true;        // copy the envelope and line labels back (the image always is)
};

class Scanner {
 public:
  // Uploads the body's NanoVDB label grid and its tissue table. The volume must outlive the scanner
  // only for snap_to_skin (the GPU copy is the scanner's own).
  static Result<Scanner> create(gpu::Context& ctx, const LabelVolume& body);
  Scanner(Scanner&&) noexcept;
  Scanner& operator=(Scanner&&) noexcept;
  ~Scanner();

  // The mapping stage (identity by default). The scanner keeps it alive.
  void set_mapping(std::shared_ptr<PointMapping> mapping);
  const PointMapping& mapping() const;

  Result<UltrasoundFrame> scan(const ProbeDesc& probe, const ProbePlacement& placement,
                               const ScanOptions& options = {});

  struct Impl;

 private:
  explicit Scanner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sonovox
