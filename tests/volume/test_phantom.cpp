// Tests of the procedural phantom: determinism, bounds, size and placement of the body and its organs,
// the layers (skin outermost), the gaps between limbs and trunk, and make_phantom's volume.
#include <catch2/catch_test_macros.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "sonovox/volume/phantom.h"

using sonovox::make_phantom;
using sonovox::phantom_bounds_mm;
using sonovox::phantom_label_at;
using sonovox::PhantomDesc;

namespace {

namespace gray {
constexpr uint8_t ExternalAir = 0, InternalAir = 2, Colon = 4, ColonInternal = 6, BrainGreyMatter = 12,
                  Bladder = 16, Aorta = 20, VentricleAtrium = 27, BloodVessel = 28, BrainWhiteMatter = 32,
                  GallBladder = 44, Cerebellum = 52, HeartMuscle = 61, BoneCortical = 84, Kidney = 88,
                  BoneMarrow = 92, Liver = 108, Cartilage = 112, LungInflated = 128, Fat = 136,
                  SmallIntestine = 164, SmallIntestineInternal = 165, Muscle = 180, Diaphragm = 181,
                  SpinalCord = 184, Spleen = 188, VitreousHumor = 196, Stomach = 200, StomachInternal = 201,
                  SkinDry = 204;
}

struct Bounds {
  glm::dvec3 lo, hi;
};
Bounds bounds() {
  Bounds b;
  phantom_bounds_mm(b.lo, b.hi);
  return b;
}

// Per-label statistics of phantom_label_at on a lattice of voxel centres at multiples of `step` mm.
struct LatticeStats {
  double step = 0;
  std::array<uint64_t, 256> count{};
  std::array<glm::dvec3, 256> sum{};
  std::array<glm::dvec3, 256> lo{}, hi{};
  uint64_t body = 0;
  glm::dvec3 body_sum{0.0};
  glm::dvec3 body_lo{std::numeric_limits<double>::infinity()};
  glm::dvec3 body_hi{-std::numeric_limits<double>::infinity()};

  glm::dvec3 centroid(uint8_t l) const { return sum[l] / double(count[l]); }
  glm::dvec3 body_centroid() const { return body_sum / double(body); }
};

LatticeStats lattice_stats(double step) {
  LatticeStats s;
  s.step = step;
  s.lo.fill(glm::dvec3(std::numeric_limits<double>::infinity()));
  s.hi.fill(glm::dvec3(-std::numeric_limits<double>::infinity()));
  const Bounds b = bounds();
  const glm::ivec3 i0(glm::floor(b.lo / step)), i1(glm::ceil(b.hi / step));
  for (int k = i0.z; k <= i1.z; ++k)
    for (int j = i0.y; j <= i1.y; ++j)
      for (int i = i0.x; i <= i1.x; ++i) {
        const glm::dvec3 p = glm::dvec3(i, j, k) * step;
        const uint8_t l = phantom_label_at(p);
        if (l == gray::ExternalAir) continue;
        s.count[l]++;
        s.sum[l] += p;
        s.lo[l] = glm::min(s.lo[l], p);
        s.hi[l] = glm::max(s.hi[l], p);
        s.body++;
        s.body_sum += p;
        s.body_lo = glm::min(s.body_lo, p);
        s.body_hi = glm::max(s.body_hi, p);
      }
  return s;
}

// Evaluated once (about 6 M points) and shared by the tests below.
const LatticeStats& stats4() {
  static const LatticeStats s = lattice_stats(4.0);
  return s;
}

}  // namespace

TEST_CASE("phantom is deterministic", "[phantom]") {
  const glm::dvec3 points[] = {{0, 0, 1000}, {30, -60, 1190}, {-40, 72, 1145}, {0, 0, 1700}, {0, 100, 500}};
  for (const glm::dvec3& p : points) {
    const uint8_t a = phantom_label_at(p);
    for (int n = 0; n < 3; ++n) CHECK(phantom_label_at(p) == a);
  }
  // Independent of the order of evaluation: a point gives the same label after others.
  const uint8_t liver = phantom_label_at({8, -60, 1195});
  for (double z = 0; z < 1800; z += 37) (void)phantom_label_at({0, 0, z});
  CHECK(phantom_label_at({8, -60, 1195}) == liver);
  CHECK(liver == gray::Liver);
}

TEST_CASE("phantom bounds contain every non-air point", "[phantom]") {
  const Bounds b = bounds();
  REQUIRE(b.lo.x < b.hi.x);
  REQUIRE(b.lo.y < b.hi.y);
  REQUIRE(b.lo.z < b.hi.z);
  const double step = 2.0;
  int non_air = 0, samples = 0;
  auto face = [&](int axis, double value) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (double a = b.lo[u]; a <= b.hi[u]; a += step)
      for (double c = b.lo[v]; c <= b.hi[v]; c += step) {
        glm::dvec3 p;
        p[axis] = value, p[u] = a, p[v] = c;
        non_air += phantom_label_at(p) != gray::ExternalAir;
        ++samples;
      }
  };
  for (int axis = 0; axis < 3; ++axis) {
    face(axis, b.lo[axis]);
    face(axis, b.hi[axis]);
  }
  CHECK(samples > 100000);
  CHECK(non_air == 0);
  // And the box is not much larger than the body.
  const LatticeStats& s = stats4();
  CHECK(s.body_lo.x - b.lo.x < 16);
  CHECK(b.hi.x - s.body_hi.x < 16);
  CHECK(s.body_lo.y - b.lo.y < 16);
  CHECK(b.hi.y - s.body_hi.y < 16);
  CHECK(b.hi.z - s.body_hi.z < 16);
}

TEST_CASE("phantom stands on z = 0, is adult-sized and centred", "[phantom]") {
  const LatticeStats& s = stats4();
  INFO("body z range " << s.body_lo.z << " .. " << s.body_hi.z);
  CHECK(s.body_lo.z >= 0);
  CHECK(s.body_lo.z <= 10);
  const double height = s.body_hi.z - s.body_lo.z;
  CHECK(height >= 1600);
  CHECK(height <= 1900);
  const glm::dvec3 c = s.body_centroid();
  INFO("centroid " << c.x << ", " << c.y << ", " << c.z);
  CHECK(std::abs(c.x) < 20);
  CHECK(std::abs(c.y) < 20);
  // Nothing below the soles: the floor is air.
  int below_floor = 0;
  for (double x = -100; x <= 250; x += 5)
    for (double y = -200; y <= 200; y += 5) below_floor += phantom_label_at({x, y, -0.5}) != gray::ExternalAir;
  CHECK(below_floor == 0);
  // Body volume of a ~70 kg adult: 55-85 litres.
  const double litres = double(s.body) * 64.0 / 1e6;
  CHECK(litres > 55);
  CHECK(litres < 85);
  // Left-right symmetric outline: as much body on each side.
  uint64_t left = 0, right = 0;
  for (double z = 50; z < 1750; z += 50)
    for (double y = 2; y < 400; y += 4)
      for (double x = -150; x < 250; x += 4) {
        left += phantom_label_at({x, y, z}) != gray::ExternalAir;
        right += phantom_label_at({x, -y, z}) != gray::ExternalAir;
      }
  CHECK(std::abs(double(left) - double(right)) < 0.01 * double(left + right));
}

TEST_CASE("phantom contains the organs", "[phantom]") {
  const LatticeStats& s = stats4();
  const uint8_t required[] = {
      gray::SkinDry,     gray::Fat,           gray::Muscle,          gray::BoneCortical,
      gray::BoneMarrow,  gray::Cartilage,     gray::SpinalCord,      gray::BrainGreyMatter,
      gray::BrainWhiteMatter, gray::Cerebellum, gray::VitreousHumor, gray::LungInflated,
      gray::InternalAir, gray::HeartMuscle,   gray::VentricleAtrium, gray::Diaphragm,
      gray::Liver,       gray::GallBladder,   gray::Stomach,         gray::StomachInternal,
      gray::Spleen,      gray::Kidney,        gray::Aorta,           gray::BloodVessel,
      gray::Bladder,     gray::SmallIntestine, gray::SmallIntestineInternal, gray::Colon,
      gray::ColonInternal};
  for (uint8_t l : required) {
    INFO("label " << int(l));
    CHECK(s.count[l] > 0);
  }
  // Every label used is in the tissue table.
  const sonovox::TissueTable& table = sonovox::TissueTable::builtin();
  for (int l = 1; l < 256; ++l) {
    if (s.count[l] == 0) continue;
    INFO("label " << l);
    CHECK(table.contains(static_cast<uint8_t>(l)));
  }
  // Organ sizes in the range of an adult (4 mm lattice: 64 mm^3 per sample).
  auto ml = [&](uint8_t l) { return double(s.count[l]) * 64.0 / 1000.0; };
  CHECK(ml(gray::Liver) > 1000);
  CHECK(ml(gray::Liver) < 2500);
  CHECK(ml(gray::LungInflated) > 3000);
  CHECK(ml(gray::LungInflated) < 7000);
  CHECK(ml(gray::Kidney) > 150);
  CHECK(ml(gray::Kidney) < 500);
  CHECK(ml(gray::BrainGreyMatter) + ml(gray::BrainWhiteMatter) > 1000);
  CHECK(ml(gray::BrainGreyMatter) + ml(gray::BrainWhiteMatter) < 1700);
}

TEST_CASE("phantom organs are anatomically placed", "[phantom]") {
  const LatticeStats& s = stats4();
  const glm::dvec3 body = s.body_centroid();
  const glm::dvec3 liver = s.centroid(gray::Liver), spleen = s.centroid(gray::Spleen);
  const glm::dvec3 heart = s.centroid(gray::HeartMuscle), lungs = s.centroid(gray::LungInflated);
  const glm::dvec3 kidneys = s.centroid(gray::Kidney), bladder = s.centroid(gray::Bladder);
  const glm::dvec3 stomach = s.centroid(gray::Stomach), brain = s.centroid(gray::BrainWhiteMatter);
  CHECK(liver.y < -20);             // body's right
  CHECK(spleen.y > 40);             // body's left ...
  CHECK(spleen.x < body.x);         // ... and posterior
  CHECK(stomach.y > 0);             // left upper quadrant
  CHECK(heart.y > 0);               // left of centre ...
  CHECK(heart.y < 60);              // ... but only slightly
  CHECK(heart.z > s.hi[gray::Diaphragm].z - 20);  // on top of the diaphragm
  CHECK(heart.z > liver.z);
  CHECK(lungs.z > liver.z);
  CHECK(lungs.z > s.centroid(gray::Diaphragm).z);
  CHECK(liver.z < s.hi[gray::Diaphragm].z);
  CHECK(bladder.z < s.lo[gray::Kidney].z);  // bladder below the kidneys
  CHECK(kidneys.x < body.x - 20);           // kidneys posterior
  CHECK(std::abs(kidneys.y) < 20);          // one on each side
  CHECK(brain.z > 1550);
  CHECK(s.centroid(gray::VitreousHumor).x > brain.x);  // eyes in front
  CHECK(s.centroid(gray::GallBladder).y < 0);
  // The aorta runs from the chest to the pelvis; the spinal cord down the back.
  CHECK(s.hi[gray::Aorta].z - s.lo[gray::Aorta].z > 300);
  CHECK(s.centroid(gray::SpinalCord).x < kidneys.x);
  // Both kidneys: some on each side at the centroid's height.
  uint64_t left = 0, right = 0;
  const glm::dvec3 b = s.body_centroid();
  for (double z = kidneys.z - 40; z <= kidneys.z + 40; z += 4)
    for (double y = 4; y <= 140; y += 4)
      for (double x = b.x - 120; x <= b.x; x += 4) {
        left += phantom_label_at({x, y, z}) == gray::Kidney;
        right += phantom_label_at({x, -y, z}) == gray::Kidney;
      }
  CHECK(left > 100);
  CHECK(right > 100);
}

// Along a line of constant x and z, the runs of air and body as y goes from `y0` to `y1`.
struct Run {
  bool air;
  double from, to;
};
std::vector<Run> runs_along_y(double x, double z, double y0, double y1, double step = 0.25) {
  std::vector<Run> runs;
  const double dir = y1 > y0 ? 1 : -1;
  for (double y = y0; dir * (y1 - y) >= 0; y += dir * step) {
    const bool air = phantom_label_at({x, y, z}) == gray::ExternalAir;
    if (runs.empty() || runs.back().air != air) runs.push_back({air, y, y});
    runs.back().to = y;
  }
  return runs;
}

TEST_CASE("phantom arms and thighs are apart from the trunk", "[phantom]") {
  const LatticeStats& s = stats4();
  const double height = s.body_hi.z - s.body_lo.z;
  // Mid upper arm: about 72 % of the height (shoulder ~82 %, elbow ~63 %).
  for (double zf : {0.70, 0.72, 0.74}) {
    const double z = s.body_lo.z + zf * height;
    for (double side : {-1.0, 1.0}) {
      for (double x = -30; x <= 15; x += 5) {
        const std::vector<Run> runs = runs_along_y(x, z, 0, side * 400);
        INFO("z " << z << " x " << x << " side " << side);
        // trunk, air gap, arm, outside air
        REQUIRE(runs.size() >= 4);
        CHECK(!runs[0].air);
        CHECK(runs[1].air);
        CHECK(std::abs(runs[1].to - runs[1].from) >= 10);
        CHECK(!runs[2].air);
        // Skin on both faces of the gap.
        CHECK(phantom_label_at({x, runs[1].from - side * 0.5, z}) == gray::SkinDry);
        CHECK(phantom_label_at({x, runs[1].to + side * 0.5, z}) == gray::SkinDry);
      }
    }
  }
  // The arms never touch the trunk below the armpit: along every row at these heights the gap stays open.
  for (double z = s.body_lo.z + 0.50 * height; z <= s.body_lo.z + 0.74 * height; z += 20) {
    for (double side : {-1.0, 1.0}) {
      double widest = 0;
      for (double x = -150; x <= 150; x += 2) {
        const std::vector<Run> runs = runs_along_y(x, z, 0, side * 400, 0.5);
        if (runs.size() >= 4 && !runs[0].air) widest = std::max(widest, std::abs(runs[1].to - runs[1].from));
        if (runs.size() >= 4 && !runs[0].air && !runs[2].air) {
          INFO("z " << z << " x " << x << " side " << side);
          CHECK(std::abs(runs[1].to - runs[1].from) >= 10);
        }
      }
      CHECK(widest >= 10);
    }
  }
  // Hands beside the thighs: any body run after the thigh (a hand) is 10 mm or more away from it.
  for (double z = s.body_lo.z + 0.39 * height; z <= s.body_lo.z + 0.49 * height; z += 20) {
    for (double side : {-1.0, 1.0}) {
      for (double x = -100; x <= 150; x += 5) {
        const std::vector<Run> runs = runs_along_y(x, z, 0, side * 400, 0.5);
        INFO("hand z " << z << " x " << x << " side " << side);
        for (size_t i = 1; i + 1 < runs.size(); ++i) {
          if (runs[i].air && !runs[i - 1].air && !runs[i + 1].air) CHECK(std::abs(runs[i].to - runs[i].from) >= 10);
        }
      }
    }
  }
  // Thighs: an air gap between them at mid-thigh.
  for (double zf : {0.33, 0.38, 0.42}) {
    const double z = s.body_lo.z + zf * height;
    for (double x = -40; x <= 40; x += 10) {
      const std::vector<Run> runs = runs_along_y(x, z, -300, 300);
      INFO("thighs z " << z << " x " << x);
      REQUIRE(runs.size() >= 5);  // air, leg, air gap, leg, air
      double gap = 0;
      for (size_t i = 1; i + 1 < runs.size(); ++i) {
        if (runs[i].air && runs[i].from < 0 && runs[i].to > 0) gap = runs[i].to - runs[i].from;
      }
      CHECK(gap >= 10);
    }
  }
}

TEST_CASE("phantom skin is the outermost layer", "[phantom]") {
  // On a 2 mm lattice, every body voxel with an air neighbour (6-neighbourhood) is skin.
  const Bounds b = bounds();
  const double step = 2.0;
  const glm::ivec3 i0(glm::floor(b.lo / step)), i1(glm::ceil(b.hi / step));
  const glm::ivec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  uint64_t surface = 0, not_skin = 0;
  for (int k = i0.z; k <= i1.z; k += 9) {  // a sample of slices through the whole body
    for (int j = i0.y; j <= i1.y; ++j) {
      for (int i = i0.x; i <= i1.x; ++i) {
        const glm::ivec3 c(i, j, k);
        const uint8_t l = phantom_label_at(glm::dvec3(c) * step);
        if (l == gray::ExternalAir) continue;
        bool at_surface = false;
        for (const glm::ivec3& d : n) {
          at_surface = at_surface || phantom_label_at(glm::dvec3(c + d) * step) == gray::ExternalAir;
        }
        if (!at_surface) continue;
        ++surface;
        if (l != gray::SkinDry) {
          ++not_skin;
          UNSCOPED_INFO("not skin at " << c.x * step << ", " << c.y * step << ", " << c.z * step << ": " << int(l));
        }
      }
    }
  }
  CHECK(surface > 10000);
  CHECK(not_skin == 0);
  // Under the skin of the belly: fat, then the muscles of the abdominal wall, then the cavity.
  std::vector<uint8_t> belly;
  for (double x = 140; x > 0; x -= 0.5) {
    const uint8_t l = phantom_label_at({x, 30, 1060});
    if (belly.empty() || belly.back() != l) belly.push_back(l);
  }
  REQUIRE(belly.size() >= 4);
  CHECK(belly[0] == gray::ExternalAir);
  CHECK(belly[1] == gray::SkinDry);
  CHECK(belly[2] == gray::Fat);
  CHECK(belly[3] == gray::Muscle);
}

TEST_CASE("make_phantom rejects bad voxel sizes", "[phantom]") {
  for (double v : {0.0, -1.0, 0.1, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    INFO("voxel " << v);
    PhantomDesc desc;
    desc.voxel_mm = v;
    auto r = make_phantom(desc);
    REQUIRE(!r.ok());
    CHECK(r.error().code == sonovox::ErrorCode::InvalidArgument);
    CHECK(r.error().message.find("voxel_mm") != std::string::npos);
  }
  PhantomDesc desc;
  desc.voxel_mm = 8;
  desc.padding_voxels = -1;
  auto r = make_phantom(desc);
  REQUIRE(!r.ok());
  CHECK(r.error().code == sonovox::ErrorCode::InvalidArgument);
}

TEST_CASE("make_phantom samples phantom_label_at at voxel centres", "[phantom]") {
  PhantomDesc desc;
  desc.voxel_mm = 8.0;
  int progress_calls = 0, last_done = -1, total = 0;
  auto r = make_phantom(desc, [&](int done, int t) {
    ++progress_calls;
    last_done = done;
    total = t;
  });
  REQUIRE(r.ok());
  const sonovox::LabelVolume& vol = r.value();
  CHECK(vol.voxel_mm() == 8.0);
  const glm::dvec3 o = vol.origin_mm();
  CHECK(std::fmod(std::abs(o.x), 8.0) == 0.0);
  CHECK(std::fmod(std::abs(o.y), 8.0) == 0.0);
  CHECK(std::fmod(std::abs(o.z), 8.0) == 0.0);
  CHECK(vol.metadata().source == "sonovox procedural phantom");
  CHECK(vol.metadata().provenance.find("voxel 8 mm") != std::string::npos);
  CHECK(vol.tissues().size() == sonovox::TissueTable::builtin().size());
  CHECK(progress_calls > 0);
  CHECK(last_done == total);

  // Same non-air voxels as phantom_label_at at the same centres; same labels except where the skin was
  // thickened to a voxel.
  const Bounds b = bounds();
  const glm::ivec3 i0(glm::floor(b.lo / 8.0)), i1(glm::ceil(b.hi / 8.0));
  uint64_t direct = 0, mismatched = 0, differing = 0;
  for (int k = i0.z; k <= i1.z; ++k)
    for (int j = i0.y; j <= i1.y; ++j)
      for (int i = i0.x; i <= i1.x; ++i) {
        const glm::dvec3 p = glm::dvec3(i, j, k) * 8.0;
        const uint8_t want = phantom_label_at(p);
        const uint8_t got = vol.label_at(glm::ivec3(glm::round(vol.world_to_index(p))));
        direct += want != gray::ExternalAir;
        mismatched += (want == gray::ExternalAir) != (got == gray::ExternalAir);
        differing += got != want && got != gray::SkinDry;
      }
  CHECK(vol.active_voxels() == direct);
  CHECK(mismatched == 0);
  CHECK(differing == 0);
  const auto hist = vol.label_histogram();
  uint64_t sum = 0;
  for (int l = 1; l < 256; ++l) sum += hist[l];
  CHECK(sum == direct);

  // Deterministic: a second volume is identical.
  auto again = make_phantom(desc);
  REQUIRE(again.ok());
  CHECK(again->label_histogram() == hist);
  CHECK(again->origin_mm() == vol.origin_mm());
  const sonovox::IndexBox box = vol.active_bbox(), box2 = again->active_bbox();
  CHECK(box.min == box2.min);
  CHECK(box.max == box2.max);
  uint64_t differ = 0;
  for (int k = box.min.z; k <= box.max.z; ++k)
    for (int j = box.min.y; j <= box.max.y; ++j)
      for (int i = box.min.x; i <= box.max.x; ++i) differ += vol.label_at({i, j, k}) != again->label_at({i, j, k});
  CHECK(differ == 0);
}

TEST_CASE("make_phantom keeps the skin at least a voxel thick", "[phantom]") {
  PhantomDesc desc;
  desc.voxel_mm = 4.0;
  auto r = make_phantom(desc);
  REQUIRE(r.ok());
  const sonovox::LabelVolume& vol = r.value();
  const sonovox::IndexBox box = vol.active_bbox();
  REQUIRE(!box.empty());
  const glm::ivec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  uint64_t surface = 0, not_skin = 0;
  for (int k = box.min.z; k <= box.max.z; k += 3)
    for (int j = box.min.y; j <= box.max.y; ++j)
      for (int i = box.min.x; i <= box.max.x; ++i) {
        const glm::ivec3 c(i, j, k);
        const uint8_t l = vol.label_at(c);
        if (l == gray::ExternalAir) continue;
        bool at_surface = false;
        for (const glm::ivec3& d : n) at_surface = at_surface || vol.label_at(c + d) == gray::ExternalAir;
        if (!at_surface) continue;
        ++surface;
        not_skin += l != gray::SkinDry;
      }
  CHECK(surface > 1000);
  CHECK(not_skin == 0);
}
