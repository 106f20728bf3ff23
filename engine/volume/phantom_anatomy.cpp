// The procedural phantom's anatomy: an adult male ~1.75 m tall, standing, soles at z = 0, +x anterior,
// +y to the body's left, +z up. Dimensions follow adult anthropometry (shoulder height ~0.82 H, elbow
// ~0.63 H, wrist ~0.49 H, hip joint ~0.52 H, knee ~0.28 H); organ positions follow the usual vertebral
// levels (liver under the right dome, kidneys T12-L3, bifurcation at L4, bladder behind the pubis).
// Arms hang slightly abducted and the legs apart so that skin never touches skin.
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <vector>

#include "phantom_internal.h"
#include "sonovox/volume/phantom_rig.h"

namespace sonovox::phantom_internal {
namespace {

using glm::dvec3;
using glm::dvec4;

constexpr double kPi = 3.14159265358979323846;

// ---- smooth interpolation of tabulated profiles (Catmull-Rom on non-uniform knots) ------------------

template <size_t N, size_t M>
std::array<double, M> interpolate(const std::array<std::array<double, M + 1>, N>& knots, double z) {
  std::array<double, M> out{};
  if (z <= knots[0][0]) {
    for (size_t m = 0; m < M; ++m) out[m] = knots[0][m + 1];
    return out;
  }
  if (z >= knots[N - 1][0]) {
    for (size_t m = 0; m < M; ++m) out[m] = knots[N - 1][m + 1];
    return out;
  }
  size_t i = 0;
  while (z > knots[i + 1][0]) ++i;
  const double z0 = knots[i][0], z1 = knots[i + 1][0], h = z1 - z0;
  const double t = (z - z0) / h, t2 = t * t, t3 = t2 * t;
  const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
  for (size_t m = 0; m < M; ++m) {
    auto slope = [&](size_t k) {
      const size_t a = k > 0 ? k - 1 : k, b = k + 1 < N ? k + 1 : k;
      return (knots[b][m + 1] - knots[a][m + 1]) / (knots[b][0] - knots[a][0]);
    };
    out[m] = h00 * knots[i][m + 1] + h10 * h * slope(i) + h01 * knots[i + 1][m + 1] + h11 * h * slope(i + 1);
  }
  return out;
}

// ---- the trunk: superellipse cross-sections swept along z ----------------------------------------------

// z, centre x, half depth (x), half width (y), superellipse exponent.
constexpr std::array<std::array<double, 5>, 16> kTorsoKnots = {{
    {800, -10, 80, 100, 2.2},    // perineum (hidden between the thighs)
    {835, -12, 95, 135, 2.3},
    {870, -12, 110, 165, 2.5},   // buttocks, hips
    {920, -10, 115, 178, 2.6},   // greater trochanters
    {980, -4, 112, 168, 2.5},
    {1040, 0, 110, 158, 2.4},    // iliac crests
    {1100, 0, 106, 146, 2.3},    // waist
    {1160, 0, 108, 145, 2.3},
    {1220, 0, 114, 150, 2.3},    // lower ribs
    {1290, 0, 120, 151, 2.4},    // chest at the nipples
    {1350, -4, 118, 155, 2.6},   // armpits
    {1400, -10, 105, 164, 2.8},  // shoulder girdle
    {1440, -16, 88, 150, 2.6},
    {1470, -18, 72, 112, 2.3},   // trapezius slope
    {1500, -16, 60, 65, 2.0},    // base of the neck
    {1520, -16, 55, 55, 2.0},
}};
constexpr double kTorsoBottomZ = 815, kTorsoTopZ = 1500;

struct Section {
  double xc, ax, by, n;
};

Section torso_section_spline(double z) {
  const auto v = interpolate<16, 4>(kTorsoKnots, z);
  return {v[0], v[1], v[2], v[3]};
}

// The spline tabulated every millimetre with its z-derivative: evaluating the trunk is on the hot path.
struct SectionTable {
  static constexpr double kZ0 = kTorsoBottomZ - 40, kZ1 = kTorsoTopZ + 40;
  std::vector<Section> value, slope;
  SectionTable() {
    for (double z = kZ0; z <= kZ1 + 1; z += 1.0) value.push_back(torso_section_spline(z));
    for (size_t i = 0; i + 1 < value.size(); ++i) {
      const Section &a = value[i], &b = value[i + 1];
      slope.push_back({b.xc - a.xc, b.ax - a.ax, b.by - a.by, b.n - a.n});
    }
    slope.push_back(slope.back());
  }
};

const SectionTable& section_table() {
  static const SectionTable t;
  return t;
}

// The cross-section at height z and (optionally) its derivative along z.
Section torso_section(double z, Section* dz = nullptr) {
  const SectionTable& t = section_table();
  const double f = std::clamp(z, SectionTable::kZ0, SectionTable::kZ1) - SectionTable::kZ0;
  const size_t i = std::min(size_t(f), t.value.size() - 2);
  const double w = f - double(i);
  const Section &a = t.value[i], &d = t.slope[i];
  if (dz) *dz = d;
  return {a.xc + w * d.xc, a.ax + w * d.ax, a.by + w * d.by, a.n + w * d.n};
}

// First-order distance to the superellipse |x/ax|^n + |y/by|^n = 1 swept along z: (r - 1) / |grad r|,
// with the gradient in 3-D (the section's centre and half-axes change with z; dz holds their slopes).
double superellipse_sd(double dx, double y, const Section& s, const Section& dz) {
  const double au = std::abs(dx) / s.ax, av = std::abs(y) / s.by;
  const double pu = std::pow(au, s.n), pv = std::pow(av, s.n);
  const double sum = pu + pv;
  if (sum < 1e-12) return -std::min(s.ax, s.by);
  const double r = std::pow(sum, 1.0 / s.n);
  // d r / d u = (u / r)^(n-1) sgn(u) = pu r / (u sum)
  const double ru = au > 1e-12 ? pu * r / (au * sum) : 0.0;
  const double rv = av > 1e-12 ? pv * r / (av * sum) : 0.0;
  const double su = dx < 0 ? -1.0 : 1.0, sv = y < 0 ? -1.0 : 1.0;
  const double gx = ru * su / s.ax;
  const double gy = rv * sv / s.by;
  // u = dx / ax with dx = x - xc(z); v = y / by(z).
  const double du_dz = (-dz.xc * s.ax - dx * dz.ax) / (s.ax * s.ax);
  const double dv_dz = -y * dz.by / (s.by * s.by);
  const double gz = ru * su * du_dz + rv * sv * dv_dz;
  return (r - 1.0) / std::sqrt(gx * gx + gy * gy + gz * gz);
}

double smax(double a, double b, double k) { return -smin(-a, -b, k); }

// Cosine of the angle around the trunk's axis: +1 front, -1 back.
double torso_front_cos(const glm::dvec3& p, const Section& s) {
  const double u = (p.x - s.xc) / s.ax, v = p.y / s.by;
  const double r = std::sqrt(u * u + v * v);
  return r > 1e-9 ? u / r : 0.0;
}

// Subcutaneous fat: z, base thickness, extra at the front (abdomen), extra at the back (buttocks).
constexpr std::array<std::array<double, 4>, 10> kTorsoFat = {{
    {800, 14, 0, 8},
    {880, 16, 4, 12},
    {960, 16, 8, 10},
    {1040, 14, 10, 2},
    {1140, 13, 9, 0},
    {1220, 10, 4, 0},
    {1300, 8, 2, 0},
    {1380, 7, 1, 0},
    {1440, 6, 0, 0},
    {1520, 6, 0, 0},
}};

// ---- the spine's course and the vertebrae ---------------------------------------------------------------

// z, x of the vertebral bodies' centres (lumbar lordosis, thoracic kyphosis, cervical lordosis).
constexpr std::array<std::array<double, 2>, 20> kSpineX = {{
    {880, -80},  {940, -68},  {1005, -45}, {1026, -36}, {1061, -26}, {1096, -22}, {1131, -24},
    {1166, -30}, {1199, -38}, {1250, -48}, {1300, -54}, {1350, -56}, {1400, -53}, {1450, -44},
    {1476, -36}, {1496, -24}, {1528, -16}, {1560, -12}, {1592, -9},  {1610, -9},
}};

double spine_x(double z) { return interpolate<20, 1>(kSpineX, z)[0]; }

struct Vertebra {
  double z;      // centre of the body
  double rx;     // body half depth (AP)
  double ry;     // body half width
  double h;      // body half height
  double rc;     // spinal canal radius
  double spine;  // spinous process length
  double drop;   // how far the spinous process points down
  double trans;  // transverse process length
};

std::vector<Vertebra> vertebrae() {
  std::vector<Vertebra> v;
  for (int i = 0; i < 7; ++i) {  // C1..C7
    const double t = i / 6.0;
    v.push_back({1592 - 16.0 * i, 8 + t, 10 + 2 * t, 6, 8, i == 6 ? 20.0 : 12.0, 4, 10});
  }
  for (int i = 0; i < 12; ++i) {  // T1..T12
    const double t = i / 11.0;
    v.push_back({1476 - 25.2 * i, 10 + 6 * t, 12 + 8 * t, 7.5 + 3 * t, 7.5, 22, 16 - 8 * t * t, 20});
  }
  for (int i = 0; i < 5; ++i) {  // L1..L5
    const double t = i / 4.0;
    v.push_back({1166 - 35.0 * i, 17 + 2 * t, 22 + 3 * t, 13, 8.5, 26, 4, 26 - 6 * t});
  }
  return v;
}

double canal_x(const Vertebra& v) { return spine_x(v.z) - (v.rx + v.rc + 2); }

// ---- shape helpers ------------------------------------------------------------------------------------

// A rotation given by where the shape's local x and y axes point in the world (made orthonormal).
glm::dmat3 frame(dvec3 ax, dvec3 ay) {
  ax = glm::normalize(ax);
  ay = glm::normalize(ay - ax * glm::dot(ay, ax));
  return glm::dmat3(ax, ay, glm::cross(ax, ay));  // columns: local axes in world coordinates
}

Shape rotate(Shape s, const glm::dmat3& local_to_world) {
  s.to_local = glm::transpose(local_to_world);
  s.rotated = true;
  return s;
}

Shape cone(dvec3 a, dvec3 b, double r1, double r2) {
  Shape s;
  s.kind = Shape::RoundCone;
  s.a = a, s.b = b, s.r1 = r1, s.r2 = r2;
  return s;
}

Shape ell(dvec3 c, dvec3 r) {
  Shape s;
  s.kind = Shape::Ellipsoid;
  s.a = c, s.size = r;
  return s;
}

Shape ell(dvec3 c, dvec3 r, const glm::dmat3& rot) { return rotate(ell(c, r), rot); }

Shape box(dvec3 c, dvec3 half, double rounding) {
  Shape s;
  s.kind = Shape::Box;
  s.a = c, s.size = half, s.r1 = rounding;
  return s;
}

Shape cyl(dvec3 c, double rx, double ry, double half_height) {
  Shape s;
  s.kind = Shape::EllipticCylinder;
  s.a = c, s.size = dvec3(rx, ry, half_height);
  return s;
}

Shape special(Shape::Kind kind) {
  Shape s;
  s.kind = kind;
  return s;
}

Clip wall(double muscle_mm, double back_mm = 0) { return {Clip::TorsoWall, muscle_mm, dvec3(0.0), back_mm}; }
Clip above_dome(double v) { return {Clip::AboveDome, v}; }
Clip below_dome(double v) { return {Clip::BelowDome, v}; }
Clip in_cranium(double v) { return {Clip::InsideCranium, v}; }
// Keeps dot(n, p) <= v.
Clip half(dvec3 n, double v) { return {Clip::HalfSpace, v, n}; }

using Clips = std::initializer_list<Clip>;
using Path = std::vector<dvec4>;  // points (x, y, z) with a radius in w

class Builder {
 public:
  Anatomy out;

  void begin_part(double join_mm) {
    out.parts.emplace_back();
    out.parts.back().join_mm = join_mm;
  }
  void outline(const Shape& s, double blend_mm, double fat_mm) {
    out.parts.back().shapes.push_back({s, blend_mm, fat_mm, {}});
  }

  Prim& add(const Shape& s, uint8_t label, Clips clips = {}) {
    Prim p;
    p.shape = s;
    p.label = label;
    size_t i = 0;
    for (const Clip& c : clips) p.clips.at(i++) = c;
    out.prims.push_back(p);
    return out.prims.back();
  }
  // The band d_min < d <= d_max of a shape's distance: shells and offsets.
  Prim& band(const Shape& s, uint8_t label, double d_min, double d_max, Clips clips = {}) {
    Prim& p = add(s, label, clips);
    p.d_min = d_min, p.d_max = d_max;
    return p;
  }
  // A tube through points, radius (w + dr) at each, one round cone per segment.
  void tube(const Path& pts, uint8_t label, double dr = 0, Clips clips = {}) {
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      add(cone(dvec3(pts[i]), dvec3(pts[i + 1]), pts[i].w + dr, pts[i + 1].w + dr), label, clips);
    }
  }
  // A hollow organ: a wall of `wall_mm` around its contents.
  void hollow(const Path& pts, uint8_t wall_label, uint8_t content_label, double wall_mm, Clips clips = {}) {
    tube(pts, wall_label, 0, clips);
    tube(pts, content_label, -wall_mm, clips);
  }
  // Long bone: cortical tube with a marrow core.
  void bone_tube(const Path& pts, double cortex_mm) {
    tube(pts, label::BoneCortical);
    tube(pts, label::BoneMarrow, -cortex_mm);
  }
  void bone_ell(dvec3 c, dvec3 r, double cortex_mm) {
    add(ell(c, r), label::BoneCortical);
    if (glm::min(r.x, glm::min(r.y, r.z)) > cortex_mm + 1) add(ell(c, r - cortex_mm), label::BoneMarrow);
  }
  void bone_ell(dvec3 c, dvec3 r, double cortex_mm, const glm::dmat3& rot) {
    add(ell(c, r, rot), label::BoneCortical);
    if (glm::min(r.x, glm::min(r.y, r.z)) > cortex_mm + 1) add(ell(c, r - cortex_mm, rot), label::BoneMarrow);
  }
};

dvec4 pt(double x, double y, double z, double r) { return {x, y, z, r}; }
dvec4 pt(dvec3 p, double r) { return {p, r}; }

// A point at `depth` under the trunk's surface at height z and angle phi (degrees: 0 front, 90 the
// side s (+1 left, -1 right), 180 back), measured along the inward normal of the cross-section.
dvec3 torso_inner_point(double z, double phi_deg, double s, double depth) {
  const Section sec = torso_section(z);
  const double phi = phi_deg * kPi / 180.0;
  const double c = std::cos(phi), sn = std::sin(phi);
  auto spow = [](double v, double e) { return (v < 0 ? -1.0 : 1.0) * std::pow(std::abs(v), e); };
  const double e = 2.0 / sec.n;
  const dvec3 surf(sec.xc + sec.ax * spow(c, e), s * sec.by * spow(sn, e), z);
  // Normal of |u|^n + |v|^n: (|u|^(n-1) sgn u / ax, |v|^(n-1) sgn v / by).
  dvec3 n(spow(spow(c, e), sec.n - 1) / sec.ax, s * spow(spow(sn, e), sec.n - 1) / sec.by, 0);
  n = glm::normalize(n);
  return surf - n * depth;
}

// ---- body outline ---------------------------------------------------------------------------------------

struct ArmJoints {
  dvec3 shoulder, elbow, wrist, tip;
};
ArmJoints arm_joints(double s) {
  return {{-5, s * 188, 1405}, {-12, s * 255, 1110}, {5, s * 286, 852}, {12, s * 302, 672}};
}
struct LegJoints {
  dvec3 hip, knee, ankle;
};
LegJoints leg_joints(double s) { return {{5, s * 90, 915}, {2, s * 100, 495}, {-15, s * 108, 88}}; }

// Local frame of a hand: z along the hand (down), x toward the thumb (anterior), y across the palm.
glm::dmat3 hand_frame(const ArmJoints& j) {
  const dvec3 along = glm::normalize(j.tip - j.wrist);
  return frame(dvec3(1, 0, 0) - along * along.x, glm::cross(along, dvec3(1, 0, 0)));
}

void body_outline(Builder& b) {
  // Core: trunk, buttocks, neck, head.
  b.begin_part(0);
  b.outline(special(Shape::Torso), 0, -1);
  for (double s : {-1.0, 1.0}) b.outline(ell({-52, s * 72, 905}, {62, 78, 85}), 35, 24);  // buttocks
  for (double s : {-1.0, 1.0}) b.outline(ell({-12, s * 150, 1418}, {58, 52, 42}), 30, 7);  // shoulders
  b.outline(cone({-15, 0, 1440}, {-12, 0, 1595}, 60, 52), 35, 6);                          // neck
  b.outline(ell({-8, 0, 1660}, {100, 78, 90}), 25, 3.5);                                   // cranium
  b.outline(ell({30, 0, 1588}, {65, 66, 70}), 25, 5);                                      // face
  for (double s : {-1.0, 1.0}) b.outline(ell({5, s * 35, 1572}, {45, 36, 40}), 15, 5);     // jaw
  b.outline(ell({60, 0, 1540}, {28, 30, 22}), 15, 5);                                      // chin
  b.outline(cone({86, 0, 1648}, {104, 0, 1606}, 7, 11), 10, 2);                            // nose
  for (double s : {-1.0, 1.0}) b.outline(ell({-12, s * 78, 1635}, {14, 7, 27}), 6, 1);     // ears

  for (double s : {-1.0, 1.0}) {  // arms
    const ArmJoints j = arm_joints(s);
    b.begin_part(8);
    b.outline(ell(j.shoulder + dvec3(0, s * 6, 8), {50, 46, 60}), 0, 7);  // deltoid
    b.outline(cone(j.shoulder + dvec3(0, 0, -15), j.elbow, 45, 37), 30, 8);
    const dvec3 mid = j.elbow + 0.33 * (j.wrist - j.elbow);
    b.outline(cone(j.elbow, mid, 37, 39), 6, 5);  // chained cones join smoothly: small blends
    b.outline(cone(mid, j.wrist, 39, 26), 6, 5);
    const glm::dmat3 hf = hand_frame(j);
    const dvec3 along = hf[2], ant = hf[0];
    b.outline(rotate(box(j.wrist + along * 55.0, {40, 14, 55}, 10), hf), 12, 3);  // palm
    const double fx[4] = {25, 9, -9, -26};                                       // index .. little
    const double fl[4] = {75, 82, 76, 62};
    for (int f = 0; f < 4; ++f) {
      b.outline(cone(j.wrist + along * 100.0 + ant * fx[f], j.wrist + along * (100.0 + fl[f]) + ant * (fx[f] * 1.1), 9,
                     7),
                8, 2);
    }
    b.outline(cone(j.wrist + along * 22.0 + ant * 30.0, j.wrist + along * 80.0 + ant * 50.0, 11, 8), 10, 2);  // thumb
  }

  for (double s : {-1.0, 1.0}) {  // legs
    const LegJoints j = leg_joints(s);
    b.begin_part(25);
    b.outline(cone({-5, s * 96, 870}, j.knee + dvec3(0, 0, -10), 82, 51), 0, 11);  // thigh
    b.outline(cone(j.knee + dvec3(0, 0, -10), {-8, s * 103, 370}, 51, 53), 6, 7);  // calf
    b.outline(cone({-8, s * 103, 370}, {-14, s * 106, 160}, 53, 33), 6, 7);
    b.outline(cone({-14, s * 106, 160}, j.ankle, 33, 31), 6, 5);
    b.outline(ell({-30, s * 108, 38}, {36, 33, 38}), 25, 8);  // heel
    b.outline(rotate(box({55, s * 112, 28}, {96, 44, 32}, 18), frame({1, 0, -0.14}, {0, 1, 0})), 25, 4);
    b.outline(box({168, s * 116, 14}, {42, 45, 14}, 11), 15, 3);  // toes
  }
}

// ---- trunk: cavities, lungs, diaphragm -----------------------------------------------------------------

// The diaphragm's two cupolas: the right one higher (over the liver).
const Shape& dome_right() {
  static const Shape s = ell({-5, -45, 1150}, {105, 90, 120});
  return s;
}
const Shape& dome_left() {
  static const Shape s = ell({-5, 50, 1135}, {105, 88, 120});
  return s;
}
// The skull's outer surface, ~6 mm under the scalp of the cranium outline.
const Shape& skull() {
  static const Shape s = ell({-8, 0, 1662}, {93, 72, 84});
  return s;
}

void trunk_cavities(Builder& b) {
  // Abdominal cavity, filled with visceral fat; organs override it.
  b.add(ell({5, 0, 1120}, {135, 170, 178}), label::Fat,
        {wall(14, 10), below_dome(0), half({-1, 0, 0}, 62), half({0, 0, -1}, -1030)});
  b.add(ell({10, 0, 960}, {95, 88, 90}), label::Fat, {wall(14, 10), half({-1, 0, 0}, 70)});
  // Mediastinum (fat around the heart and the great vessels), then the lungs.
  b.add(ell({15, 0, 1335}, {105, 42, 125}), label::Fat, {wall(18, 18), above_dome(3)});
  b.add(ell({-8, -84, 1320}, {130, 74, 165}), label::LungInflated, {wall(19, 18), above_dome(5)});
  b.add(ell({-10, 84, 1318}, {126, 72, 160}), label::LungInflated, {wall(19, 18), above_dome(5)});
  // Paraspinal muscles (erector spinae) keep the lungs and the cavity off the spine's back.
  Path para;
  for (double z = 990; z <= 1490; z += 50) para.push_back(pt(spine_x(z) - 40, 0, z, 42));
  b.tube(para, label::Muscle);
  for (double s : {-1.0, 1.0}) {  // psoas
    b.tube({pt(spine_x(1166) + 2, s * 30, 1170, 12), pt(spine_x(1061) + 5, s * 45, 1060, 24),
            pt(10, s * 68, 960, 22), pt(20, s * 82, 900, 18), pt(10, s * 95, 860, 14)},
           label::Muscle);
  }
  b.band(special(Shape::Dome), label::Diaphragm, 0, 5, {wall(8, 10), half({0, 0, -1}, -kDomeBaseZ)});
}

// ---- abdominal and pelvic organs -----------------------------------------------------------------------

// A deterministic meander of the small intestine through the lower abdomen, from the duodenojejunal
// flexure to the caecum.
Path small_intestine_path() {
  Path p;
  p.push_back(pt(0, 30, 1098, 12));
  const double layers[4] = {1074, 1046, 1018, 990};
  const double cols[2] = {42, 14};
  int run = 0;
  for (int l = 0; l < 4; ++l) {
    for (int c = 0; c < (l == 3 ? 1 : 2); ++c, ++run) {
      const bool to_right = run % 2 == 0;  // runs alternate towards -y and +y
      for (int k = 0; k <= 8; ++k) {
        const double y = to_right ? 68 - 17.0 * k : -68 + 17.0 * k;
        const double x = cols[c] + 5 * std::sin(0.21 * y + 1.3 * run);
        const double z = layers[l] + 4 * std::sin(0.17 * y + 0.7 * run);
        p.push_back(pt(x, y, z, 12));
      }
    }
  }
  p.push_back(pt(18, -84, 994, 12));  // terminal ileum into the caecum
  return p;
}

void abdominal_organs(Builder& b) {
  const Clips cavity = {wall(14, 10), below_dome(0)};
  // Liver: right lobe under the right cupola, left lobe across the midline over the stomach.
  b.add(ell({8, -60, 1195}, {80, 96, 76}), label::Liver, cavity);
  b.add(ell({42, 5, 1212}, {38, 56, 34}), label::Liver, cavity);
  b.add(ell({-28, -72, 1176}, {6, 22, 14}), label::PeritonealCavity, cavity);  // Morison's pouch
  b.add(ell({48, -52, 1138}, {17, 15, 32}, frame({std::cos(0.5), 0, std::sin(0.5)}, {0, 1, 0})),
        label::GallBladder, {wall(14)});
  // Spleen: along the 10th rib, left posterolateral.
  b.add(ell({-48, 96, 1198}, {60, 25, 50}, frame({0.8, 0.45, -0.4}, {-0.5, 1, 0})), label::Spleen,
        {wall(12, 10), below_dome(0)});
  // Stomach: fundus under the left cupola, body, antrum, pylorus.
  const Path stomach = {pt(0, 62, 1212, 36), pt(22, 72, 1172, 34), pt(44, 56, 1136, 30), pt(54, 22, 1120, 22),
                        pt(46, -6, 1128, 14)};
  b.tube(stomach, label::Stomach, 0, cavity);
  b.tube(stomach, label::StomachInternal, -5, {wall(19, 10), below_dome(-5)});
  b.tube({pt(15, -30, 1110, 15), pt(24, -2, 1124, 12), pt(-2, 38, 1140, 11), pt(-15, 86, 1166, 9)},
         label::Pancreas, 0, {wall(14, 10)});
  b.hollow({pt(46, -6, 1128, 13), pt(36, -42, 1122, 14), pt(22, -50, 1088, 14), pt(10, -28, 1068, 13),
            pt(4, 8, 1076, 13), pt(0, 28, 1098, 12)},
           label::Duodenum, label::DuodenumInternal, 3, {wall(14, 10)});
  b.hollow(small_intestine_path(), label::SmallIntestine, label::SmallIntestineInternal, 3, {wall(14, 10)});
  // Colon: caecum, ascending, hepatic flexure, transverse, splenic flexure, descending, sigmoid, rectum.
  b.hollow({pt(18, -92, 1000, 28), pt(8, -96, 1060, 24), pt(4, -96, 1118, 23), pt(22, -90, 1140, 22),
            pt(52, -48, 1118, 22), pt(58, 0, 1096, 22), pt(54, 48, 1118, 22), pt(14, 98, 1168, 21),
            pt(-8, 102, 1120, 21), pt(-8, 100, 1050, 21), pt(2, 94, 995, 21), pt(28, 70, 972, 19),
            pt(36, 34, 962, 18), pt(18, 6, 968, 18), pt(-18, -2, 966, 18), pt(-36, 0, 945, 20),
            pt(-38, 0, 905, 19), pt(-30, 0, 862, 11)},
           label::Colon, label::ColonInternal, 4, {wall(12, 10), below_dome(0)});

  for (double s : {-1.0, 1.0}) {  // kidneys, in their perirenal fat, with the adrenal glands on top
    const double kz = s > 0 ? 1145 : 1130;
    const dvec3 c(-40, s * 72, kz);
    const glm::dmat3 rot = frame({-0.5, s * 1.0, 0.1}, {0.0, s * 0.25, 1.0});  // x: lateral, y: long axis
    b.add(ell(c, {28, 55, 20}, rot), label::Fat).d_max = 9;
    b.add(ell(c, {28, 55, 20}, rot), label::Kidney);
    b.add(ell(c + rot * dvec3(-12, 0, 0), {8, 26, 10}, rot), label::Fat);  // renal sinus
    b.add(ell({-36, s * 54, kz + 60}, {7, 12, 16}), label::Gland);         // adrenal
  }
  // Pelvis: bladder behind the pubis, prostate under it, seminal ducts, urethra; fluid in the pouch.
  b.add(ell({40, 0, 926}, {32, 40, 30}), label::Bladder, {wall(12)});
  b.add(ell({28, 0, 886}, {16, 20, 14}), label::Prostate);
  b.tube({pt(32, 0, 900, 3), pt(30, 0, 870, 3), pt(40, 0, 835, 3)}, label::Urethra);
  for (double s : {-1.0, 1.0}) {
    b.tube({pt(72, s * 62, 930, 2.5), pt(55, s * 45, 950, 2.5), pt(15, s * 30, 925, 2.5), pt(20, s * 12, 898, 2.5)},
           label::DuctusDeferens);
  }
  b.add(ell({-8, 0, 950}, {7, 22, 7}), label::PeritonealCavity);  // rectovesical pouch
  for (double s : {-1.0, 1.0}) {  // lymph nodes: para-aortic and inguinal
    b.add(ell({12, s * 30, 1080}, {6, 8, 10}), label::Lymph);
    b.add(ell({52, s * 86, 880}, {6, 10, 7}), label::Lymph);
  }
}

// ---- heart, thymus, oesophagus, airways ----------------------------------------------------------------

void thoracic_organs(Builder& b) {
  // Heart: long axis from the base (right, back, up) to the apex (left, front, down).
  const dvec3 c(36, 22, 1300);
  const dvec3 u = glm::normalize(dvec3(1, 1, -0.9));             // base -> apex
  const dvec3 w = glm::normalize(glm::cross(u, dvec3(0, 0, 1)));  // towards the right ventricle
  const glm::dmat3 rot = frame(w, glm::cross(u, w));              // local x = w, y, z = u
  auto at = [&](double ow, double ov, double ou) { return c + rot * dvec3(ow, ov, ou); };
  const Clips thorax = {above_dome(5), wall(24, 18)};
  b.add(ell(c, {45, 40, 58}, rot), label::HeartMuscle, thorax);
  b.add(ell(at(-12, -4, 12), {17, 18, 34}, rot), label::VentricleAtrium, thorax);  // left ventricle
  b.add(ell(at(20, 2, 6), {11, 24, 32}, rot), label::VentricleAtrium, thorax);     // right ventricle
  b.add(ell(at(-14, 6, -36), {18, 20, 16}, rot), label::VentricleAtrium, thorax);  // left atrium
  b.add(ell(at(16, -6, -34), {16, 20, 18}, rot), label::VentricleAtrium, thorax);  // right atrium
  b.add(ell(at(0, 0, -17), {36, 32, 2.5}, rot), label::HeartDCT, thorax);          // valve plane
  b.add(ell({62, 0, 1392}, {11, 22, 30}), label::Thymus, {wall(18)});

  auto ex = [](double z) {  // in front of the vertebral bodies
    const auto v = vertebrae();
    double rx = 14;
    for (const Vertebra& vt : v) if (std::abs(vt.z - z) < 14) rx = vt.rx;
    return spine_x(z) + rx + 10;
  };
  b.tube({pt(8, 0, 1528, 7), pt(-6, 2, 1470, 8), pt(-20, 2, 1420, 8), pt(ex(1350), -2, 1350, 8),
          pt(ex(1290), 4, 1290, 8), pt(-5, 20, 1240, 8), pt(4, 42, 1214, 9)},
         label::Esophagus);

  // Airways: larynx, trachea, main and lobar bronchi; cartilage walls around air.
  b.add(cyl({24, 0, 1548}, 15, 18, 14), label::Cartilage);
  std::vector<Path> airways = {
      {pt(22, 0, 1540, 10), pt(20, 0, 1490, 10), pt(8, 0, 1440, 10), pt(-6, 0, 1400, 10), pt(-14, 0, 1376, 10)},
      {pt(-14, 0, 1376, 8), pt(-16, -32, 1356, 8), pt(-20, -55, 1338, 7)},
      {pt(-20, -55, 1338, 5.5), pt(-14, -78, 1368, 4.5), pt(-10, -95, 1395, 3.5)},
      {pt(-20, -55, 1338, 5.5), pt(8, -72, 1308, 4.5), pt(30, -90, 1290, 3.5)},
      {pt(-20, -55, 1338, 6), pt(-34, -80, 1290, 5), pt(-45, -95, 1240, 3.5)},
      {pt(-14, 0, 1376, 8), pt(-20, 34, 1360, 7.5), pt(-26, 58, 1342, 7)},
      {pt(-26, 58, 1342, 5), pt(-12, 78, 1366, 4.5), pt(-6, 92, 1395, 3.5)},
      {pt(-26, 58, 1342, 6), pt(-38, 80, 1290, 5), pt(-48, 92, 1240, 3.5)},
  };
  for (const Path& a : airways) b.tube(a, label::Trachea);
  for (const Path& a : airways) b.tube(a, label::InternalAir, -2.3);
}

// ---- vessels ------------------------------------------------------------------------------------------

void vessels(Builder& b) {
  auto front = [](double z, double gap) {  // x just in front of the vertebral bodies
    double rx = 14;
    for (const Vertebra& v : vertebrae()) if (std::abs(v.z - z) < 18) rx = v.rx;
    return spine_x(z) + rx + gap;
  };
  // Pulmonary trunk and arteries (under the aortic arch).
  b.tube({pt(48, 18, 1330, 12), pt(34, 22, 1364, 12)}, label::BloodVessel);
  b.tube({pt(34, 22, 1364, 9.5), pt(5, -10, 1370, 9), pt(-12, -45, 1350, 8)}, label::BloodVessel);
  b.tube({pt(34, 22, 1364, 9.5), pt(-8, 48, 1360, 8.5)}, label::BloodVessel);
  // Aorta: root, ascending, arch, descending thoracic and abdominal, to the bifurcation at L4.
  b.tube({pt(24, 8, 1318, 13), pt(28, 0, 1362, 15), pt(16, -2, 1398, 14), pt(-4, 6, 1410, 13),
          pt(-24, 16, 1398, 12), pt(front(1360, 9), 22, 1360, 12), pt(front(1300, 9), 22, 1300, 12),
          pt(front(1240, 9), 18, 1240, 11.5), pt(front(1200, 9), 14, 1200, 11), pt(front(1150, 9), 10, 1150, 10.5),
          pt(front(1100, 9), 8, 1100, 10), pt(front(1064, 9), 6, 1064, 9.5)},
         label::Aorta);
  const double bif_x = front(1064, 9);
  // Vena cava: inferior from the iliac confluence up behind the liver into the right atrium; superior.
  b.tube({pt(front(1040, 6), -18, 1040, 10), pt(front(1100, 6), -28, 1100, 11), pt(front(1160, 6), -30, 1160, 12),
          pt(-22, -28, 1215, 13), pt(-8, -22, 1262, 13), pt(4, -18, 1282, 12)},
         label::BloodVessel);
  b.tube({pt(10, -30, 1430, 10), pt(8, -26, 1350, 11), pt(5, -20, 1292, 11)}, label::BloodVessel);
  // Liver: hepatic veins into the cava, portal vein from the splenic and mesenteric veins.
  b.tube({pt(20, -95, 1190, 4), pt(-14, -34, 1238, 7)}, label::BloodVessel);
  b.tube({pt(35, -45, 1200, 4), pt(-14, -34, 1238, 7)}, label::BloodVessel);
  b.tube({pt(40, 15, 1210, 4), pt(-10, -28, 1240, 7)}, label::BloodVessel);
  b.tube({pt(20, -4, 1122, 7), pt(14, -34, 1160, 7.5), pt(18, -70, 1172, 5.5)}, label::BloodVessel);
  b.tube({pt(14, -34, 1160, 6), pt(30, -10, 1185, 4.5)}, label::BloodVessel);
  b.tube({pt(-20, 86, 1170, 4), pt(-6, 40, 1142, 4.5), pt(20, -4, 1122, 6)}, label::BloodVessel);
  b.tube({pt(20, -4, 1122, 5), pt(36, -6, 1060, 4)}, label::BloodVessel);
  // Aortic branches: coeliac (splenic, hepatic), superior mesenteric, renal.
  b.tube({pt(front(1175, 9) + 6, 8, 1175, 4), pt(18, 10, 1170, 3.5), pt(0, 45, 1162, 3), pt(-25, 85, 1180, 3)},
         label::BloodVessel);
  b.tube({pt(18, 10, 1170, 3.5), pt(15, -30, 1170, 3), pt(10, -55, 1175, 2.5)}, label::BloodVessel);
  b.tube({pt(front(1150, 9) + 8, 6, 1150, 4), pt(30, 4, 1120, 3.5), pt(40, 0, 1060, 3)}, label::BloodVessel);
  for (double s : {-1.0, 1.0}) {
    const double kz = s > 0 ? 1145 : 1130;
    b.tube({pt(front(1140, 9), 10, 1140, 3.5), pt(-28, s * 52, kz, 3.2)}, label::BloodVessel);
    if (s > 0) {
      b.tube({pt(-28, 50, kz, 4.5), pt(12, 5, 1140, 4.5), pt(front(1138, 6), -28, 1138, 5)}, label::BloodVessel);
    } else {
      b.tube({pt(-28, -50, kz, 4.5), pt(front(1138, 6), -28, 1138, 5)}, label::BloodVessel);
    }
    // Iliac arteries and veins, to the groin.
    b.tube({pt(bif_x, 6, 1064, 8), pt(0, s * 45, 1000, 6.5), pt(22, s * 68, 945, 5.5), pt(42, s * 80, 895, 5)},
           label::BloodVessel);
    b.tube({pt(front(1040, 6), -18, 1040, 8), pt(-2, s * 46, 990, 7), pt(18, s * 64, 940, 6.5),
            pt(40, s * 72, 893, 6)},
           label::BloodVessel);
    // Neck and arms: jugular veins into the brachiocephalic veins, carotid and subclavian arteries.
    b.tube({pt(-2, s * 38, 1590, 6), pt(8, s * 42, 1500, 7), pt(18, s * 55, 1445, 7), pt(18, s * 62, 1438, 7)},
           label::BloodVessel);
    b.tube({pt(18, s * 62, 1438, 6), pt(8, s * 120, 1428, 5.5), pt(0, s * 165, 1380, 5)}, label::BloodVessel);
    b.tube({pt(8, s * 26, 1520, 4), pt(2, s * 30, 1590, 3.5)}, label::BloodVessel);
  }
  b.tube({pt(18, -62, 1438, 7), pt(10, -30, 1430, 9)}, label::BloodVessel);
  b.tube({pt(18, 62, 1438, 7), pt(25, 10, 1420, 6.5), pt(10, -30, 1430, 8)}, label::BloodVessel);
  b.tube({pt(16, -2, 1398, 6), pt(14, -16, 1420, 6), pt(12, -24, 1440, 4.5), pt(8, -26, 1520, 4)},
         label::BloodVessel);
  b.tube({pt(-4, 6, 1410, 5), pt(2, 20, 1440, 4.5), pt(8, 26, 1520, 4)}, label::BloodVessel);
  b.tube({pt(14, -16, 1420, 5), pt(5, -90, 1430, 4.5), pt(0, -160, 1390, 4.5)}, label::BloodVessel);
  b.tube({pt(-18, 14, 1404, 5), pt(0, 90, 1432, 4.5), pt(0, 160, 1390, 4.5)}, label::BloodVessel);
}

// ---- skeleton of the trunk ----------------------------------------------------------------------------

void spine(Builder& b) {
  const std::vector<Vertebra> v = vertebrae();
  for (size_t i = 0; i + 1 < v.size(); ++i) {  // intervertebral discs (C2 downwards)
    const Vertebra &a = v[i], &c = v[i + 1];
    if (i == 0) continue;  // no disc between atlas and axis
    const double top = a.z - a.h, bottom = c.z + c.h, zm = 0.5 * (top + bottom);
    b.add(cyl({spine_x(zm), 0, zm}, 0.5 * (a.rx + c.rx), 0.5 * (a.ry + c.ry), 0.5 * (top - bottom) + 0.8),
          label::Cartilage);
  }
  {  // L5-S1 disc
    const Vertebra& l5 = v.back();
    const double zm = l5.z - l5.h - 5;
    b.add(cyl({spine_x(zm), 0, zm}, l5.rx, l5.ry, 5.5), label::Cartilage);
  }
  for (const Vertebra& vt : v) {
    const double x = spine_x(vt.z), cx = canal_x(vt);
    Shape body = cyl({x, 0, vt.z}, vt.rx, vt.ry, vt.h);
    b.add(body, label::BoneCortical);
    b.add(cyl({x, 0, vt.z}, vt.rx - 2.5, vt.ry - 2.5, vt.h - 2), label::BoneMarrow);
    b.add(cyl({cx, 0, vt.z}, vt.rc + 5, vt.rc + 6, vt.h * 0.85), label::BoneCortical);  // arch (canal carved)
    b.add(cone({cx - vt.rc - 3, 0, vt.z}, {cx - vt.rc - 3 - vt.spine, 0, vt.z - vt.drop}, 4.5, 3.5),
          label::BoneCortical);
    for (double s : {-1.0, 1.0}) {
      b.add(cone({cx + 2, s * (vt.rc + 3), vt.z}, {cx - 6, s * (vt.rc + 3 + vt.trans), vt.z + 2}, 4, 3.5),
            label::BoneCortical);
    }
  }
  // Sacrum and coccyx: wide at S1, narrowing and curving backwards.
  for (int i = 0; i < 4; ++i) {
    const double z = 998 - 30.0 * i;
    const double slope = (spine_x(z + 10) - spine_x(z - 10)) / 20.0;
    const glm::dmat3 rot = frame({1, 0, -slope}, {0, 1, 0});
    b.bone_ell({spine_x(z) - 4, 0, z}, {14, 50 - 11.0 * i, 18}, 2.5, rot);
  }
  b.add(cone({spine_x(890), 0, 892}, {spine_x(880) + 4, 0, 872}, 7, 4), label::BoneCortical);
}

// The rib cage: 12 pairs of ribs curving from the spine around the chest, costal cartilages, sternum,
// clavicles and shoulder blades.
void rib_cage(Builder& b) {
  const std::vector<Vertebra> v = vertebrae();
  constexpr double kDrop[12] = {45, 58, 68, 76, 82, 86, 90, 92, 92, 88, 60, 40};
  constexpr double kEnd[12] = {42, 38, 35, 34, 35, 38, 42, 52, 60, 68, 98, 122};
  constexpr double kSternal[7] = {1428, 1405, 1378, 1352, 1328, 1304, 1282};
  auto rib_depth = [](double z, double phi) {
    const dvec3 surf = torso_inner_point(z, phi, 1, 0);
    const double back = std::clamp((phi - 120.0) / 60.0, 0.0, 1.0);
    return kSkinMm + torso_fat_mm(surf) + 13 + 18 * back;
  };
  auto sternum_x = [](double z) {
    const dvec3 surf = torso_inner_point(z, 0, 1, 0);
    return surf.x - (kSkinMm + torso_fat_mm(surf) + 9);
  };
  for (double s : {-1.0, 1.0}) {
    std::vector<Path> cartilage_paths;
    for (int i = 0; i < 12; ++i) {
      const Vertebra& vt = v[7 + i];
      const double r = (i == 0 || i >= 10) ? 4.5 : 5.5;
      Path rib;
      rib.push_back(pt(spine_x(vt.z) - 2, s * (vt.ry + 2), vt.z + 3, r - 0.5));
      rib.push_back(pt(canal_x(vt) + 3, s * (vt.rc + 3 + vt.trans * 0.75), vt.z + 1, r));
      const double phi0 = 155, phi1 = kEnd[i];
      const int steps = std::max(2, int((phi0 - phi1) / 12.0));
      for (int k = 0; k <= steps; ++k) {
        const double t = double(k) / steps;
        const double phi = phi0 + (phi1 - phi0) * t;
        const double z = vt.z + 1 - kDrop[i] * t;
        rib.push_back(pt(torso_inner_point(z, phi, s, rib_depth(z, phi)), r));
      }
      b.bone_tube(rib, 2.0);
      const dvec3 end(rib.back());
      if (i < 7) {  // true ribs: cartilage to the sternum
        const double zs = kSternal[i];
        const double zmid = 0.5 * (end.z + zs);
        const dvec3 mid = torso_inner_point(zmid, phi1 * 0.45, s, rib_depth(zmid, phi1 * 0.45));
        cartilage_paths.push_back({pt(end, r - 0.5), pt(mid, r - 1), pt(sternum_x(zs) - 2, s * 16, zs, r - 1.5)});
      } else if (i < 10) {  // false ribs: cartilage up to the one above (the costal margin)
        const dvec3 target(cartilage_paths.back()[1]);
        cartilage_paths.push_back({pt(end, r - 0.5), pt(0.5 * (end + target), r - 1), pt(target, r - 1.5)});
      }
    }
    for (const Path& c : cartilage_paths) b.tube(c, label::Cartilage);
  }
  // Sternum: manubrium, body, xiphoid; boxes following the chest's front.
  constexpr double kSternumZ[7] = {1445, 1405, 1370, 1335, 1300, 1275, 1255};
  constexpr double kSternumW[6] = {25, 17, 16, 16, 15, 8};
  for (int i = 0; i < 6; ++i) {
    const double z0 = kSternumZ[i], z1 = kSternumZ[i + 1], zm = 0.5 * (z0 + z1);
    const double slope = (sternum_x(z0) - sternum_x(z1)) / (z0 - z1);
    const glm::dmat3 rot = frame({1, 0, -slope}, {0, 1, 0});
    const dvec3 c(sternum_x(zm), 0, zm);
    b.add(rotate(box(c, {6, kSternumW[i], 0.5 * (z0 - z1) + 1.5}, 3), rot), label::BoneCortical);
    b.add(rotate(box(c, {3.5, kSternumW[i] - 2.5, 0.5 * (z0 - z1) + 1.5}, 1), rot), label::BoneMarrow);
  }
  for (double s : {-1.0, 1.0}) {
    // Clavicle: S-shaped, from the manubrium to the acromion.
    b.bone_tube({pt(sternum_x(1442) - 4, s * 26, 1444, 7), pt(52, s * 60, 1447, 7), pt(34, s * 105, 1450, 6.5),
                 pt(8, s * 145, 1448, 6.5), pt(-14, s * 170, 1443, 7)},
                2.0);
    // Scapula: a thin plate on the back of the ribs, its spine running up to the acromion.
    const dvec3 centre = torso_inner_point(1362, 140, s, kSkinMm + 7 + 16);
    const dvec3 outward = glm::normalize(centre - torso_inner_point(1362, 140, s, kSkinMm + 7 + 26));
    const glm::dmat3 rot = frame(outward, glm::cross(dvec3(0, 0, 1), outward));
    b.add(ell(centre, {4.5, 52, 74}, rot), label::BoneCortical);
    b.add(ell(centre, {2, 48, 70}, rot), label::BoneMarrow);
    b.bone_tube({pt(torso_inner_point(1405, 150, s, kSkinMm + 7 + 9), 6), pt(torso_inner_point(1430, 120, s, kSkinMm + 6 + 10), 6.5),
                 pt(-40, s * 166, 1446, 7), pt(-16, s * 174, 1447, 8)},
                2.0);
    b.bone_ell({-8, s * 166, 1402}, {12, 6, 16}, 2.0);  // glenoid
  }
}

void pelvis(Builder& b) {
  for (double s : {-1.0, 1.0}) {
    // Iliac wing: part of an ellipsoidal shell, flaring up and out to the crest; marrow between tables.
    const Shape wing = ell({-5, s * 35, 1115}, {75, 95, 185});
    const Clips keep = {half({0, 0, 1}, 1062), half({0, 0, -1}, -935), half({0, -s, 0}, -42),
                        half({1, -0.5 * s, 0}, -1), half({-1, 0, 0}, 72)};
    b.band(wing, label::BoneCortical, -8, 0, keep);
    b.band(wing, label::BoneMarrow, -6, -2, keep);
    // Acetabulum: a cup around the femoral head.
    const LegJoints j = leg_joints(s);
    b.band(ell(j.hip, {29, 29, 29}), label::BoneCortical, -5, 0, {half({0, s, 0}, 96), half({0, 0, -1}, -895)});
    // Pubic rami, ischium.
    b.bone_tube({pt(20, s * 78, 912, 10), pt(62, s * 20, 892, 9), pt(70, s * 5, 888, 9)}, 2.5);
    b.bone_tube({pt(70, s * 5, 878, 8), pt(45, s * 30, 860, 8), pt(-20, s * 55, 855, 10)}, 2.5);
    b.bone_tube({pt(-20, s * 55, 855, 11), pt(-12, s * 78, 900, 13)}, 3.0);
  }
  b.add(ell({72, 0, 884}, {8, 5, 14}), label::Cartilage);  // pubic symphysis
}

// Spinal canal: CSF around the cord (cord to L1, cauda equina in CSF below).
void spinal_canal(Builder& b) {
  const std::vector<Vertebra> v = vertebrae();
  Path canal, cord;
  canal.push_back(pt(canal_x(v[0]) - 2, 0, 1605, 8));
  cord.push_back(pt(canal_x(v[0]) - 2, 0, 1605, 5.5));
  for (const Vertebra& vt : v) {
    canal.push_back(pt(canal_x(vt), 0, vt.z, vt.rc));
    if (vt.z > 1150) cord.push_back(pt(canal_x(vt), 0, vt.z, vt.z > 1450 ? 5.5 : 4.5));
  }
  canal.push_back(pt(spine_x(990) - 16, 0, 990, 6));
  b.tube(canal, label::CerebroSpinalFluid);
  b.tube(cord, label::SpinalCord);
}

// ---- limbs --------------------------------------------------------------------------------------------

void arm(Builder& b, double s) {
  const ArmJoints j = arm_joints(s);
  const dvec3 med(0, -s, 0);  // towards the body
  b.bone_ell(j.shoulder, {23, 23, 23}, 2.5);
  b.bone_tube({pt(j.shoulder + dvec3(0, s * 4, -22), 12), pt(j.elbow + dvec3(0, 0, 30), 11)}, 3.0);
  b.bone_ell(j.elbow + dvec3(0, 0, 10), {16, 28, 13}, 2.5);
  b.bone_tube({pt(j.elbow + dvec3(-12, 0, 8), 10), pt(j.elbow + dvec3(-10, 0, -20), 8), pt(j.wrist + dvec3(-9, 0, 8), 6.5)},
              2.5);  // ulna
  b.bone_tube({pt(j.elbow + dvec3(8, 0, -8), 8), pt(j.wrist + dvec3(10, 0, 8), 8.5), pt(j.wrist + dvec3(10, 0, 0), 11)},
              2.5);  // radius
  const glm::dmat3 hf = hand_frame(j);
  const dvec3 along = hf[2], ant = hf[0];
  b.bone_ell(j.wrist + along * 15.0, {22, 10, 10}, 2.0);  // carpus
  const double fx[4] = {25, 9, -9, -26};
  const double fl[4] = {75, 82, 76, 62};
  for (int f = 0; f < 4; ++f) {
    b.bone_tube({pt(j.wrist + along * 28.0 + ant * (fx[f] * 0.8), 4.5), pt(j.wrist + along * 100.0 + ant * fx[f], 4.5),
                 pt(j.wrist + along * (95.0 + fl[f]) + ant * (fx[f] * 1.1), 3.5)},
                1.5);
  }
  b.bone_tube({pt(j.wrist + along * 20.0 + ant * 22.0, 4.5), pt(j.wrist + along * 76.0 + ant * 47.0, 4)}, 1.5);
  // Brachial, radial and ulnar arteries; basilic and cephalic veins; median nerve.
  const dvec3 sh = j.shoulder, el = j.elbow, wr = j.wrist;
  b.tube({pt(0, s * 165, 1380, 4.5), pt(sh + dvec3(12, 0, -80) + med * 26.0, 4), pt(el + dvec3(14, 0, 30) + med * 18.0, 3.5),
          pt(wr + dvec3(14, 0, 10) + med * 4.0, 2.5)},
         label::BloodVessel);
  b.tube({pt(el + dvec3(14, 0, 30) + med * 18.0, 3), pt(wr + dvec3(-8, 0, 10) + med * 8.0, 2.5)}, label::BloodVessel);
  b.tube({pt(0, s * 162, 1375, 5), pt(sh + dvec3(4, 0, -90) + med * 30.0, 4.5), pt(el + dvec3(6, 0, 20) + med * 22.0, 4)},
         label::BloodVessel);
  b.tube({pt(sh + dvec3(30, 0, -40) - med * 20.0, 3), pt(el + dvec3(25, 0, 0) - med * 20.0, 3),
          pt(wr + dvec3(15, 0, 20) - med * 14.0, 2.5)},
         label::BloodVessel);
  b.tube({pt(sh + dvec3(6, 0, -80) + med * 30.0, 2.5), pt(el + dvec3(10, 0, 25) + med * 14.0, 2.5),
          pt(wr + dvec3(12, 0, 5) + med * 6.0, 2)},
         label::Nerve);
}

void leg(Builder& b, double s) {
  const LegJoints j = leg_joints(s);
  // Femur: head, neck, greater trochanter, shaft, condyles; patella.
  b.bone_ell(j.hip, {24, 24, 24}, 2.5);
  b.bone_tube({pt(j.hip, 15), pt(-4, s * 120, 893, 16)}, 3.0);
  b.bone_ell({-6, s * 126, 898}, {20, 16, 26}, 3.0);
  b.bone_tube({pt(-2, s * 118, 880, 14), pt(2, s * 104, 560, 13.5)}, 5.0);
  b.bone_ell({-2, s * 100, 516}, {28, 40, 26}, 3.0);
  b.bone_ell({36, s * 100, 512}, {9, 21, 23}, 2.5);
  // Knee: menisci around the articular cartilage.
  b.add(cyl({0, s * 100, 486}, 30, 40, 3.5), label::Meniscus);
  b.add(cyl({0, s * 100, 486}, 22, 31, 4), label::Cartilage);
  // Tibia and fibula with the malleoli.
  b.bone_ell({0, s * 100, 466}, {28, 38, 15}, 3.0);
  b.bone_tube({pt(6, s * 101, 455, 15), pt(-6, s * 100, 120, 11)}, 4.0);
  b.bone_ell({-10, s * 102, 100}, {20, 24, 17}, 2.5);
  b.bone_ell({-10, s * 83, 82}, {9, 7, 13}, 2.0);
  b.bone_ell({-18, s * 126, 455}, {10, 10, 12}, 2.0);
  b.bone_tube({pt(-18, s * 126, 450, 7), pt(-24, s * 128, 95, 6.5)}, 2.5);
  b.bone_ell({-24, s * 128, 78}, {9, 8, 16}, 2.0);
  // Foot: talus, calcaneus, midfoot, metatarsals and toes; plantar fascia.
  b.bone_ell({-12, s * 108, 60}, {24, 17, 14}, 2.5);
  b.bone_ell({-36, s * 108, 32}, {32, 18, 18}, 2.5);
  b.bone_ell({28, s * 108, 46}, {18, 26, 12}, 2.0);
  for (int m = 0; m < 5; ++m) {
    const double off = -26 + 12.5 * m;  // big toe medial
    const double r = m == 0 ? 7 : 5.5;
    b.bone_tube({pt(45, s * (108 + off), 36, r), pt(128, s * (112 + off * 1.2), 16, r - 1)}, 1.8);
    b.bone_tube({pt(131, s * (112 + off * 1.2), 15, r - 1.5), pt(186 - 7.0 * m, s * (113 + off * 1.25), 10, r - 2.5)}, 1.2);
  }
  b.add(ell({40, s * 110, 8}, {70, 22, 2.5}), label::Fascia);
  // Tendons: patellar, quadriceps, Achilles; iliotibial band.
  b.tube({pt(36, s * 100, 490, 5), pt(22, s * 100, 445, 5.5)}, label::Tendon);
  b.tube({pt(36, s * 100, 535, 5), pt(30, s * 100, 580, 7)}, label::Tendon);
  b.tube({pt(-34, s * 107, 210, 6), pt(-44, s * 107, 100, 5.5), pt(-52, s * 108, 46, 6)}, label::Tendon);
  b.tube({pt(0, s * 161, 860, 3), pt(2, s * 142, 520, 3)}, label::ITBand);
  // Femoral, popliteal, tibial arteries and veins; great saphenous vein; sciatic and femoral nerves.
  b.tube({pt(42, s * 80, 895, 5), pt(36, s * 84, 780, 4.5), pt(14, s * 80, 620, 4.2), pt(-22, s * 96, 540, 4),
          pt(-26, s * 100, 470, 3.8), pt(-22, s * 92, 300, 3), pt(-20, s * 88, 110, 2.5)},
         label::BloodVessel);
  b.tube({pt(-20, s * 100, 440, 3), pt(14, s * 110, 350, 2.5), pt(15, s * 106, 120, 2)}, label::BloodVessel);
  b.tube({pt(40, s * 72, 893, 6), pt(34, s * 76, 780, 5.5), pt(10, s * 74, 620, 5), pt(-30, s * 92, 540, 5),
          pt(-32, s * 98, 470, 4.5), pt(-28, s * 90, 300, 3.5), pt(-25, s * 86, 110, 3)},
         label::BloodVessel);
  b.tube({pt(40, s * 45, 860, 3), pt(5, s * 38, 700, 2.5), pt(-10, s * 58, 500, 2.5), pt(0, s * 70, 300, 2.2),
          pt(20, s * 86, 100, 2)},
         label::BloodVessel);
  b.tube({pt(-45, s * 92, 880, 5.5), pt(-40, s * 96, 700, 5), pt(-34, s * 100, 545, 4.5), pt(-30, s * 98, 440, 3),
          pt(-24, s * 94, 150, 2.5)},
         label::Nerve);
  b.tube({pt(44, s * 90, 890, 3), pt(35, s * 92, 800, 2.5)}, label::Nerve);
}

// ---- head and neck ------------------------------------------------------------------------------------

void head(Builder& b) {
  // The skull's base: a plane rising towards the face; brain above it, skull down to 20 mm below it.
  const dvec3 base_n = glm::normalize(dvec3(0.35, 0, -1));
  auto above_base = [&](double z0) { return half(base_n, glm::dot(base_n, dvec3(-10, 0, z0))); };
  const Shape cranium = special(Shape::Cranium);
  b.band(cranium, label::BoneCortical, -7, 0, {above_base(1585)});
  b.band(cranium, label::BoneMarrow, -5, -2, {above_base(1585)});
  b.add(ell({-8, 0, 1601}, {80, 62, 5}, frame({1, 0, 0.35}, {0, 1, 0})), label::BoneCortical);
  b.band(cranium, label::Dura, -8, -7, {above_base(1604)});
  b.band(cranium, label::CerebroSpinalFluid, -10, -8, {above_base(1604)});
  // Cortex: the folded grey matter, as a band thick enough to hold its volume (~0.6 L); deep grey nuclei.
  b.band(cranium, label::BrainGreyMatter, -17, -10, {above_base(1605)});
  b.band(cranium, label::BrainWhiteMatter, -kInf, -17, {above_base(1610)});
  for (double s : {-1.0, 1.0}) {
    b.add(ell({-10, s * 12, 1664}, {18, 10, 12}), label::BrainGreyMatter);  // thalamus
    b.add(ell({12, s * 22, 1672}, {22, 9, 16}), label::BrainGreyMatter);   // basal ganglia
    b.add(ell({-2, s * 14, 1682}, {34, 6, 10}), label::CerebroSpinalFluid);  // lateral ventricle
  }
  b.add(ell({-58, 0, 1614}, {34, 50, 22}), label::Cerebellum, {in_cranium(10)});
  b.tube({pt(-12, 0, 1662, 11), pt(-18, 0, 1642, 12)}, label::Midbrain);
  b.tube({pt(-18, 0, 1642, 14), pt(-24, 0, 1618, 13)}, label::Pons);
  b.tube({pt(-24, 0, 1618, 10), pt(-28, 0, 1598, 8)}, label::Medulla);

  // Face: maxilla around the nasal cavity and sinuses, airway down to the larynx, mandible, teeth, tongue.
  b.band(ell({55, 0, 1600}, {33, 44, 28}), label::BoneCortical, -3, 0);
  b.add(ell({70, 0, 1612}, {24, 9, 20}), label::InternalAir);
  for (double s : {-1.0, 1.0}) b.add(ell({58, s * 26, 1606}, {14, 12, 13}), label::InternalAir);
  b.tube({pt(60, 0, 1610, 7), pt(18, 0, 1612, 9), pt(12, 0, 1578, 9), pt(18, 0, 1556, 7), pt(22, 0, 1540, 7.5)},
         label::InternalAir);
  b.add(ell({42, 0, 1559}, {34, 24, 11}), label::Tongue);
  for (double s : {-1.0, 1.0}) {
    b.bone_tube({pt(-16, s * 52, 1612, 7), pt(-14, s * 50, 1565, 8), pt(-6, s * 46, 1544, 8), pt(30, s * 40, 1532, 8),
                 pt(56, s * 22, 1530, 8), pt(68, 0, 1532, 8)},
                2.5);
    for (double z : {1566.0, 1553.0}) {
      b.tube({pt(78, 0, z, 4.5), pt(72, s * 20, z, 5), pt(50, s * 30, z, 5.5), pt(26, s * 33, z, 5.5)}, label::Tooth);
    }
    b.add(ell({-5, s * 55, 1590}, {15, 10, 22}), label::Gland);   // parotid
    b.add(ell({24, s * 18, 1505}, {10, 8, 22}), label::Gland);    // thyroid lobe
    // Eye in its orbital fat: sclera, vitreous, lens, cornea.
    b.add(ell({58, s * 32, 1643}, {20, 17, 17}), label::Fat);
    b.add(ell({62, s * 32, 1645}, {12, 12, 12}), label::EyeSclera);
    b.add(ell({62, s * 32, 1645}, {11, 11, 11}), label::VitreousHumor);
    b.add(ell({70, s * 32, 1645}, {2.5, 4.5, 4.5}), label::Lens);
    b.add(ell({73.5, s * 32, 1645}, {1.5, 5.5, 5.5}), label::Cornea);
  }
  b.add(ell({32, 0, 1498}, {5, 12, 6}), label::Gland);  // thyroid isthmus
}

}  // namespace

// ---- reference shapes -----------------------------------------------------------------------------------

double torso_sdf(const glm::dvec3& p) {
  Section dz;
  const Section s = torso_section(std::clamp(p.z, kTorsoBottomZ - 10, kTorsoTopZ + 10), &dz);
  const double dx = p.x - s.xc;
  // Far from the trunk a box bound is enough (callers only need the sign and values near the skin).
  const double bound = std::max(std::abs(dx) - s.ax, std::abs(p.y) - s.by);
  if (p.z < kTorsoBottomZ - 10 || p.z > kTorsoTopZ + 10) dz = Section{0, 0, 0, 0};
  double d = bound > 40 ? bound : superellipse_sd(dx, p.y, s, dz);
  d = smax(d, kTorsoBottomZ - p.z, 20);
  d = smax(d, p.z - kTorsoTopZ, 20);
  return d;
}

Aabb torso_bounds() {
  // Sampled: the interpolated sections may overshoot the knots a little.
  Aabb b;
  for (double z = kTorsoBottomZ; z <= kTorsoTopZ; z += 1.0) {
    const Section s = torso_section(z);
    b.extend({{s.xc - s.ax, -s.by, kTorsoBottomZ}, {s.xc + s.ax, s.by, kTorsoTopZ}});
  }
  return b.inflated(2);
}

double torso_fat_mm(const glm::dvec3& p) {
  // Tabulated every 2 mm (the spline is smooth at that scale).
  static const std::vector<std::array<double, 3>> table = [] {
    std::vector<std::array<double, 3>> t;
    for (double z = SectionTable::kZ0; z <= SectionTable::kZ1 + 2; z += 2.0) t.push_back(interpolate<10, 3>(kTorsoFat, z));
    return t;
  }();
  const double f = (std::clamp(p.z, SectionTable::kZ0, SectionTable::kZ1) - SectionTable::kZ0) / 2.0;
  const size_t i = std::min(size_t(f), table.size() - 2);
  const double w = f - double(i);
  double fat[3];
  for (int k = 0; k < 3; ++k) fat[k] = table[i][k] + w * (table[i + 1][k] - table[i][k]);
  const double c = torso_front_cos(p, torso_section(p.z));
  return fat[0] + fat[1] * std::max(0.0, c) * std::max(0.0, c) + fat[2] * std::max(0.0, -c);
}

double torso_wall_depth(const glm::dvec3& p, double muscle_mm, double back_mm) {
  double depth = kSkinMm + torso_fat_mm(p) + muscle_mm;
  if (back_mm > 0) {
    const double c = torso_front_cos(p, torso_section(p.z));
    depth += back_mm * std::clamp((-c - 0.5) / 0.5, 0.0, 1.0);
  }
  return depth;
}

double dome_sdf(const glm::dvec3& p) { return std::min(shape_sdf(dome_right(), p), shape_sdf(dome_left(), p)); }

Aabb dome_bounds() {
  Aabb b = dome_right().bounds();
  b.extend(dome_left().bounds());
  return b;
}

double cranium_sdf(const glm::dvec3& p) { return shape_sdf(skull(), p); }

Aabb cranium_bounds() { return skull().bounds(); }

Anatomy build_anatomy() {
  Builder b;
  body_outline(b);
  trunk_cavities(b);
  abdominal_organs(b);
  thoracic_organs(b);
  vessels(b);
  spine(b);
  rib_cage(b);
  pelvis(b);
  spinal_canal(b);
  for (double s : {-1.0, 1.0}) {
    arm(b, s);
    leg(b, s);
  }
  head(b);
  return std::move(b.out);
}

}  // namespace sonovox::phantom_internal

// ---- joint centres for the phantom's rig (sonovox/volume/phantom_rig.h) ---------------------------------

namespace sonovox {

std::vector<PhantomJoint> phantom_joints() {
  using glm::dvec3;
  using namespace phantom_internal;
  const std::vector<Vertebra> v = vertebrae();  // C1..C7, T1..T12, L1..L5
  // A point on the spine between two vertebral bodies (the disc), at the bodies' centre line.
  auto disc = [&](size_t upper, size_t lower) {
    const double z = 0.5 * (v[upper].z - v[upper].h + v[lower].z + v[lower].h);
    return dvec3(spine_x(z), 0, z);
  };
  const size_t C1 = 0, C7 = 6, T1 = 7, T12 = 18, L1 = 19, L2 = 20, L3 = 21, L5 = 23;
  std::vector<PhantomJoint> out;
  const LegJoints lj = leg_joints(1.0);
  const double s1_z = v[L5].z - v[L5].h - 12;  // the sacrum's top, one disc below L5
  out.push_back({"pelvis", dvec3(0.5 * (lj.hip.x + spine_x(s1_z)), 0, 0.5 * (lj.hip.z + s1_z))});
  out.push_back({"spine_lower", dvec3(spine_x(v[L5].z - v[L5].h - 6), 0, v[L5].z - v[L5].h - 6)});
  out.push_back({"spine_upper", disc(L2, L3)});
  out.push_back({"chest", disc(T12, L1)});
  out.push_back({"neck", disc(C7, T1)});
  // Atlanto-occipital joint: above the atlas, on the spine's line.
  const double ao_z = v[C1].z + v[C1].h + 4;
  out.push_back({"head", dvec3(spine_x(ao_z), 0, ao_z)});
  const Aabb skull = cranium_bounds();
  out.push_back({"head_end", dvec3(0.5 * (skull.lo.x + skull.hi.x), 0, skull.hi.z)});
  for (double s : {1.0, -1.0}) {
    const std::string sfx = s > 0 ? ".L" : ".R";
    const ArmJoints a = arm_joints(s);
    const LegJoints l = leg_joints(s);
    // Sternoclavicular joint: the clavicle's medial end (rib_cage() builds it from the same point).
    const dvec3 surf = torso_inner_point(1442, 0, 1, 0);
    const double sternum_x = surf.x - (kSkinMm + torso_fat_mm(surf) + 9);
    out.push_back({"clavicle" + sfx, dvec3(sternum_x - 4, s * 26, 1444)});
    out.push_back({"upper_arm" + sfx, a.shoulder});
    out.push_back({"forearm" + sfx, a.elbow});
    out.push_back({"hand" + sfx, a.wrist});
    out.push_back({"hand_end" + sfx, a.tip});
    out.push_back({"thigh" + sfx, l.hip});
    out.push_back({"shin" + sfx, l.knee});
    out.push_back({"foot" + sfx, l.ankle});
    out.push_back({"foot_end" + sfx, dvec3(172, s * 113, 12)});  // the toes' tips (leg(): 186 - 7 m, z 10)
  }
  return out;
}

}  // namespace sonovox
