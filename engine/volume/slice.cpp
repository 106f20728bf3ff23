#include "sonovox/volume/slice.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <tbb/parallel_for.h>

namespace sonovox {

namespace {
bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

Status validate(const SliceDesc& d) {
  if (!finite(d.origin_mm) || !finite(d.normal) || !finite(d.up)) {
    return fail(ErrorCode::InvalidArgument, "slice: origin, normal and up must be finite numbers");
  }
  if (glm::length(d.normal) < 1e-9) return fail(ErrorCode::InvalidArgument, "slice: normal must not be zero");
  const glm::dvec3 n = glm::normalize(d.normal);
  const glm::dvec3 u = d.up - glm::dot(d.up, n) * n;
  if (glm::length(u) < 1e-6 * std::max(1.0, glm::length(d.up))) {
    return fail(ErrorCode::InvalidArgument, "slice: up must not be parallel to the normal (or zero)");
  }
  if (d.width_px <= 0 || d.height_px <= 0 || d.width_px > 16384 || d.height_px > 16384) {
    return fail(ErrorCode::InvalidArgument, "slice: size must be 1..16384 pixels per side, got ", d.width_px,
                " x ", d.height_px);
  }
  if (!(d.pixel_mm > 0) || !std::isfinite(d.pixel_mm)) {
    return fail(ErrorCode::InvalidArgument, "slice: pixel size must be a positive number of mm, got ", d.pixel_mm);
  }
  return ok_status();
}

Result<LabelImage> sample_slice(const LabelVolume& volume, const SliceDesc& d, const PointMapFn& map) {
  SVX_TRY(validate(d));
  const glm::dvec3 n = glm::normalize(d.normal);
  const glm::dvec3 up = glm::normalize(d.up - glm::dot(d.up, n) * n);
  // Right-handed image frame: right = up x normal, so a viewer looking along -normal sees +right to the right.
  const glm::dvec3 right = glm::cross(up, n);
  LabelImage img;
  img.width = d.width_px;
  img.height = d.height_px;
  img.labels.assign(size_t(d.width_px) * d.height_px, 0);
  tbb::parallel_for(0, d.height_px, [&](int row) {
    const double v = (0.5 * d.height_px - (row + 0.5)) * d.pixel_mm;
    for (int col = 0; col < d.width_px; ++col) {
      const double u = ((col + 0.5) - 0.5 * d.width_px) * d.pixel_mm;
      glm::dvec3 p = d.origin_mm + u * right + v * up;
      if (map) p = map(p);
      img.labels[size_t(row) * d.width_px + col] = volume.label_at_world(p);
    }
  });
  return img;
}

std::vector<uint8_t> colorize(const LabelImage& image, const TissueTable& table) {
  std::vector<uint8_t> rgb(image.labels.size() * 3);
  for (size_t i = 0; i < image.labels.size(); ++i) {
    const uint8_t l = image.labels[i];
    std::array<uint8_t, 3> c{0, 0, 0};
    if (l != 0) {
      const TissueProperties* t = table.find(l);
      c = t ? t->color_rgb : std::array<uint8_t, 3>{255, 0, 255};
    }
    rgb[3 * i] = c[0];
    rgb[3 * i + 1] = c[1];
    rgb[3 * i + 2] = c[2];
  }
  return rgb;
}

}  // namespace sonovox
