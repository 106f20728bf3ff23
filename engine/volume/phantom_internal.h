#pragma once
// Private pieces of the procedural phantom (phantom.cpp evaluates, phantom_anatomy.cpp builds the body).
//
// The body is two things:
//  - an outline: a signed distance to the skin, the smooth union of body parts (torso sweep, neck, head,
//    arms, legs). Its bands give the layers: skin (outermost kSkinMm), then subcutaneous fat (a thickness
//    per part), then muscle, the default inside.
//  - a priority-ordered list of anatomical primitives (organs, bones, vessels...), each a solid or a shell
//    of an analytic shape, optionally clipped (inside the torso wall, above the diaphragm...). The last one
//    that contains a point wins; skin always wins over all of them.
// Everything is analytic and deterministic: the label of a point depends on the point only.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

namespace sonovox::phantom_internal {

// AustinMan gray values used by the phantom (assets/tissues.tsv).
namespace label {
constexpr uint8_t ExternalAir = 0, InternalAir = 2, Colon = 4, ColonInternal = 6, Pons = 9, Medulla = 10,
                  Midbrain = 11, BrainGreyMatter = 12, Urethra = 15, Bladder = 16, Aorta = 20, Duodenum = 24,
                  DuodenumInternal = 25, VentricleAtrium = 27, BloodVessel = 28, BrainWhiteMatter = 32,
                  GallBladder = 44, Cerebellum = 52, HeartMuscle = 61, HeartDCT = 62, Cornea = 72,
                  Prostate = 76, CerebroSpinalFluid = 80, BoneCortical = 84, Kidney = 88, BoneMarrow = 92,
                  EyeSclera = 96, DuctusDeferens = 99, Liver = 108, PeritonealCavity = 110, Meniscus = 111,
                  Cartilage = 112, Lens = 116, Dura = 124, LungInflated = 128, Fat = 136, Esophagus = 144,
                  Pancreas = 148, Gland = 152, Tongue = 156, Thymus = 160, SmallIntestine = 164,
                  SmallIntestineInternal = 165, Lymph = 168, Tooth = 172, Muscle = 180, Diaphragm = 181,
                  SpinalCord = 184, Spleen = 188, Nerve = 192, VitreousHumor = 196, Stomach = 200,
                  StomachInternal = 201, SkinDry = 204, Fascia = 214, ITBand = 215, Trachea = 216, Tendon = 220;
}  // namespace label

// Nominal skin thickness (epidermis + dermis, ~2 mm); 2.4 so that a 2 mm lattice always samples it.
constexpr double kSkinMm = 2.4;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Aabb {
  glm::dvec3 lo{kInf}, hi{-kInf};
  bool contains(const glm::dvec3& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
  void extend(const Aabb& o) { lo = glm::min(lo, o.lo); hi = glm::max(hi, o.hi); }
  Aabb inflated(double m) const { return {lo - m, hi + m}; }
};

// An analytic solid with a signed distance (negative inside, mm). Approximate distances are first-order
// accurate near the surface, which is where the layers are decided.
struct Shape {
  enum Kind : uint8_t { RoundCone, Ellipsoid, Box, EllipticCylinder, Torso, Dome, Cranium };
  Kind kind = Ellipsoid;
  glm::dvec3 a{0.0}, b{0.0};   // RoundCone: ends. Others: centre in a.
  double r1 = 0, r2 = 0;       // RoundCone: radii at a and b. Box: corner rounding in r1.
  glm::dvec3 size{1.0};        // Ellipsoid: radii. Box: half extents. EllipticCylinder: (rx, ry, half height).
  glm::dmat3 to_local{1.0};    // world -> shape frame rotation (about a)
  bool rotated = false;

  Aabb bounds() const;
};

double shape_sdf(const Shape& s, const glm::dvec3& p);

// Shapes the anatomy is defined against (phantom_anatomy.cpp).
double torso_sdf(const glm::dvec3& p);      // the trunk's outer surface (before smoothing with limbs)
double torso_fat_mm(const glm::dvec3& p);   // subcutaneous fat of the trunk at p
double dome_sdf(const glm::dvec3& p);       // the diaphragm's lower surface: union of two cupolas
double cranium_sdf(const glm::dvec3& p);    // the skull's outer surface
// Depth under the trunk's surface of the inner face of its wall: skin + fat + `muscle_mm`, plus up to
// `back_mm` more at the back (the paraspinal muscles).
double torso_wall_depth(const glm::dvec3& p, double muscle_mm, double back_mm);
constexpr double kDomeBaseZ = 1165;         // the diaphragm's domes are only above this height
Aabb torso_bounds();
Aabb dome_bounds();
Aabb cranium_bounds();

// A condition a point must also meet to belong to a primitive.
struct Clip {
  enum Kind : uint8_t {
    None,
    TorsoWall,     // deeper than torso_wall_depth(p, value, back) under the trunk's surface
    AboveDome,     // above the diaphragm: dome_sdf > value and z > kDomeBaseZ
    BelowDome,     // below the diaphragm: dome_sdf < value or z <= kDomeBaseZ
    InsideCranium, // cranium_sdf < -value
    HalfSpace,     // dot(normal, p) <= value
  };
  Kind kind = None;
  double value = 0;
  glm::dvec3 normal{0.0};
  double back = 0;  // TorsoWall: extra depth at the back
};

// One anatomical piece: the points whose distance to `shape` lies in (d_min, d_max] and that meet every clip.
struct Prim {
  Shape shape;
  uint8_t label = 0;
  double d_min = -kInf, d_max = 0;
  std::array<Clip, 5> clips{};
  Aabb box;  // where it can claim points (shape bounds grown by d_max)
};

// A shape of the body outline, blended into the part so far with radius `blend_mm`.
struct BodyShape {
  Shape shape;
  double blend_mm = 0;
  double fat_mm = 0;  // subcutaneous fat under this shape; < 0: the trunk's torso_fat_mm()
  Aabb box;           // shape bounds grown by the blend radius
};

// A body part: shapes blended together, then blended into the body with radius `join_mm`.
struct BodyPart {
  std::vector<BodyShape> shapes;
  double join_mm = 0;
  Aabb box;
};

struct Anatomy {
  std::vector<BodyPart> parts;  // parts[0] is the core (trunk, neck, head)
  std::vector<Prim> prims;      // in priority order: later wins
};

// Builds the phantom's anatomy (deterministic; called once).
Anatomy build_anatomy();

// The label at p with a given skin thickness (phantom_label_at uses kSkinMm; make_phantom thickens the
// skin to at least one voxel).
uint8_t label_at(const glm::dvec3& p, double skin_mm);

// Signed distance to the body's skin surface (negative inside).
double body_sdf(const glm::dvec3& p);

// Polynomial smooth minimum (iq): equals min(a, b) when |a - b| >= k.
inline double smin(double a, double b, double k) {
  const double diff = std::abs(a - b);
  if (!(diff < k)) return std::min(a, b);  // also when k <= 0 or either is infinite
  const double h = (k - diff) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

}  // namespace sonovox::phantom_internal
