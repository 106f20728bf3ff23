// Landmarks from the labels against theory: voxelised ellipsoids at arbitrary orientations and sub-voxel
// centres (centroid, axes, spreads a/sqrt(5), volume 4/3 pi abc), an oblique plane between two tissues
// (its normal, its staircase area), and real anatomy (left vs right kidney, the liver on the right).
#include <cmath>
#include <random>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "sonovox/training/landmarks.h"
#include "sonovox/volume/body.h"
#include "sonovox/volume/phantom.h"
#include "test_support.h"

using namespace sonovox;

namespace {

constexpr uint8_t kKidney = 88, kLiver = 108, kFat = 136, kMuscle = 180;

struct Ellipsoid {
  glm::dvec3 centre;
  glm::dmat3 rot;      // columns: the semi-axes' directions
  glm::dvec3 semi;     // semi-axis lengths, mm
  bool inside(const glm::dvec3& p) const {
    const glm::dvec3 q = glm::transpose(rot) * (p - centre) / semi;
    return glm::dot(q, q) <= 1.0;
  }
};

glm::dmat3 random_rotation(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  glm::dvec3 axis;
  do axis = {u(rng), u(rng), u(rng)};
  while (glm::length(axis) < 0.2);
  const double angle = 3.14159265358979 * u(rng);
  return glm::dmat3(glm::rotate(glm::dmat4(1.0), angle, glm::normalize(axis)));
}

// Ellipsoids of `label` in air, voxel `v` mm, voxel (0,0,0) at the origin.
Result<LabelVolume> voxelise(const std::vector<Ellipsoid>& shapes, uint8_t label, double v, glm::ivec3 dims) {
  SliceStackGeometry g{dims.x, dims.y, dims.z, v, {0, 0, 0}};
  auto body = LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) {
        const glm::dvec3 p = v * glm::dvec3(x, y, k);
        uint8_t l = 0;
        for (const Ellipsoid& e : shapes) l = e.inside(p) ? label : l;
        out[y * dims.x + x] = l;
      }
    return ok_status();
  });
  if (body) body->set_tissues(TissueTable::builtin());
  return body;
}

double angle_deg(const glm::dvec3& a, const glm::dvec3& b) {
  return std::acos(std::min(1.0, std::abs(glm::dot(glm::normalize(a), glm::normalize(b))))) * 180.0 / 3.14159265358979;
}

}  // namespace

TEST_CASE("two rotated ellipsoids: two pieces with their centroids, axes, spreads and volumes", "[cpu]") {
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<double> jitter(0.0, 1.0);
  const double v = 1.3;  // mm: not a divisor of anything below
  for (int round = 0; round < 3; ++round) {
    const Ellipsoid a{{60 + jitter(rng), 55 + jitter(rng), 70 + jitter(rng)}, random_rotation(rng), {34, 17, 9}};
    const Ellipsoid b{{150 + jitter(rng), 60 + jitter(rng), 75 + jitter(rng)}, random_rotation(rng), {25, 14, 11}};
    auto body = voxelise({a, b}, kKidney, v, {160, 95, 115});
    REQUIRE(body.ok());
    auto pieces = tissue_components(*body, kKidney);
    REQUIRE(pieces.ok());
    REQUIRE(pieces->size() == 2);
    const Ellipsoid* truth[2] = {&a, &b};  // a is the larger: listed first
    for (int i = 0; i < 2; ++i) {
      const TissueShape& s = (*pieces)[size_t(i)];
      const Ellipsoid& e = *truth[i];
      INFO("round " << round << " piece " << i);
      CHECK(glm::length(s.centroid_mm - e.centre) < 0.3 * v);
      const double true_ml = 4.0 / 3.0 * 3.14159265358979 * e.semi.x * e.semi.y * e.semi.z * 1e-3;
      CHECK(std::abs(s.volume_ml / true_ml - 1.0) < 0.02);
      for (int k = 0; k < 3; ++k) {
        // A solid ellipsoid's spread along a semi-axis of length s is s / sqrt(5).
        CHECK(std::abs(s.sigma_mm[k] / (e.semi[k] / std::sqrt(5.0)) - 1.0) < 0.03);
        const glm::dvec3 axis = e.rot[k];
        CHECK(angle_deg(s.axes[size_t(k)], axis) < 2.0);
        CHECK(std::abs(glm::length(s.axes[size_t(k)]) - 1.0) < 1e-9);
      }
      CHECK(std::abs(glm::dot(s.axes[0], s.axes[1])) < 1e-9);
    }
    // Together: the volume-weighted centroid.
    auto all = tissue_shape(*body, kKidney);
    REQUIRE(all.ok());
    const auto& p = *pieces;
    const glm::dvec3 mean =
        (p[0].centroid_mm * double(p[0].voxels) + p[1].centroid_mm * double(p[1].voxels)) / double(p[0].voxels + p[1].voxels);
    CHECK(all->voxels == p[0].voxels + p[1].voxels);
    CHECK(glm::length(all->centroid_mm - mean) < 1e-6);
  }
}

TEST_CASE("an oblique plane between two tissues: its normal, centroid and staircase area", "[cpu]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double v = 1.1;
  const glm::ivec3 dims(70, 64, 58);
  int predicted = 0;  // rounds whose normal across the gap the theory predicts (no axis at the threshold)
  for (int round = 0; round < 4; ++round) {
    glm::dvec3 n;
    do n = {u(rng), u(rng), u(rng)};
    while (glm::length(n) < 0.3);
    n = glm::normalize(n);
    const glm::dvec3 c = v * glm::dvec3(dims) * 0.5 + glm::dvec3(u(rng), u(rng), u(rng));
    // Inside a sphere of radius R: fat where (p - c).n < 0, muscle beyond; the flat disc between them.
    const double R = 26.0;
    SliceStackGeometry g{dims.x, dims.y, dims.z, v, {0, 0, 0}};
    auto body = LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
      for (int y = 0; y < dims.y; ++y)
        for (int x = 0; x < dims.x; ++x) {
          const glm::dvec3 d = v * glm::dvec3(x, y, k) - c;
          out[y * dims.x + x] = glm::length(d) > R ? 0 : glm::dot(d, n) < 0 ? kFat : kMuscle;
        }
      return ok_status();
    });
    REQUIRE(body.ok());
    auto f = tissue_interface(*body, kFat, kMuscle);
    REQUIRE(f.ok());
    INFO("round " << round << " normal " << n.x << "," << n.y << "," << n.z);
    CHECK(angle_deg(f->normal, n) < 1.5);
    CHECK(glm::dot(f->normal, n) > 0);  // from fat into muscle
    CHECK(std::abs(glm::dot(f->centroid_mm - c, n)) < 0.6 * v);
    CHECK(glm::length(f->centroid_mm - c) < 1.0 * v);
    // A staircase over a disc of radius R: each axis' faces cover the disc's projection, pi R^2 |n_i|.
    const double expected = 3.14159265358979 * R * R * (std::abs(n.x) + std::abs(n.y) + std::abs(n.z));
    CHECK(std::abs(f->area_mm2 / expected - 1.0) < 0.04);
    CHECK(f->mean_gap_mm == 0.0);
    // The other way round: the same faces, the opposite normal.
    auto back = tissue_interface(*body, kMuscle, kFat);
    REQUIRE(back.ok());
    CHECK(back->faces == f->faces);
    CHECK(glm::length(back->normal + f->normal) < 1e-9);

    // A slab of another tissue (thickness t) between them: found across the gap, not without it.
    const double t = 4.7;
    auto gapped = LabelVolume::from_slices(g, [&](int k, uint8_t* out) {
      for (int y = 0; y < dims.y; ++y)
        for (int x = 0; x < dims.x; ++x) {
          const glm::dvec3 d = v * glm::dvec3(x, y, k) - c;
          const double s = glm::dot(d, n);
          out[y * dims.x + x] = glm::length(d) > R ? 0 : s < -t / 2 ? kFat : s > t / 2 ? kMuscle : kLiver;
        }
      return ok_status();
    });
    REQUIRE(gapped.ok());
    CHECK(tissue_interface(*gapped, kFat, kMuscle, 0.0).error().code == ErrorCode::NotFound);
    const double gap = 3.0 * t;
    auto across = tissue_interface(*gapped, kFat, kMuscle, gap);
    REQUIRE(across.ok());
    // Theory of the definition: a face along axis i crosses the slab in t / |n_i|, so only the axes with
    // |n_i| >= t / gap see the other side; the mean normal is n without the others' components.
    glm::dvec3 seen = n;
    bool near_threshold = false;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(n[i]) < t / gap) seen[i] = 0.0;
      near_threshold |= std::abs(std::abs(n[i]) - t / gap) < 0.08;
    }
    if (!near_threshold) {
      CHECK(angle_deg(across->normal, seen) < 2.5);
      ++predicted;
    }
    CHECK(glm::dot(across->normal, n) > 0);
    CHECK(across->mean_gap_mm >= t - 2.0 * v);
    CHECK(std::abs(glm::dot(across->centroid_mm - c, n)) < 1.0 * v);  // halfway across the slab
  }
  CHECK(predicted >= 2);
}

TEST_CASE("absent tissues, tissues that never touch and oversized boxes are refused by name", "[cpu]") {
  std::mt19937 rng(3);
  const Ellipsoid e{{30, 30, 30}, random_rotation(rng), {10, 8, 6}};
  auto body = voxelise({e}, kKidney, 1.0, {60, 60, 60});
  REQUIRE(body.ok());
  auto none = tissue_shape(*body, kLiver);
  REQUIRE_FALSE(none.ok());
  CHECK(none.error().code == ErrorCode::NotFound);
  CHECK_THAT(none.error().message, Catch::Matchers::ContainsSubstring("label 108 (Liver)"));
  auto apart = tissue_interface(*body, kKidney, kLiver);
  REQUIRE_FALSE(apart.ok());
  CHECK_THAT(apart.error().message, Catch::Matchers::ContainsSubstring("sees label 108 (Liver)"));
  auto bad_gap = tissue_interface(*body, kKidney, kLiver, -1.0);
  REQUIRE_FALSE(bad_gap.ok());
  CHECK_THAT(bad_gap.error().message, Catch::Matchers::ContainsSubstring("max_gap_mm -1"));
  LandmarkOptions small;
  small.max_box_voxels = 1000;
  auto big = tissue_components(*body, kKidney, small);
  REQUIRE_FALSE(big.ok());
  CHECK(big.error().code == ErrorCode::OutOfMemory);
  CHECK_THAT(big.error().message, Catch::Matchers::ContainsSubstring("label 88 (Kidney) spans a"));
}

namespace {
// Real anatomy: two kidneys, one each side of the body's midline (+y is the body's left), the liver one
// piece on the right, the liver-kidney interface (hepatorenal recess) next to the right kidney.
void check_abdomen(const LabelVolume& body) {
  const IndexBox all = body.active_bbox();
  const double mid_y = body.index_to_world(glm::dvec3(all.min + all.max) * 0.5).y;
  LandmarkOptions o;
  o.min_voxels = 50;
  auto kidneys = tissue_components(body, kKidney, o);
  REQUIRE(kidneys.ok());
  REQUIRE(kidneys->size() == 2);
  const TissueShape& k0 = (*kidneys)[0];
  const TissueShape& k1 = (*kidneys)[1];
  CHECK((k0.centroid_mm.y - mid_y) * (k1.centroid_mm.y - mid_y) < 0);  // opposite sides
  CHECK(double(k1.voxels) / double(k0.voxels) > 0.6);
  for (const TissueShape& k : *kidneys) {
    CHECK(k.volume_ml > 60);
    CHECK(k.volume_ml < 400);
    CHECK(std::abs(k.axes[0].z) > 0.7);  // a kidney's long axis runs head to foot
  }
  auto liver = tissue_components(body, kLiver, o);
  REQUIRE(liver.ok());
  REQUIRE(!liver->empty());
  CHECK((*liver)[0].centroid_mm.y < mid_y);  // the body's right
  CHECK(double((*liver)[0].voxels) > 0.95 * double(tissue_shape(body, kLiver)->voxels));
  const TissueShape& right = k0.centroid_mm.y < k1.centroid_mm.y ? k0 : k1;
  auto recess = tissue_interface(body, kLiver, kKidney, 20.0);
  REQUIRE(recess.ok());
  CHECK(recess->mean_gap_mm <= 20.0);
  CHECK(glm::length(recess->centroid_mm - right.centroid_mm) < 3.0 * right.sigma_mm[0]);
  CHECK(glm::dot(recess->normal, right.centroid_mm - recess->centroid_mm) > 0);  // the liver's face toward it
}
}  // namespace

TEST_CASE("phantom: left and right kidney, the liver on the right, the hepatorenal interface", "[cpu]") {
  auto body = make_phantom({.voxel_mm = 2.0});
  REQUIRE(body.ok());
  check_abdomen(*body);
}

TEST_CASE("AustinMan 2 mm: left and right kidney, the liver on the right, the hepatorenal interface", "[cpu][austinman]") {
  SVX_REQUIRE_AUSTINMAN(folder, "2mm");
  auto body = load_body(folder);
  REQUIRE(body.ok());
  check_abdomen(*body);
}
