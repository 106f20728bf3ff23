// An exercise's landmarks on one body (resolve_exercise) and the geometric part of its score
// (score_geometry); sonovox/training/exercise.h.
#include <algorithm>
#include <cmath>
#include <map>

#include <glm/geometric.hpp>

#include "sonovox/training/exercise.h"
#include "sonovox/training/landmarks.h"
#include "sonovox/volume/tissue_table.h"

namespace sonovox {
namespace {

constexpr double kDegPerRad = 57.29577951308232;

// Resolution on one body: tissue names, pieces and interfaces computed once each.
class Resolver {
 public:
  Resolver(const ExerciseSpec& spec, const LabelVolume& body) : spec_(spec), body_(body) {}

  template <class... A>
  Error error(const std::string& field, const A&... a) const {
    return fail(ErrorCode::InvalidArgument, "exercise '", spec_.id, "': ", field, ": ", a...);
  }

  Result<uint8_t> label(const std::string& name, const std::string& field) const {
    const TissueProperties* t = body_.tissues().find(std::string_view(name));
    if (t == nullptr) t = TissueTable::builtin().find(std::string_view(name));
    if (t == nullptr) return error(field, "unknown tissue '", name, "' (names as in assets/tissues.tsv)");
    return t->gray;
  }

  Result<TissueShape> piece(const PieceRef& p, const std::string& field) {
    auto l = label(p.tissue, field);
    if (!l) return l.error();
    if (p.which == PieceRef::Which::All) {
      auto s = tissue_shape(body_, *l);
      if (!s) return error(field, "the body has no ", p.tissue);
      return *s;
    }
    auto it = pieces_.find(*l);
    if (it == pieces_.end()) {
      LandmarkOptions o;
      o.min_voxels = 20;
      auto c = tissue_components(body_, *l, o);
      if (!c) return error(field, "the body has no ", p.tissue);
      it = pieces_.emplace(*l, std::move(*c)).first;
    }
    const std::vector<TissueShape>& c = it->second;
    if (c.empty()) return error(field, "the body has no piece of ", p.tissue, " of 20 voxels or more");
    switch (p.which) {
      case PieceRef::Which::Left:
      case PieceRef::Which::Right: {
        if (c.size() < 2) return error(field, "\"left\"/\"right\" needs two pieces of ", p.tissue, "; the body has ", c.size());
        const bool first_is_left = c[0].centroid_mm.y > c[1].centroid_mm.y;  // +y: the body's left
        return c[(p.which == PieceRef::Which::Left) == first_is_left ? 0 : 1];
      }
      case PieceRef::Which::Index:
        if (size_t(p.index) >= c.size()) return error(field, "piece ", p.index, " of ", p.tissue, ": the body has ", c.size());
        return c[size_t(p.index)];
      default:
        return c[0];
    }
  }

  Result<TissueInterface> interface(const std::string& a, const std::string& b, double gap, const std::string& field) {
    auto la = label(a, field);
    if (!la) return la.error();
    auto lb = label(b, field);
    if (!lb) return lb.error();
    auto f = tissue_interface(body_, *la, *lb, gap);
    if (!f) return error(field, "no face of ", a, " sees ", b, " within ", gap, " mm on this body");
    return *f;
  }

  Result<glm::dvec3> point(const PointRef& p, const std::string& field) {
    glm::dvec3 v{0.0};
    if (p.kind == PointRef::Kind::Centroid && !p.level_of.empty()) {
      auto level = point(p.level_of[0], field + ".level_of");
      if (!level) return level.error();
      auto s = piece(p.piece, field + ".centroid");
      if (!s) return s.error();
      auto c = slab_centroid(*s, level->z, p.level_half_mm, field);
      if (!c) return c.error();
      v = *c;
    } else if (p.kind == PointRef::Kind::Centroid) {
      auto s = piece(p.piece, field + ".centroid");
      if (!s) return s.error();
      v = s->centroid_mm;
    } else if (p.kind == PointRef::Kind::Interface) {
      auto f = interface(p.a, p.b, p.max_gap_mm, field + ".interface");
      if (!f) return f.error();
      v = f->centroid_mm;
    } else {
      auto a = point(p.between[0], field + ".between[0]");
      if (!a) return a.error();
      auto b = point(p.between[1], field + ".between[1]");
      if (!b) return b.error();
      v = *a + p.t * (*b - *a);
    }
    return v + p.offset_mm;
  }

  Result<glm::dvec3> direction(const DirectionRef& d, const std::string& field) {
    glm::dvec3 v = d.body;
    if (d.kind == DirectionRef::Kind::Axis) {
      auto s = piece(d.piece, field + ".axis");
      if (!s) return s.error();
      v = s->axes[size_t(d.axis)];
    } else if (d.kind == DirectionRef::Kind::Normal) {
      auto f = interface(d.a, d.b, d.max_gap_mm, field + ".normal");
      if (!f) return f.error();
      v = f->normal;
    } else if (d.kind == DirectionRef::Kind::FromTo) {
      auto a = point(d.from_to[0], field + ".from");
      if (!a) return a.error();
      auto b = point(d.from_to[1], field + ".to");
      if (!b) return b.error();
      v = *b - *a;
    }
    const double n = glm::length(v);
    if (!(n > 1e-9)) return error(field, "is a zero direction on this body");
    return (d.negate ? -1.0 : 1.0) * v / n;
  }

  // The centroid of the piece's label within +-half of height z (its voxel box, read densely over the slab).
  Result<glm::dvec3> slab_centroid(const TissueShape& s, double z, double half, const std::string& field) const {
    IndexBox box = s.box;
    const double k0 = body_.world_to_index({0, 0, z - half}).z, k1 = body_.world_to_index({0, 0, z + half}).z;
    box.min.z = std::max(box.min.z, int(std::ceil(k0)));
    box.max.z = std::min(box.max.z, int(std::floor(k1)));
    if (box.empty()) return error(field, "no ", label_name(s.label), " within ", half, " mm of height ", z, " mm");
    const glm::ivec3 d = box.dims();
    std::vector<uint8_t> labels(size_t(d.x) * size_t(d.y) * size_t(d.z));
    body_.read_box(box, labels.data());
    glm::dvec3 sum{0.0};
    uint64_t n = 0;
    size_t i = 0;
    for (int zz = 0; zz < d.z; ++zz)  // read_box's order: x fastest
      for (int y = 0; y < d.y; ++y)
        for (int x = 0; x < d.x; ++x, ++i)
          if (labels[i] == s.label) {
            sum += glm::dvec3(box.min + glm::ivec3(x, y, zz));
            ++n;
          }
    if (n == 0) return error(field, "no ", label_name(s.label), " within ", half, " mm of height ", z, " mm");
    return body_.index_to_world(sum / double(n));
  }

  std::string label_name(uint8_t l) const {
    const TissueProperties* t = body_.tissues().find(l);
    if (t == nullptr) t = TissueTable::builtin().find(l);
    return t != nullptr ? t->name : "label " + std::to_string(int(l));
  }

  // Where a ray from p along u leaves the body: the last body point before the first outside voxel.
  Result<glm::dvec3> exit_point(const glm::dvec3& p, const glm::dvec3& u, const std::string& field) const {
    const double step = 0.5 * body_.voxel_mm();
    glm::dvec3 last = p;
    for (double s = 0.0; s < 1500.0; s += step) {
      const glm::dvec3 q = p + s * u;
      if (body_.label_at_world(q) == 0) {
        if (s == 0.0) return error(field, "starts outside the body");
        return last;
      }
      last = q;
    }
    return error(field, "never leaves the body within 1.5 m");
  }

 private:
  const ExerciseSpec& spec_;
  const LabelVolume& body_;
  std::map<uint8_t, std::vector<TissueShape>> pieces_;
};

double gaussian_score(double x, double tolerance) { return std::exp(-0.5 * (x / tolerance) * (x / tolerance)); }

}  // namespace

Result<ExerciseTarget> resolve_exercise(const ExerciseSpec& spec, const LabelVolume& body) {
  Resolver r(spec, body);
  ExerciseTarget t;
  auto centre = r.point(spec.centre, "target.centre");
  if (!centre) return centre.error();
  t.centre_mm = *centre;
  if (spec.normal) {
    auto n = r.direction(*spec.normal, "target.normal");
    if (!n) return n.error();
    t.normal = *n;
  } else {
    auto a = r.direction(spec.in_plane[0], "target.in_plane[0]");
    if (!a) return a.error();
    auto b = r.direction(spec.in_plane[1], "target.in_plane[1]");
    if (!b) return b.error();
    const glm::dvec3 n = glm::cross(*a, *b);
    const double s = glm::length(n);  // sin of the angle between them
    if (s < std::sin(5.0 / kDegPerRad)) {
      return r.error("target.in_plane", "the two directions are ", std::asin(std::min(s, 1.0)) * kDegPerRad,
                     " degrees apart on this body (at least 5 needed to span a plane)");
    }
    t.normal = n / s;
  }
  if (spec.marker) {
    auto m = r.direction(*spec.marker, "target.marker");
    if (!m) return m.error();
    const glm::dvec3 in_plane = *m - glm::dot(*m, t.normal) * t.normal;
    if (glm::length(in_plane) < std::sin(10.0 / kDegPerRad)) {
      return r.error("target.marker", "lies within 10 degrees of the plane's normal on this body");
    }
    t.marker = glm::normalize(in_plane);
  }
  auto from = r.point(spec.window_from, "window.from");
  if (!from) return from.error();
  auto toward = r.direction(spec.window_toward, "window.toward");
  if (!toward) return toward.error();
  auto exit = r.exit_point(*from, *toward, "window");
  if (!exit) return exit.error();
  t.window_centre_mm = *exit;
  t.window_outward = *toward;
  for (size_t k = 0; k < spec.required.size(); ++k) {
    const std::string field = "required[" + std::to_string(k) + "]";
    auto l = r.label(spec.required[k].piece.tissue, field);
    if (!l) return l.error();
    auto s = r.piece(spec.required[k].piece, field);
    if (!s) return s.error();
    t.required_labels.push_back(*l);
    t.required_centroids_mm.push_back(s->centroid_mm);
  }
  return t;
}

ExerciseScore score_geometry(const ExerciseSpec& spec, const ExerciseTarget& target, const ProbeDesc& probe,
                             const ProbePlacement& placement) {
  const ProbeFrame f = make_probe_frame(placement);
  ExerciseScore s;
  const double c = std::min(1.0, std::abs(glm::dot(f.elevation, target.normal)));
  s.plane_angle_deg = std::acos(c) * kDegPerRad;
  const glm::dvec3 d = target.centre_mm - f.position_mm;
  s.plane_distance_mm = std::abs(glm::dot(d, f.elevation));
  const glm::dvec3 in_plane = d - glm::dot(d, f.elevation) * f.elevation;
  s.centre_offset_mm = glm::length(in_plane - 0.5 * probe.depth_mm * f.beam);
  if (target.marker) {
    const glm::dvec3 m = *target.marker - glm::dot(*target.marker, f.elevation) * f.elevation;
    const double n = glm::length(m);
    s.marker_angle_deg = n > 1e-9 ? std::acos(std::clamp(glm::dot(f.lateral, m / n), -1.0, 1.0)) * kDegPerRad : 90.0;
  }
  s.angle_score = gaussian_score(s.plane_angle_deg, spec.tolerance_angle_deg);
  s.distance_score = gaussian_score(s.plane_distance_mm, spec.tolerance_distance_mm);
  // The target may sit anywhere in the middle of the image: twice the plane's tolerance.
  s.offset_score = gaussian_score(s.centre_offset_mm, 2.0 * spec.tolerance_distance_mm);
  // Image +x the wrong way round (180 degrees) is a mirrored view: near zero.
  s.marker_score = gaussian_score(s.marker_angle_deg, 60.0);
  s.score = 100.0 * s.angle_score * s.distance_score * s.offset_score * s.marker_score;
  return s;
}

}  // namespace sonovox
