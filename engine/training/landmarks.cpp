// Landmarks from the labels (sonovox/training/landmarks.h): a tissue's bounding box from the sparse grid's
// leaves and tiles, then its voxels read densely over that box; moments of the voxel centres give the
// centroid and, through the covariance's eigenvectors (Eigen), the principal axes.
#include "sonovox/training/landmarks.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <tbb/parallel_for.h>
#include <tbb/enumerable_thread_specific.h>

namespace sonovox {
namespace {

std::string tissue_name(const LabelVolume& body, uint8_t label) {
  const TissueProperties* t = body.tissues().find(label);
  return "label " + std::to_string(int(label)) + (t != nullptr ? " (" + t->name + ")" : std::string());
}

// The voxel bounding box of `label` (empty when the body has none).
IndexBox label_box(const LabelVolume& body, uint8_t label) {
  const std::vector<LabelLeafView> leaves = body.leaves();
  tbb::enumerable_thread_specific<IndexBox> boxes([] { return IndexBox{glm::ivec3(INT32_MAX), glm::ivec3(INT32_MIN)}; });
  auto add = [](IndexBox& b, const glm::ivec3& lo, const glm::ivec3& hi) {
    b.min = glm::min(b.min, lo);
    b.max = glm::max(b.max, hi);
  };
  tbb::parallel_for(size_t(0), leaves.size(), [&](size_t i) {
    const LabelLeafView& leaf = leaves[i];
    IndexBox& b = boxes.local();
    for (int off = 0; off < 512; ++off) {
      if (leaf.at(off) != label) continue;
      const glm::ivec3 p = leaf.origin + glm::ivec3(off >> 6, (off >> 3) & 7, off & 7);
      add(b, p, p);
    }
  });
  IndexBox box{glm::ivec3(INT32_MAX), glm::ivec3(INT32_MIN)};
  for (const IndexBox& b : boxes) add(box, b.min, b.max);
  for (const LabelTileView& t : body.tiles())
    if (t.label == label) add(box, t.min, t.min + (t.size - 1));
  return box.min.x == INT32_MAX ? IndexBox{} : box;
}

// The labels of `box`, read densely; refused beyond options.max_box_voxels.
Result<std::vector<uint8_t>> read_dense(const LabelVolume& body, const IndexBox& box, uint8_t label,
                                        const LandmarkOptions& options, const char* fn) {
  const glm::ivec3 d = box.dims();
  const uint64_t n = uint64_t(d.x) * uint64_t(d.y) * uint64_t(d.z);
  if (n > options.max_box_voxels) {
    return fail(ErrorCode::OutOfMemory, fn, ": ", tissue_name(body, label), " spans a ", d.x, " x ", d.y, " x ", d.z,
                " voxel box (", n, " voxels), more than LandmarkOptions::max_box_voxels (", options.max_box_voxels,
                ")");
  }
  std::vector<uint8_t> labels(n);
  body.read_box(box, labels.data());
  return labels;
}

// Sums of the voxel centres (box-relative index coordinates) and of their outer products.
struct Moments {
  uint64_t n = 0;
  glm::dvec3 sum{0.0};
  glm::dmat3 sum_sq{0.0};
  void add(const glm::dvec3& p) {
    ++n;
    sum += p;
    sum_sq += glm::outerProduct(p, p);
  }
};

TissueShape shape_of(const LabelVolume& body, uint8_t label, const Moments& m, const IndexBox& where,
                     const IndexBox& box) {
  TissueShape s;
  s.label = label;
  s.voxels = m.n;
  const double v = body.voxel_mm();
  s.volume_ml = double(m.n) * v * v * v * 1e-3;
  const glm::dvec3 mean = m.sum / double(m.n);
  s.centroid_mm = body.index_to_world(glm::dvec3(where.min) + mean);
  const glm::dmat3 cov = m.sum_sq / double(m.n) - glm::outerProduct(mean, mean);
  Eigen::Matrix3d c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c(i, j) = cov[j][i];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);  // eigenvalues ascending
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = eig.eigenvectors().col(2 - k);
    glm::dvec3 axis(e.x(), e.y(), e.z());
    const int big = std::abs(axis.x) >= std::abs(axis.y) ? (std::abs(axis.x) >= std::abs(axis.z) ? 0 : 2)
                                                         : (std::abs(axis.y) >= std::abs(axis.z) ? 1 : 2);
    if (axis[big] < 0) axis = -axis;
    s.axes[size_t(k)] = glm::normalize(axis);
    s.sigma_mm[k] = std::sqrt(std::max(eig.eigenvalues()(2 - k), 0.0)) * v;
  }
  s.box = box;
  return s;
}

Status absent(const LabelVolume& body, uint8_t label, const char* fn) {
  return fail(ErrorCode::NotFound, fn, ": the body has no voxel of ", tissue_name(body, label));
}

// The labels over the bounding box of `label` grown by `margin`; NotFound when the body has none of it.
struct Dense {
  IndexBox box;
  std::vector<uint8_t> labels;
};
Result<Dense> dense_around(const LabelVolume& body, uint8_t label, int margin, const LandmarkOptions& options,
                           const char* fn) {
  Dense d;
  d.box = label_box(body, label);
  if (d.box.empty()) return absent(body, label, fn).error();
  d.box.min -= margin;
  d.box.max += margin;
  auto labels = read_dense(body, d.box, label, options, fn);
  if (!labels) return labels.error();
  d.labels = std::move(*labels);
  return d;
}

}  // namespace

Result<TissueShape> tissue_shape(const LabelVolume& body, uint8_t label, const LandmarkOptions& options) {
  auto dense = dense_around(body, label, 0, options, "tissue_shape");
  if (!dense) return dense.error();
  const glm::ivec3 d = dense->box.dims();
  Moments m;
  size_t i = 0;
  for (int z = 0; z < d.z; ++z)
    for (int y = 0; y < d.y; ++y)
      for (int x = 0; x < d.x; ++x, ++i)
        if (dense->labels[i] == label) m.add({x, y, z});
  return shape_of(body, label, m, dense->box, dense->box);
}

Result<std::vector<TissueShape>> tissue_components(const LabelVolume& body, uint8_t label,
                                                   const LandmarkOptions& options) {
  auto dense = dense_around(body, label, 0, options, "tissue_components");
  if (!dense) return dense.error();
  const IndexBox box = dense->box;
  const glm::ivec3 d = box.dims();
  const size_t sx = 1, sy = size_t(d.x), sz = size_t(d.x) * size_t(d.y);
  std::vector<uint8_t>& in = dense->labels;  // reused: label -> 1 (unvisited), visited -> 0
  for (uint8_t& v : in) v = v == label;
  std::vector<TissueShape> out;
  std::vector<size_t> stack;
  for (size_t seed = 0; seed < in.size(); ++seed) {
    if (!in[seed]) continue;
    Moments m;
    IndexBox piece{glm::ivec3(INT32_MAX), glm::ivec3(INT32_MIN)};
    in[seed] = 0;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      const glm::ivec3 p(int(i % sy), int((i / sy) % size_t(d.y)), int(i / sz));
      m.add(glm::dvec3(p));
      piece.min = glm::min(piece.min, p);
      piece.max = glm::max(piece.max, p);
      for (int k = 0; k < 27; ++k) {
        const glm::ivec3 q = p + glm::ivec3(k % 3 - 1, (k / 3) % 3 - 1, k / 9 - 1);
        if (q.x < 0 || q.y < 0 || q.z < 0 || q.x >= d.x || q.y >= d.y || q.z >= d.z) continue;
        const size_t j = size_t(q.x) * sx + size_t(q.y) * sy + size_t(q.z) * sz;
        if (!in[j]) continue;
        in[j] = 0;
        stack.push_back(j);
      }
    }
    if (m.n < options.min_voxels) continue;
    out.push_back(shape_of(body, label, m, box, {box.min + piece.min, box.min + piece.max}));
  }
  std::stable_sort(out.begin(), out.end(), [](const TissueShape& a, const TissueShape& b) { return a.voxels > b.voxels; });
  return out;
}

Result<TissueInterface> tissue_interface(const LabelVolume& body, uint8_t a, uint8_t b, double max_gap_mm,
                                         const LandmarkOptions& options) {
  constexpr const char* fn = "tissue_interface";
  if (!(max_gap_mm >= 0.0) || !std::isfinite(max_gap_mm)) {
    return fail(ErrorCode::InvalidArgument, fn, ": max_gap_mm ", max_gap_mm, " must be a finite number >= 0");
  }
  const double v = body.voxel_mm();
  const int reach = 1 + int(std::floor(max_gap_mm / v + 1e-9));  // steps from a voxel of a to one of b
  // Every voxel of b a face can see lies within a's box grown by `reach`.
  auto dense = dense_around(body, a, reach, options, fn);
  if (!dense) return dense.error();
  const IndexBox box = dense->box;
  const glm::ivec3 d = box.dims();
  const std::vector<uint8_t>& l = dense->labels;
  auto at = [&](const glm::ivec3& p) { return l[size_t(p.x) + size_t(d.x) * (size_t(p.y) + size_t(d.y) * size_t(p.z))]; };
  TissueInterface f;
  f.a = a;
  f.b = b;
  glm::dvec3 centre_sum(0.0), normal_sum(0.0);
  double gap_sum = 0.0;
  for (int z = reach; z < d.z - reach; ++z)
    for (int y = reach; y < d.y - reach; ++y)
      for (int x = reach; x < d.x - reach; ++x) {
        const glm::ivec3 p(x, y, z);
        if (at(p) != a) continue;
        for (int k = 0; k < 6; ++k) {
          glm::ivec3 dir(0);
          dir[k / 2] = k % 2 ? 1 : -1;
          if (at(p + dir) == a) continue;  // not a face of a
          for (int s = 1; s <= reach; ++s) {
            const uint8_t q = at(p + s * dir);
            if (q == a || q == 0) break;  // the gap is tissue or fluid, never the air outside the body
            if (q != b) continue;
            ++f.faces;
            const double gap = s - 1;  // voxels of other tissue between the two
            gap_sum += gap * v;
            centre_sum += glm::dvec3(p) + (0.5 + 0.5 * gap) * glm::dvec3(dir);
            normal_sum += glm::dvec3(dir);
            break;
          }
        }
      }
  if (f.faces == 0) {
    return fail(ErrorCode::NotFound, fn, ": no face of ", tissue_name(body, a), " sees ", tissue_name(body, b),
                max_gap_mm > 0 ? " within " + std::to_string(max_gap_mm) + " mm" : std::string(" (they never touch)"));
  }
  f.area_mm2 = double(f.faces) * v * v;
  f.mean_gap_mm = gap_sum / double(f.faces);
  f.centroid_mm = body.index_to_world(glm::dvec3(box.min) + centre_sum / double(f.faces));
  const double len = glm::length(normal_sum);
  if (len > 1e-9 * double(f.faces)) f.normal = normal_sum / len;
  return f;
}

}  // namespace sonovox
