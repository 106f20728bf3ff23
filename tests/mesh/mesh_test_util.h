#pragma once
// Synthetic label grids for the mesh tests: an analytic ball, nested boxes, random labels.
#include <cmath>
#include <random>

#include <catch2/catch_test_macros.hpp>

#include "sonovox/volume/label_volume.h"

namespace sonovox::mesh_test {

// A ball of `label` of radius r voxels centred at c (voxel coordinates), in a grid of n^3 voxels.
inline LabelVolume make_ball(int n, glm::dvec3 c, double r, uint8_t label = 180, double voxel_mm = 1.0) {
  SliceStackGeometry g{n, n, n, voxel_mm, {-5.0, 3.0, 11.0}};
  auto v = LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const glm::dvec3 d = glm::dvec3(x, y, k) - c;
        out[y * n + x] = d.x * d.x + d.y * d.y + d.z * d.z <= r * r ? label : 0;
      }
    return ok_status();
  });
  REQUIRE(v.ok());
  return std::move(v).value();
}

// Random labels from `palette` inside a box, air around it (with uniform patches that become tiles).
inline LabelVolume make_random(glm::ivec3 dims, uint32_t seed, std::vector<uint8_t> palette, int air_border = 2,
                               double air_fraction = 0.0) {
  SliceStackGeometry g{dims.x, dims.y, dims.z, 1.0, {-3, 5, 7}};
  auto v = LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
    std::mt19937 rng(seed * 7919u + uint32_t(k) * 104729u + 17u);
    std::uniform_real_distribution<double> u(0, 1);
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        uint8_t l;
        const bool border = x < air_border || y < air_border || k < air_border || x >= dims.x - air_border ||
                            y >= dims.y - air_border || k >= dims.z - air_border;
        if (border) l = 0;
        else if (x >= 8 && x < 24 && y >= 8 && y < 24 && k >= 8 && k < 24) l = palette[0];  // tiles
        else if (u(rng) < air_fraction) l = 0;
        else l = palette[rng() % palette.size()];
        out[y * g.width + x] = l;
      }
    return ok_status();
  });
  REQUIRE(v.ok());
  return std::move(v).value();
}

}  // namespace sonovox::mesh_test
