#pragma once
// Purpose-made test phantoms and envelope statistics for the ultrasound tests.
//
// Phantom frame: a block of tissue below z = kTopMm, the probe on its top face looking down (-z), image
// +x = world +x, elevation along y. Tissue values come from a custom TissueTable (same TSV columns as
// assets/tissues.tsv) so each test controls exactly the property it measures.
#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch_test_macros.hpp>

#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/label_volume.h"
#include "sonovox/volume/tissue_table.h"

namespace sonovox::test {

inline constexpr double kTopMm = 120.0;

struct TissueRow {
  int gray;
  const char* name;
  double speed_m_s, density_kg_m3, attenuation_db_cm_mhz, speckle_density, speckle_sigma;
};

// A tissue table with external air at 0 plus `rows`; Z = density * speed.
inline TissueTable make_table(const std::vector<TissueRow>& rows) {
  std::ostringstream tsv;
  tsv << "gray\tname\tcolor\tspeed_m_s\tdensity_kg_m3\timpedance_mrayl\tattenuation_db_cm_mhz\tspeckle_density\t"
         "speckle_sigma\tsource\n";
  tsv << "0\tExternalAir\t#000000\t343\t1.2\t0.0004116\t7.5\t0\t0\ttest\n";
  for (const TissueRow& r : rows) {
    tsv << r.gray << '\t' << r.name << "\t#808080\t" << r.speed_m_s << '\t' << r.density_kg_m3 << '\t'
        << r.speed_m_s * r.density_kg_m3 * 1e-6 << '\t' << r.attenuation_db_cm_mhz << '\t' << r.speckle_density
        << '\t' << r.speckle_sigma << "\ttest\n";
  }
  auto t = TissueTable::parse(tsv.str(), "test table");
  if (!t) FAIL("test tissue table: " << t.error().message);
  return std::move(t).value();
}

inline double impedance(const TissueRow& r) { return r.speed_m_s * r.density_kg_m3 * 1e-6; }

// A block x in [-half_x, half_x], y in [-half_y, half_y], z in [0, kTopMm) labelled by label(x, y, depth)
// with depth = kTopMm - z (mm below the probe face).
using DepthLabelFn = std::function<uint8_t(double x, double y, double depth)>;
inline LabelVolume make_block(double half_x, double half_y, double voxel_mm, const DepthLabelFn& label,
                              const TissueTable& table) {
  SliceStackGeometry g;
  g.width = int(std::lround(2 * half_x / voxel_mm));
  g.height = int(std::lround(2 * half_y / voxel_mm));
  g.slices = int(std::lround(kTopMm / voxel_mm));
  g.voxel_mm = voxel_mm;
  g.origin_mm = glm::dvec3(-half_x + 0.5 * voxel_mm, -half_y + 0.5 * voxel_mm, 0.5 * voxel_mm);
  auto v = LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
    const double z = g.origin_mm.z + k * voxel_mm;
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i)
        out[j * g.width + i] = label(g.origin_mm.x + i * voxel_mm, g.origin_mm.y + j * voxel_mm, kTopMm - z);
    return ok_status();
  });
  if (!v) FAIL("test phantom: " << v.error().message);
  v->set_tissues(table);
  return std::move(v).value();
}

// The probe on the block's top face, looking down, lateral +x.
inline ProbePlacement top_placement(double x_mm = 0.0) {
  return {.position_mm = {x_mm, 0.0, kTopMm}, .beam = {0, 0, -1}, .lateral = {1, 0, 0}};
}

// A linear probe with flat TGC and no gain.
inline ProbeDesc linear_probe(double width_mm, uint32_t lines, double depth_mm, uint32_t samples, double f_mhz) {
  ProbeDesc p = probe_preset(ProbeType::Linear);
  p.width_mm = width_mm;
  p.lines = lines;
  p.depth_mm = depth_mm;
  p.samples = samples;
  p.frequency_mhz = f_mhz;
  p.focal_depth_mm = 0.5 * depth_mm;
  p.tgc_db.fill(0.0);
  p.gain_db = 0.0;
  return p;
}

// Linear probe: the line nearest lateral position x_mm; the display sample nearest depth_mm.
inline uint32_t line_at(const ProbeDesc& p, double x_mm) {
  return uint32_t(std::lround((x_mm + 0.5 * p.width_mm) / p.width_mm * (p.lines - 1)));
}
inline uint32_t sample_at(const ProbeDesc& p, double depth_mm) {
  return uint32_t(std::lround(depth_mm / p.depth_mm * p.samples - 0.5));
}

inline float env(const UltrasoundFrame& f, uint32_t line, uint32_t sample) {
  return f.envelope[size_t(line) * f.samples + sample];
}

struct Stats {
  double mean = 0, sd = 0;
  size_t n = 0;
};
// Envelope statistics over lines [l0, l1] x samples [s0, s1].
inline Stats region_stats(const UltrasoundFrame& f, uint32_t l0, uint32_t l1, uint32_t s0, uint32_t s1) {
  double sum = 0, sum2 = 0;
  size_t n = 0;
  for (uint32_t l = l0; l <= l1; ++l)
    for (uint32_t s = s0; s <= s1; ++s) {
      const double v = env(f, l, s);
      sum += v;
      sum2 += v * v;
      ++n;
    }
  Stats st;
  st.n = n;
  st.mean = sum / n;
  st.sd = std::sqrt(std::max(0.0, sum2 / n - st.mean * st.mean));
  return st;
}

// Normalised cross-correlation of two equally long sequences.
inline double ncc(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) { ma += a[i]; mb += b[i]; }
  ma /= a.size();
  mb /= b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// The envelope of lines [l0, l0 + count) and samples [s0, s1] as one sequence, each depth's mean over
// those lines removed (so the depth trend of attenuation and TGC does not count as correlation).
inline std::vector<double> envelope_block(const UltrasoundFrame& f, uint32_t l0, uint32_t count, uint32_t s0, uint32_t s1) {
  std::vector<double> out;
  for (uint32_t l = l0; l < l0 + count; ++l)
    for (uint32_t s = s0; s <= s1; ++s) out.push_back(env(f, l, s));
  const uint32_t n = s1 - s0 + 1;
  for (uint32_t s = 0; s < n; ++s) {
    double m = 0;
    for (uint32_t l = 0; l < count; ++l) m += out[size_t(l) * n + s];
    m /= count;
    for (uint32_t l = 0; l < count; ++l) out[size_t(l) * n + s] -= m;
  }
  return out;
}

// The median over lines [l0, l1] of each line's envelope maximum within samples [s0, s1].
inline double median_peak(const UltrasoundFrame& f, uint32_t l0, uint32_t l1, uint32_t s0, uint32_t s1) {
  std::vector<double> peaks;
  for (uint32_t l = l0; l <= l1; ++l) {
    float m = 0;
    for (uint32_t s = s0; s <= s1; ++s) m = std::max(m, env(f, l, s));
    peaks.push_back(m);
  }
  std::nth_element(peaks.begin(), peaks.begin() + peaks.size() / 2, peaks.end());
  return peaks[peaks.size() / 2];
}

// Display depth (mm) of the envelope's maximum on `line` within [z0, z1] mm, refined by a parabola.
inline double peak_depth_mm(const UltrasoundFrame& f, const ProbeDesc& p, uint32_t line, double z0, double z1) {
  const uint32_t s0 = sample_at(p, z0), s1 = sample_at(p, z1);
  uint32_t best = s0;
  for (uint32_t s = s0; s <= s1; ++s)
    if (env(f, line, s) > env(f, line, best)) best = s;
  double off = 0.0;
  if (best > 0 && best + 1 < f.samples) {
    const double a = env(f, line, best - 1), b = env(f, line, best), c = env(f, line, best + 1);
    const double den = a - 2 * b + c;
    if (den != 0) off = 0.5 * (a - c) / den;
  }
  return (best + 0.5 + off) * p.depth_mm / p.samples;
}

inline UltrasoundFrame require_scan(Scanner& s, const ProbeDesc& p, const ProbePlacement& at) {
  auto f = s.scan(p, at);
  if (!f) FAIL("scan failed: " << f.error().message);
  return std::move(f).value();
}

}  // namespace sonovox::test
