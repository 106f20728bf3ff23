// Hints toward an exercise's view (exercise_hints) and the movement each one asks for (apply_hint);
// sonovox/training/exercise.h. The probe movements are the sonographer's: rotate about the beam (the marker
// and the plane's orientation on the skin), tilt about the probe's lateral axis (the plane fans through the
// body), slide along the skin. Each hint is computed on the placement the previous ones leave, so applied
// in order they compose into one movement to the view.
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

#include "sonovox/training/exercise.h"

namespace sonovox {
namespace {

constexpr double kDegPerRad = 57.29577951308232;

// The body direction a world direction points to most (+x anterior, +y the patient's left, +z the head),
// with the second axis too when it is at least half as strong: "the head and the patient's left".
std::string body_direction(const glm::dvec3& v) {
  static const char* kNames[3][2] = {{"front (anterior)", "back (posterior)"},
                                     {"patient's left", "patient's right"},
                                     {"head", "feet"}};
  int first = 0, second = -1;
  for (int a = 1; a < 3; ++a)
    if (std::abs(v[a]) > std::abs(v[first])) first = a;
  for (int a = 0; a < 3; ++a)
    if (a != first && (second < 0 || std::abs(v[a]) > std::abs(v[second]))) second = a;
  std::string out = std::string("the ") + kNames[first][v[first] < 0 ? 1 : 0];
  if (std::abs(v[second]) >= 0.5 * std::abs(v[first]))
    out += std::string(" and the ") + kNames[second][v[second] < 0 ? 1 : 0];
  return out;
}

// The signed angle (rad) from u to w about `axis` (all three unit; u, w perpendicular to axis).
double signed_angle(const glm::dvec3& u, const glm::dvec3& w, const glm::dvec3& axis) {
  return std::atan2(glm::dot(glm::cross(u, w), axis), glm::dot(u, w));
}

// v turned by rad about the unit axis k (Rodrigues).
glm::dvec3 turned(const glm::dvec3& v, const glm::dvec3& k, double rad) {
  const double c = std::cos(rad), s = std::sin(rad);
  return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1.0 - c);
}

std::string format(const char* fmt, double a, const std::string& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, s.c_str());
  return buf;
}

}  // namespace

ProbePlacement apply_hint(const ProbePlacement& placement, const ExerciseHint& hint) {
  ProbePlacement out = placement;
  if (hint.kind == ExerciseHint::Kind::Slide) {
    out.position_mm += hint.amount * hint.axis;
    return out;
  }
  const double rad = hint.amount / kDegPerRad;
  const glm::dvec3 k = glm::normalize(hint.axis);
  out.beam = turned(glm::normalize(placement.beam), k, rad);
  out.lateral = turned(glm::normalize(placement.lateral), k, rad);
  return out;
}

std::vector<ExerciseHint> exercise_hints(const ExerciseSpec& spec, const ExerciseTarget& target,
                                         const ProbePlacement& placement) {
  std::vector<ExerciseHint> hints;
  ProbePlacement at = placement;
  const double min_deg = 0.25 * spec.tolerance_angle_deg, min_mm = 0.25 * spec.tolerance_distance_mm;
  const glm::dvec3 n = glm::normalize(target.normal);

  // Rotate about the beam: image +x toward the marker, or (without one) the plane's trace on the skin
  // along the target plane's.
  {
    const ProbeFrame f = make_probe_frame(at);
    glm::dvec3 want(0.0);
    if (target.marker) {
      want = *target.marker - glm::dot(*target.marker, f.beam) * f.beam;
    } else {
      want = glm::cross(n, f.beam);
      if (glm::dot(want, f.lateral) < 0.0) want = -want;
    }
    if (glm::length(want) > 1e-6) {
      want = glm::normalize(want);
      const double deg = signed_angle(f.lateral, want, f.beam) * kDegPerRad;
      if (std::abs(deg) > min_deg) {
        // Seen from above the skin (looking along the beam), a right-handed turn about it is clockwise. The
        // probe's orientation marker is on the side opposite the image's +x (assets/exercises/README.md).
        ExerciseHint h{ExerciseHint::Kind::Rotate, f.beam, deg, {}};
        h.text = format("rotate the probe %.0f deg %s", std::abs(deg), "") +
                 (deg > 0 ? "clockwise" : "counter-clockwise") + " (seen from above; its marker toward " +
                 body_direction(-want) + ")";
        hints.push_back(h);
        at = apply_hint(at, h);
      }
    }
  }
  // Tilt about the lateral axis: the image plane's normal onto the target's.
  {
    const ProbeFrame f = make_probe_frame(at);
    glm::dvec3 want = n - glm::dot(n, f.lateral) * f.lateral;
    if (glm::length(want) > 1e-6) {
      want = glm::normalize(want);
      if (glm::dot(want, f.elevation) < 0.0) want = -want;
      const double deg = signed_angle(f.elevation, want, f.lateral) * kDegPerRad;
      if (std::abs(deg) > min_deg) {
        // A right-handed turn about the lateral axis moves the beam toward +elevation.
        ExerciseHint h{ExerciseHint::Kind::Tilt, f.lateral, deg, {}};
        h.text = format("tilt the beam %.0f deg toward %s", std::abs(deg), body_direction(deg > 0 ? f.elevation : -f.elevation));
        hints.push_back(h);
        at = apply_hint(at, h);
      }
    }
  }
  // Rock about the plane's normal: the beam through the target centre (its part in the plane), so the
  // target sits on the image's centre line.
  {
    const ProbeFrame f = make_probe_frame(at);
    glm::dvec3 want = target.centre_mm - f.position_mm;
    want -= glm::dot(want, f.elevation) * f.elevation;
    if (glm::length(want) > 1e-6) {
      want = glm::normalize(want);
      const double deg = signed_angle(f.beam, want, f.elevation) * kDegPerRad;
      if (std::abs(deg) > min_deg) {
        // A right-handed turn about the elevation axis swings the beam toward -lateral.
        ExerciseHint h{ExerciseHint::Kind::Rock, f.elevation, deg, {}};
        h.text = format("rock the beam %.0f deg toward %s", std::abs(deg), body_direction(deg > 0 ? -f.lateral : f.lateral));
        hints.push_back(h);
        at = apply_hint(at, h);
      }
    }
  }
  // Slides: out of the plane onto the target centre, then along it so the target sits mid-image.
  {
    const ProbeFrame f = make_probe_frame(at);
    const glm::dvec3 d = target.centre_mm - f.position_mm;
    const double off_plane = glm::dot(d, f.elevation), along = glm::dot(d, f.lateral);
    if (std::abs(off_plane) > min_mm) {
      const glm::dvec3 dir = off_plane > 0 ? f.elevation : -f.elevation;
      hints.push_back({ExerciseHint::Kind::Slide, dir, std::abs(off_plane),
                       format("slide %.0f mm toward %s (onto the target's plane)", std::abs(off_plane), body_direction(dir))});
    }
    if (std::abs(along) > min_mm) {
      const glm::dvec3 dir = along > 0 ? f.lateral : -f.lateral;
      hints.push_back({ExerciseHint::Kind::Slide, dir, std::abs(along),
                       format("slide %.0f mm toward %s (the target to the middle of the image)", std::abs(along), body_direction(dir))});
    }
  }
  return hints;
}

}  // namespace sonovox
