#pragma once
// Speckle comparisons on scan-converted images (tests/ultrasound/test_speckle_motion.cpp,
// tests/rig/gpu_speckle_motion.cpp): amplitude with the log compression undone, interior masks, NCC after
// the best sub-pixel shift along one axis or, tile by tile, in 2-D.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sonovox/ultrasound/scanner.h"

namespace sonovox::test {

// The scan-converted image as linear amplitude (the log compression undone).
inline std::vector<double> amplitude(const UltrasoundFrame& f, const ProbeDesc& p) {
  std::vector<double> a(f.image.size());
  for (size_t i = 0; i < a.size(); ++i) a[i] = std::pow(10.0, (f.image[i] / 255.0 - 1.0) * p.dynamic_range_db / 20.0);
  return a;
}

// Pixels labelled `label` whose whole (2r+1)^2 neighbourhood is too, in rows [y0, y1).
inline std::vector<uint32_t> interior(const UltrasoundFrame& f, uint8_t label, int r, uint32_t y0, uint32_t y1) {
  std::vector<uint32_t> out;
  const int w = int(f.width), h = int(f.height);
  for (int y = std::max(int(y0), r); y < std::min(int(y1), h - r); ++y)
    for (int x = r; x < w - r; ++x) {
      bool in = true;
      for (int dy = -r; dy <= r && in; dy += r)
        for (int dx = -r; dx <= r && in; dx += r) in = f.labels[size_t(y + dy) * w + x + dx] == label && f.mask[size_t(y + dy) * w + x + dx];
      if (in) out.push_back(uint32_t(y * w + x));
    }
  return out;
}

// NCC over `pixels` of b against a sampled s pixels further along x (axis 0) or y (axis 1), linear
// interpolation between pixels.
inline double shifted_ncc(const std::vector<double>& a, const std::vector<double>& b, uint32_t width,
                   const std::vector<uint32_t>& pixels, double s, int axis) {
  const int i0 = int(std::floor(s));
  const double f = s - i0;
  const long step = axis == 0 ? 1 : long(width);
  double ma = 0, mb = 0;
  std::vector<double> va(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    const long p = long(pixels[i]) + i0 * step;
    va[i] = (1 - f) * a[size_t(p)] + f * a[size_t(p + step)];
    ma += va[i];
    mb += b[pixels[i]];
  }
  ma /= pixels.size();
  mb /= pixels.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < pixels.size(); ++i) {
    const double x = va[i] - ma, y = b[pixels[i]] - mb;
    sab += x * y;
    saa += x * x;
    sbb += y * y;
  }
  return sab / std::sqrt(saa * sbb);
}

// The best NCC over shifts within +-2 pixels of `expect`, in 1/20 pixel steps.
inline double best_ncc(const std::vector<double>& a, const std::vector<double>& b, uint32_t width,
                const std::vector<uint32_t>& pixels, double expect, int axis) {
  double best = -1.0;
  for (double s = expect - 2.0; s <= expect + 2.0 + 1e-9; s += 0.05) best = std::max(best, shifted_ncc(a, b, width, pixels, s, axis));
  return best;
}

// The median over tiles of `tile` x `tile` pixels lying wholly in `mask` of the best NCC of b's tile with a
// shifted by (dx, dy): integer shifts within +-reach, then 0.1-pixel steps within +-1 of the best (bilinear).
// `count` gets the number of tiles.
inline double median_local_ncc(const std::vector<double>& a, const std::vector<double>& b, uint32_t width, uint32_t height,
                               const std::vector<uint8_t>& mask, int tile, int reach, size_t* count = nullptr) {
  std::vector<double> best_per_tile;
  const int w = int(width), h = int(height);
  std::vector<double> ta(size_t(tile) * tile), tb(size_t(tile) * tile);
  for (int y = reach + 1; y + tile + reach + 1 < h; y += tile)
    for (int x = reach + 1; x + tile + reach + 1 < w; x += tile) {
      bool inside = true;
      for (int j = 0; j < tile && inside; ++j)
        for (int i = 0; i < tile && inside; ++i) inside = mask[size_t(y + j) * w + x + i] != 0;
      if (!inside) continue;
      double mb = 0;
      for (int j = 0; j < tile; ++j)
        for (int i = 0; i < tile; ++i) mb += tb[size_t(j) * tile + i] = b[size_t(y + j) * w + x + i];
      mb /= tb.size();
      auto at = [&](double dy, double dx) {
        const int iy = int(std::floor(dy)), ix = int(std::floor(dx));
        const double fy = dy - iy, fx = dx - ix;
        double ma = 0;
        for (int j = 0; j < tile; ++j)
          for (int i = 0; i < tile; ++i) {
            const size_t p = size_t(y + j + iy) * w + x + i + ix;
            ma += ta[size_t(j) * tile + i] = (1 - fy) * ((1 - fx) * a[p] + fx * a[p + 1]) + fy * ((1 - fx) * a[p + w] + fx * a[p + w + 1]);
          }
        ma /= ta.size();
        double sab = 0, saa = 0, sbb = 0;
        for (size_t k = 0; k < ta.size(); ++k) {
          sab += (ta[k] - ma) * (tb[k] - mb);
          saa += (ta[k] - ma) * (ta[k] - ma);
          sbb += (tb[k] - mb) * (tb[k] - mb);
        }
        return sab / std::sqrt(saa * sbb);
      };
      double best = -1.0;
      int by = 0, bx = 0;
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx)
          if (const double v = at(dy, dx); v > best) { best = v; by = dy; bx = dx; }
      for (int sy = -10; sy <= 10; ++sy)
        for (int sx = -10; sx <= 10; ++sx) best = std::max(best, at(by + 0.1 * sy, bx + 0.1 * sx));
      best_per_tile.push_back(best);
    }
  if (count) *count = best_per_tile.size();
  if (best_per_tile.empty()) return -1.0;
  std::nth_element(best_per_tile.begin(), best_per_tile.begin() + best_per_tile.size() / 2, best_per_tile.end());
  return best_per_tile[best_per_tile.size() / 2];
}

}  // namespace sonovox::test
