// The built-in procedural phantom: evaluation and the public API. The body itself is described in
// phantom_anatomy.cpp; see phantom_internal.h for the model.
#include "sonovox/volume/phantom.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "phantom_internal.h"

namespace sonovox {
namespace phantom_internal {
namespace {

double sgn(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }

// Exact distance to a cone with spherical caps of radii r1 at a and r2 at b (Quilez, "distance functions").
double sd_round_cone(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, double r1, double r2) {
  const glm::dvec3 ba = b - a;
  const double l2 = glm::dot(ba, ba);
  const double rr = r1 - r2;
  const double a2 = l2 - rr * rr;
  if (a2 <= 1e-9) {  // one cap swallows the other
    return r1 >= r2 ? glm::length(p - a) - r1 : glm::length(p - b) - r2;
  }
  const double il2 = 1.0 / l2;
  const glm::dvec3 pa = p - a;
  const double y = glm::dot(pa, ba);
  const double z = y - l2;
  const glm::dvec3 xv = pa * l2 - ba * y;
  const double x2 = glm::dot(xv, xv);
  const double y2 = y * y * l2;
  const double z2 = z * z * l2;
  const double k = sgn(rr) * rr * rr * x2;
  if (sgn(z) * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - r2;
  if (sgn(y) * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - r1;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - r1;
}

// Ellipsoid, first-order distance (Quilez's k0*(k0-1)/k1 bound), in the shape's frame.
double sd_ellipsoid(const glm::dvec3& q, const glm::dvec3& r) {
  const double k0 = glm::length(q / r);
  const double k1 = glm::length(q / (r * r));
  if (k1 < 1e-12) return -std::min(r.x, std::min(r.y, r.z));
  double d = k0 * (k0 - 1.0) / k1;
  if (k0 < 1.0) {
    // Inside, the estimate can exceed the true depth of thin ellipsoids; the way out along the thinnest
    // axis bounds the depth.
    const int m = r.x <= r.y && r.x <= r.z ? 0 : (r.y <= r.z ? 1 : 2);
    double rest = 1.0;
    for (int i = 0; i < 3; ++i) {
      if (i != m) rest -= (q[i] / r[i]) * (q[i] / r[i]);
    }
    d = std::max(d, std::abs(q[m]) - r[m] * std::sqrt(std::max(rest, 0.0)));
  }
  return d;
}

double sd_ellipse(double x, double y, double rx, double ry) {
  const double k0 = std::sqrt((x / rx) * (x / rx) + (y / ry) * (y / ry));
  const double k1 = std::sqrt((x / (rx * rx)) * (x / (rx * rx)) + (y / (ry * ry)) * (y / (ry * ry)));
  if (k1 < 1e-12) return -std::min(rx, ry);
  return k0 * (k0 - 1.0) / k1;
}

double sd_box(const glm::dvec3& q, const glm::dvec3& half, double rounding) {
  const glm::dvec3 d = glm::abs(q) - (half - rounding);
  return glm::length(glm::max(d, 0.0)) + std::min(std::max(d.x, std::max(d.y, d.z)), 0.0) - rounding;
}

double sd_elliptic_cylinder(const glm::dvec3& q, const glm::dvec3& size) {
  const double d2 = sd_ellipse(q.x, q.y, size.x, size.y);
  const double dz = std::abs(q.z) - size.z;
  return std::sqrt(std::max(d2, 0.0) * std::max(d2, 0.0) + std::max(dz, 0.0) * std::max(dz, 0.0)) +
         std::min(std::max(d2, dz), 0.0);
}

}  // namespace

Aabb Shape::bounds() const {
  switch (kind) {
    case RoundCone:
      return {glm::min(a - r1, b - r2), glm::max(a + r1, b + r2)};
    case Torso:
      return torso_bounds();
    case Dome:
      return dome_bounds();
    case Cranium:
      return cranium_bounds();
    case Ellipsoid:
    case Box:
    case EllipticCylinder: {
      glm::dvec3 ext = size;
      if (rotated) {
        // World direction of local axis j is row j of to_local.
        ext = glm::dvec3(0.0);
        for (int j = 0; j < 3; ++j) {
          const glm::dvec3 axis(to_local[0][j], to_local[1][j], to_local[2][j]);
          ext += glm::abs(axis) * size[j];
        }
      }
      return {a - ext, a + ext};
    }
  }
  return {};
}

double shape_sdf(const Shape& s, const glm::dvec3& p) {
  switch (s.kind) {
    case Shape::RoundCone:
      return sd_round_cone(p, s.a, s.b, s.r1, s.r2);
    case Shape::Torso:
      return torso_sdf(p);
    case Shape::Dome:
      return dome_sdf(p);
    case Shape::Cranium:
      return cranium_sdf(p);
    default:
      break;
  }
  const glm::dvec3 q = s.rotated ? s.to_local * (p - s.a) : p - s.a;
  switch (s.kind) {
    case Shape::Ellipsoid:
      return sd_ellipsoid(q, s.size);
    case Shape::Box:
      return sd_box(q, s.size, s.r1);
    case Shape::EllipticCylinder:
      return sd_elliptic_cylinder(q, s.size);
    default:
      return kInf;
  }
}

namespace {

// The anatomy plus a uniform grid over the body's bounds listing, per cell, the primitives whose box meets
// the cell, highest priority first: a point only looks at the few primitives near it.
struct Scene {
  Anatomy anatomy;
  Aabb bounds;  // every non-air point lies inside
  glm::dvec3 grid_lo{0.0};
  double cell_mm = 16.0;
  glm::ivec3 dims{0};
  std::vector<uint32_t> cell_start;  // dims.x*dims.y*dims.z + 1 offsets into cell_items
  std::vector<uint16_t> cell_items;
};

Scene build_scene() {
  Scene s;
  s.anatomy = build_anatomy();
  SVX_CHECK(s.anatomy.prims.size() < 65536, "too many phantom primitives: ", s.anatomy.prims.size());
  for (BodyPart& part : s.anatomy.parts) {
    // A shape's distance matters wherever it is within the largest blend radius of its part (its own,
    // a later shape's, or the part's join): skipping it farther away leaves the distance unchanged.
    double reach = part.join_mm;
    for (const BodyShape& bs : part.shapes) reach = std::max(reach, bs.blend_mm);
    part.box = Aabb{};
    for (BodyShape& bs : part.shapes) {
      const Aabb b = bs.shape.bounds();
      // A smooth union reaches at most k/4 beyond the union of its shapes.
      s.bounds.extend(b.inflated(reach * 0.25 + 0.5));
      bs.box = b.inflated(reach + 0.5);
      part.box.extend(bs.box);
    }
  }
  s.bounds.lo.z = std::max(s.bounds.lo.z, 0.0);  // the floor: soles at z = 0
  for (Prim& prim : s.anatomy.prims) {
    prim.box = prim.shape.bounds().inflated(std::max(prim.d_max, 0.0) + 0.5);
  }

  s.grid_lo = s.bounds.lo;
  const glm::dvec3 extent = s.bounds.hi - s.bounds.lo;
  s.dims = glm::max(glm::ivec3(glm::ceil(extent / s.cell_mm)), glm::ivec3(1));
  const size_t ncells = size_t(s.dims.x) * s.dims.y * s.dims.z;
  std::vector<std::vector<uint16_t>> lists(ncells);
  const auto& prims = s.anatomy.prims;
  for (size_t n = prims.size(); n-- > 0;) {  // highest priority first
    const Aabb& b = prims[n].box;
    const glm::ivec3 c0 = glm::clamp(glm::ivec3(glm::floor((b.lo - s.grid_lo) / s.cell_mm)), glm::ivec3(0),
                                     s.dims - 1);
    const glm::ivec3 c1 = glm::clamp(glm::ivec3(glm::floor((b.hi - s.grid_lo) / s.cell_mm)), glm::ivec3(0),
                                     s.dims - 1);
    for (int z = c0.z; z <= c1.z; ++z)
      for (int y = c0.y; y <= c1.y; ++y)
        for (int x = c0.x; x <= c1.x; ++x)
          lists[(size_t(z) * s.dims.y + y) * s.dims.x + x].push_back(static_cast<uint16_t>(n));
  }
  s.cell_start.resize(ncells + 1);
  size_t total = 0;
  for (size_t c = 0; c < ncells; ++c) {
    s.cell_start[c] = static_cast<uint32_t>(total);
    total += lists[c].size();
  }
  s.cell_start[ncells] = static_cast<uint32_t>(total);
  s.cell_items.reserve(total);
  for (const auto& l : lists) s.cell_items.insert(s.cell_items.end(), l.begin(), l.end());
  return s;
}

const Scene& scene() {
  static const Scene s = build_scene();
  return s;
}

// Per-point cache of the reference shapes that clips ask about.
struct Ctx {
  glm::dvec3 p;
  double torso = std::numeric_limits<double>::quiet_NaN();
  double torso_fat = std::numeric_limits<double>::quiet_NaN();
  double dome = std::numeric_limits<double>::quiet_NaN();
  double cranium = std::numeric_limits<double>::quiet_NaN();

  double torso_d() { return std::isnan(torso) ? (torso = torso_sdf(p)) : torso; }
  double torso_fat_d() { return std::isnan(torso_fat) ? (torso_fat = torso_fat_mm(p)) : torso_fat; }
  double dome_d() { return std::isnan(dome) ? (dome = dome_sdf(p)) : dome; }
  double cranium_d() { return std::isnan(cranium) ? (cranium = cranium_sdf(p)) : cranium; }
};

double sdf_cached(const Shape& s, Ctx& ctx) {
  switch (s.kind) {
    case Shape::Torso: return ctx.torso_d();
    case Shape::Dome: return ctx.dome_d();
    case Shape::Cranium: return ctx.cranium_d();
    default: return shape_sdf(s, ctx.p);
  }
}

bool clip_ok(const Clip& c, Ctx& ctx) {
  switch (c.kind) {
    case Clip::None: return true;
    case Clip::TorsoWall: return ctx.torso_d() < -torso_wall_depth(ctx.p, c.value, c.back);
    case Clip::AboveDome: return ctx.p.z > kDomeBaseZ && ctx.dome_d() > c.value;
    case Clip::BelowDome: return ctx.p.z <= kDomeBaseZ || ctx.dome_d() < c.value;
    case Clip::InsideCranium: return ctx.cranium_d() < -c.value;
    case Clip::HalfSpace: return glm::dot(c.normal, ctx.p) <= c.value;
  }
  return true;
}

struct BodyEval {
  double d = kInf;   // signed distance to the skin surface
  double fat = 0;    // subcutaneous fat thickness here
};

BodyEval eval_body(const Scene& s, Ctx& ctx) {
  const glm::dvec3& p = ctx.p;
  BodyEval out;
  double d1 = kInf, d2 = kInf, f1 = 0, f2 = 0;  // the two nearest shapes, for the fat thickness
  for (const BodyPart& part : s.anatomy.parts) {
    if (!part.box.contains(p)) continue;
    double dp = kInf;
    for (const BodyShape& bs : part.shapes) {
      if (!bs.box.contains(p)) continue;
      const double ds = sdf_cached(bs.shape, ctx);
      dp = smin(dp, ds, bs.blend_mm);
      const double f = bs.fat_mm >= 0 ? bs.fat_mm : -1.0;
      if (ds < d1) {
        d2 = d1, f2 = f1;
        d1 = ds, f1 = f;
      } else if (ds < d2) {
        d2 = ds, f2 = f;
      }
    }
    out.d = smin(out.d, dp, part.join_mm);
  }
  out.d = std::max(out.d, -p.z);  // the floor
  if (out.d < 0) {
    if (f1 < 0) f1 = ctx.torso_fat_d();
    if (f2 < 0 && d2 < kInf) f2 = ctx.torso_fat_d();
    // Blend the fat thickness of the two nearest shapes where they are about as near.
    const double w = d2 < kInf ? 0.5 * std::max(0.0, 1.0 - (d2 - d1) / 15.0) : 0.0;
    out.fat = f1 + (f2 - f1) * w;
  }
  return out;
}

}  // namespace

double body_sdf(const glm::dvec3& p) {
  const Scene& s = scene();
  if (!s.bounds.contains(p)) {
    // Outside the bounds: a positive lower bound is all callers need.
    const glm::dvec3 out = glm::max(s.bounds.lo - p, p - s.bounds.hi);
    return std::max(std::max(out.x, out.y), std::max(out.z, 1e-3));
  }
  Ctx ctx{p};
  return eval_body(s, ctx).d;
}

uint8_t label_at(const glm::dvec3& p, double skin_mm) {
  const Scene& s = scene();
  if (!s.bounds.contains(p)) return label::ExternalAir;
  Ctx ctx{p};
  const BodyEval body = eval_body(s, ctx);
  if (!(body.d < 0)) return label::ExternalAir;
  if (body.d > -skin_mm) return label::SkinDry;

  const glm::ivec3 c =
      glm::clamp(glm::ivec3(glm::floor((p - s.grid_lo) / s.cell_mm)), glm::ivec3(0), s.dims - 1);
  const size_t cell = (size_t(c.z) * s.dims.y + c.y) * s.dims.x + c.x;
  const auto& prims = s.anatomy.prims;
  for (uint32_t i = s.cell_start[cell], e = s.cell_start[cell + 1]; i < e; ++i) {
    const Prim& prim = prims[s.cell_items[i]];
    if (!prim.box.contains(p)) continue;
    const double d = sdf_cached(prim.shape, ctx);
    if (d > prim.d_max || d <= prim.d_min) continue;
    bool ok = true;
    for (const Clip& clip : prim.clips) {
      if (clip.kind == Clip::None) break;
      if (!clip_ok(clip, ctx)) {
        ok = false;
        break;
      }
    }
    if (ok) return prim.label;
  }
  // The fat layer keeps its inner boundary when the skin is thickened for coarse voxels.
  if (body.d > -(kSkinMm + body.fat)) return label::Fat;
  return label::Muscle;
}

}  // namespace phantom_internal

namespace {
constexpr int kPhantomModelVersion = 1;
}

uint8_t phantom_label_at(const glm::dvec3& p_mm) {
  return phantom_internal::label_at(p_mm, phantom_internal::kSkinMm);
}

void phantom_bounds_mm(glm::dvec3& min_mm, glm::dvec3& max_mm) {
  const auto& b = phantom_internal::scene().bounds;
  min_mm = b.lo;
  max_mm = b.hi;
}

Result<LabelVolume> make_phantom(const PhantomDesc& desc, const ProgressFn& progress) {
  const double v = desc.voxel_mm;
  if (!std::isfinite(v) || v < 0.25) {
    return fail(ErrorCode::InvalidArgument, "phantom: voxel_mm must be a finite number >= 0.25 mm, found ", v);
  }
  if (v > 64.0) {
    return fail(ErrorCode::InvalidArgument, "phantom: voxel_mm must be <= 64 mm, found ", v);
  }
  if (desc.padding_voxels < 0 || desc.padding_voxels > 1024) {
    return fail(ErrorCode::InvalidArgument, "phantom: padding_voxels must be in [0, 1024], found ",
                desc.padding_voxels);
  }
  glm::dvec3 lo, hi;
  phantom_bounds_mm(lo, hi);
  // Voxel centres on integer multiples of the voxel size, so volumes of one voxel size line up.
  const glm::dvec3 first = glm::floor(lo / v) - double(desc.padding_voxels);
  const glm::dvec3 last = glm::ceil(hi / v) + double(desc.padding_voxels);
  SliceStackGeometry g;
  g.voxel_mm = v;
  g.origin_mm = first * v;
  g.width = int(last.x - first.x) + 1;
  g.height = int(last.y - first.y) + 1;
  g.slices = int(last.z - first.z) + 1;

  // At coarse voxels the 2.4 mm skin could fall between voxel centres: keep it at least a voxel thick.
  const double skin_mm = std::max(phantom_internal::kSkinMm, 1.05 * v);
  auto fill = [g, skin_mm](int k, uint8_t* out) -> Status {
    const double z = g.origin_mm.z + g.voxel_mm * k;
    for (int j = 0; j < g.height; ++j) {
      const double y = g.origin_mm.y + g.voxel_mm * j;
      uint8_t* row = out + size_t(j) * g.width;
      for (int i = 0; i < g.width; ++i) {
        row[i] = phantom_internal::label_at({g.origin_mm.x + g.voxel_mm * i, y, z}, skin_mm);
      }
    }
    return ok_status();
  };
  auto volume = LabelVolume::from_slices(g, fill, progress);
  if (!volume) return volume.error();

  std::ostringstream prov;
  prov << "sonovox procedural phantom model v" << kPhantomModelVersion << " (engine/volume/phantom.cpp): voxel "
       << v << " mm, skin " << skin_mm << " mm, padding " << desc.padding_voxels << " voxels, grid " << g.width
       << "x" << g.height << "x" << g.slices << ", origin (" << g.origin_mm.x << ", " << g.origin_mm.y << ", "
       << g.origin_mm.z << ") mm";
  volume->set_metadata({"sonovox procedural phantom", prov.str()});
  volume->set_tissues(TissueTable::builtin());
  return volume;
}

}  // namespace sonovox
