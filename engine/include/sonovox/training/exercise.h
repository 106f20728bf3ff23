#pragma once
// Exercises defined by anatomy, not by coordinates: a standard view's target plane, acoustic window and
// required structures are written as landmarks (sonovox/training/landmarks.h) — a tissue's centroid or
// principal axis, one connected piece of it (the right kidney), the interface between two tissues, the
// body's axes — and resolved on whatever body carries AustinMan's labels. The file format is documented
// in assets/exercises/README.md; the shipped curriculum is embedded (exercise_names()).
//
//   auto spec = load_exercise("kidney_right_long");          // a shipped one, or a path to a .json file
//   auto target = resolve_exercise(*spec, body);             // landmarks -> plane, window, structures
//   ExerciseScore s = score_geometry(*target, spec->probe, placement);
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/vec3.hpp>

#include "sonovox/result.h"
#include "sonovox/ultrasound/probe.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox {

// Which connected piece of a tissue: all of it, the largest, the one on the body's left or right (of the
// two largest, by the centroid's y: +y is the body's left), or the n-th largest.
struct PieceRef {
  std::string tissue;  // a tissue name from the body's table (tissues.tsv), e.g. "Kidney"
  enum class Which { All, Largest, Left, Right, Index } which = Which::All;
  int index = 0;       // Which::Index: 0 = the largest
};

// A point: a piece's centroid (or, with `level_of`, the centroid of the tissue's voxels within
// level_half_mm of another point's height: the abdominal aorta at the kidneys' level), the interface between
// two tissues (halfway across its gap), or a blend of two points; plus an offset in body axes (mm).
struct PointRef {
  enum class Kind { Centroid, Interface, Between } kind = Kind::Centroid;
  PieceRef piece;                         // Centroid
  std::vector<PointRef> level_of;         // Centroid: at most one point (z = superior)
  double level_half_mm = 10.0;
  std::string a, b;                       // Interface: tissue a's face toward b ...
  double max_gap_mm = 20.0;               // ... across at most this gap
  std::vector<PointRef> between;          // Between: two points, at t
  double t = 0.5;
  glm::dvec3 offset_mm{0.0};
};

// A direction: one of the body's axes, a piece's principal axis (0 = its longest), an interface's normal
// (a toward b), or from one point to another; `negate` flips it.
struct DirectionRef {
  enum class Kind { Body, Axis, Normal, FromTo } kind = Kind::Body;
  glm::dvec3 body{0.0};         // Body: anterior (+x), posterior, left (+y), right, superior (+z), inferior
  PieceRef piece;               // Axis
  int axis = 0;
  std::string a, b;             // Normal
  double max_gap_mm = 20.0;
  std::vector<PointRef> from_to;  // FromTo: two points
  bool negate = false;
};

struct RequiredStructure {
  PieceRef piece;
  double min_visible = 0.5;  // the share of its cross-section in the image plane that must be in view
};

struct ExerciseSpec {
  std::string id, name, teaching;
  ProbeDesc probe;  // the preset of "probe.type" with the file's overrides
  // The acoustic window: the skin around the point where a ray from `window_from` along `window_toward`
  // leaves the body, within window_radius_mm of it.
  PointRef window_from;
  DirectionRef window_toward;
  double window_radius_mm = 60.0;
  // The target plane: through `centre`, with normal `normal` or spanned by `in_plane[0..1]`. `marker`, when
  // given, is where the image's +x (the probe's lateral axis, its orientation marker) should point.
  PointRef centre;
  std::optional<DirectionRef> normal;
  std::vector<DirectionRef> in_plane;
  std::optional<DirectionRef> marker;
  std::vector<RequiredStructure> required;
  double tolerance_angle_deg = 10.0;     // plane angle at which that component's score is exp(-1/2)
  double tolerance_distance_mm = 10.0;   // the same for the centre's distance from the plane and image centre
  double pass_score = 80.0;              // 0..100; acquired when held for hold_seconds
  double hold_seconds = 1.0;
};

// Parses an exercise file's text. `where` names the source in errors ("assets/exercises/x.json"); every
// error names the field ("target.in_plane[1].axis: ..."). Tissue names are checked later, against a body.
Result<ExerciseSpec> parse_exercise(std::string_view json_text, const std::string& where);
// The shipped exercises (assets/exercises/*.json), in curriculum order.
std::vector<std::string> exercise_names();
// A shipped exercise by id, or a .json file by path.
Result<ExerciseSpec> load_exercise(const std::string& id_or_path);

// An exercise's landmarks resolved on one body (rest-pose mm).
struct ExerciseTarget {
  glm::dvec3 centre_mm{0.0};
  glm::dvec3 normal{0.0};                 // unit
  std::optional<glm::dvec3> marker;       // unit, in the plane
  glm::dvec3 window_centre_mm{0.0};       // on the skin
  glm::dvec3 window_outward{0.0};         // unit: the ray's direction there (out of the body)
  std::vector<uint8_t> required_labels;   // per required structure
  std::vector<glm::dvec3> required_centroids_mm;
};
// Errors name the exercise and the field (an unknown tissue, a piece the body lacks, a degenerate plane:
// in_plane directions within 5 degrees of each other, a window ray that never leaves the body).
Result<ExerciseTarget> resolve_exercise(const ExerciseSpec& spec, const LabelVolume& body);

// How well a placement shows the target, from geometry alone (the image-based parts come with the scan).
struct ExerciseScore {
  double plane_angle_deg = 0.0;      // between the image plane and the target plane, 0..90
  double plane_distance_mm = 0.0;    // of the target centre from the image plane
  double centre_offset_mm = 0.0;     // of the target centre (in the plane) from the image's centre
  double marker_angle_deg = 0.0;     // between image +x and the marker direction (0 without a marker)
  double angle_score = 1.0, distance_score = 1.0, offset_score = 1.0, marker_score = 1.0;  // each 0..1
  double score = 100.0;              // 100 x the product of the components
};
ExerciseScore score_geometry(const ExerciseSpec& spec, const ExerciseTarget& target, const ProbeDesc& probe,
                             const ProbePlacement& placement);

// One probe movement toward the target view, in the sonographer's words: rotate (about the beam, the probe
// turning on the skin), tilt (about the probe's lateral axis: the image plane fans through the body), rock
// (about the plane's normal: the beam swings within the plane), slide (along the skin, out of the plane or
// along it). `axis` is the world rotation axis (rotate, tilt, rock) or the slide direction; `amount`
// degrees (signed, right-handed about `axis`) or mm (>= 0).
struct ExerciseHint {
  enum class Kind { Rotate, Tilt, Rock, Slide } kind = Kind::Slide;
  glm::dvec3 axis{0.0};
  double amount = 0.0;
  std::string text;  // "rotate the probe 35 deg clockwise (seen from above; its marker toward the head)", ...
};
// The movements that bring `placement` to the target: rotate (marker and the plane's trace on the skin),
// tilt (the plane onto the target's), rock (the beam through the target centre), slide (onto the target's
// plane), each left out when it is already within a quarter of the exercise's tolerance. Each is computed
// on the placement the previous ones leave, so applied in order (apply_hint) they reach the view.
std::vector<ExerciseHint> exercise_hints(const ExerciseSpec& spec, const ExerciseTarget& target,
                                         const ProbePlacement& placement);
// The placement after one hint: turned about its face's centre, or slid (the face may then be off the skin:
// snap it again).
ProbePlacement apply_hint(const ProbePlacement& placement, const ExerciseHint& hint);

}  // namespace sonovox
