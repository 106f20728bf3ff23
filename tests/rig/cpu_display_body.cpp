// The display body (DisplayBody, display_layers): posed skin and tissue layers that do not tear where parts
// that touch at rest move apart, on the phantom and on AustinMan 2 mm, in every shipped pose.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <sstream>

#include <catch2/catch_test_macros.hpp>
#include <glm/geometric.hpp>

#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/rig/posed_body.h"
#include "sonovox/rig/skinning.h"
#include "sonovox/volume/body.h"
#include "sonovox/volume/phantom.h"
#include "test_support.h"

using namespace sonovox;

namespace {

// The undirected edges of a mesh's triangles (computed here, from the index list alone): each edge once,
// and how many edges are used by other than exactly two triangles.
struct Edges {
  std::vector<std::pair<uint32_t, uint32_t>> list;
  size_t open_or_shared = 0;
};

Edges edges_of(const SurfaceMesh& mesh) {
  std::vector<uint64_t> keys;
  keys.reserve(mesh.indices.size());
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.indices[t + size_t(k)], b = mesh.indices[t + size_t((k + 1) % 3)];
      keys.push_back((uint64_t(std::min(a, b)) << 32) | std::max(a, b));
    }
  std::sort(keys.begin(), keys.end());
  Edges e;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    e.open_or_shared += j - i != 2;
    e.list.push_back({uint32_t(keys[i] >> 32), uint32_t(keys[i] & 0xffffffffu)});
    i = j;
  }
  return e;
}

struct EdgeCheck {
  size_t stretched = 0;  // longer than twice the rest length
  double max_mm = 0.0;
  uint32_t worst_a = 0, worst_b = 0;
};

EdgeCheck check_edges(const Edges& edges, const SurfaceMesh& rest, const std::vector<glm::vec3>& posed) {
  EdgeCheck c;
  for (const auto& [a, b] : edges.list) {
    const double l0 = glm::length(glm::dvec3(rest.positions_mm[a] - rest.positions_mm[b]));
    const double l1 = glm::length(glm::dvec3(posed[a] - posed[b]));
    c.stretched += l1 > 2.0 * l0;
    if (l1 > c.max_mm) c.max_mm = l1, c.worst_a = a, c.worst_b = b;
  }
  return c;
}

std::string describe(const SkinnedMesh& m, uint32_t v, const Skeleton& sk) {
  std::ostringstream o;
  const glm::vec3 p = m.mesh.positions_mm[v];
  o << "(" << p.x << ", " << p.y << ", " << p.z << ") weights";
  for (int k = 0; k < 4; ++k)
    if (m.influences.weights[v][k] > 0) o << " " << sk.joints[m.influences.joints[v][k]].name << " " << m.influences.weights[v][k];
  return o.str();
}

// What linear blend skinning itself leaves, per shipped pose (measured with the contacts cut and the
// display weights diffused, docs/BENCHMARKS.md "Posed display meshes"): the issue's 0.1 % of edges
// stretched past 2x holds at rest, and on AustinMan with the knee bent (the phantom's patellar tendon:
// 0.27 %); lifting the arms 90 degrees or twisting the torso stretches the armpit and flank skin past
// 2x on up to ~0.4 % of a layer's edges, and the sitting
// pose's 90-degree hip fold up to ~7 % (small layers in the groin) with edges to ~28 mm. A tear — a
// triangle spanning a gap that a pose opens — stretches edges to hundreds of mm (1457 mm on AustinMan's
// skin before the cut), far beyond every bound here.
struct PoseBound {
  const char* pose;
  double stretched_fraction;  // of a layer's edges longer than twice their rest length, at most
  double max_mm;              // longest posed edge, at most
};
constexpr PoseBound kBounds[] = {{"rest", 0.001, 20.0},          {"knee_bent_60", 0.01, 20.0},
                                 {"arms_raised_90", 0.01, 20.0}, {"arm_forward", 0.01, 20.0},
                                 {"torso_twist_30", 0.01, 20.0}, {"sitting", 0.08, 30.0}};

// Checks the display layers of `posed` in every shipped pose against kBounds; every layer closed (each
// edge in exactly two triangles).
void check_every_pose(PosedBody& posed, bool tissues) {
  auto layers = display_layers(posed, tissues);
  REQUIRE(layers.ok());
  REQUIRE(!layers->empty());
  const Skeleton& sk = posed.rig().skeleton;
  std::vector<Edges> edges;
  for (const SkinnedMesh& layer : *layers) {
    edges.push_back(edges_of(layer.mesh));
    INFO("layer " << (layer.mesh.name.empty() ? "skin" : layer.mesh.name));
    CHECK(edges.back().open_or_shared == 0);
  }
  for (const PoseBound& bound : kBounds) {
    auto pose = load_pose_spec(bound.pose);
    REQUIRE(pose.ok());
    REQUIRE(posed.set_pose(*pose).ok());
    for (size_t i = 0; i < layers->size(); ++i) {
      const SkinnedMesh& layer = (*layers)[i];
      const PosedMesh p = skin_cpu(layer, posed.deformation());
      const EdgeCheck c = check_edges(edges[i], layer.mesh, p.positions_mm);
      const size_t n = edges[i].list.size();
      INFO(bound.pose << " layer " << (layer.mesh.name.empty() ? "skin" : layer.mesh.name) << ": " << n
                      << " edges, " << c.stretched << " stretched > 2x, longest " << c.max_mm << " mm between "
                      << describe(layer, c.worst_a, sk) << " and " << describe(layer, c.worst_b, sk));
      CHECK(double(c.stretched) <= bound.stretched_fraction * double(n));
      CHECK(c.max_mm <= bound.max_mm);
    }
  }
}

// The sanitizer build checks AustinMan's skin only (every layer takes it past the test timeout under
// ASan); the normal build checks every layer. The phantom is checked in full in both.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAustinManLayers = false;
#else
constexpr bool kAustinManLayers = true;
#endif

PosedBody phantom_posed(const LabelVolume& body) {
  auto rig = make_phantom_rig();
  REQUIRE(rig.ok());
  auto posed = PosedBody::create(body, std::move(*rig));
  REQUIRE(posed.ok());
  return std::move(*posed);
}

}  // namespace

TEST_CASE("display body: the phantom's posed skin and layers never tear", "[rig][display]") {
  auto body = make_phantom({.voxel_mm = 4.0});
  REQUIRE(body.ok());
  auto posed = phantom_posed(*body);
  check_every_pose(posed, true);
}

TEST_CASE("display body: AustinMan 2 mm posed skin and layers never tear", "[rig][display][austinman]") {
  SVX_REQUIRE_AUSTINMAN(dir, "2mm");
  auto body = load_body(dir);
  REQUIRE(body.ok());
  auto rig = load_rig_spec("austinman");
  REQUIRE(rig.ok());
  auto posed = PosedBody::create(*body, std::move(*rig));
  REQUIRE(posed.ok());
  auto display = posed->display();
  REQUIRE(display.ok());
  // AustinMan's arms rest against the trunk and his hands on the groin: there are contacts to cut, and
  // they are a thin layer (well under 1 % of the body).
  const ContactCutStats& st = (*display)->stats();
  INFO(st.contact_pairs << " contact pairs, " << st.removed_voxels << " voxels removed of " << body->active_voxels());
  CHECK(st.removed_voxels > 1000);
  CHECK(double(st.removed_voxels) < 0.01 * double(body->active_voxels()));
  // The abdominal and pelvic organs belong to the trunk: no voxel of them is owned by a limb (the
  // hands rest on the groin; a finger stub once took the pubic bone, and with it bladder and prostate).
  {
    const IndexBox box = body->active_bbox();
    const glm::ivec3 d = box.dims();
    std::vector<uint8_t> labels(size_t(d.x) * size_t(d.y) * size_t(d.z));
    body->read_box(box, labels.data());
    const uint8_t kOrgans[] = {16, 76, 88, 108};  // Bladder, Prostate, Kidney, Liver (tissues.tsv)
    const std::set<std::string> trunk = {"pelvis", "spine_lower", "spine_upper", "chest"};
    std::map<std::string, size_t> limb_owned;
    size_t organ_voxels = 0;
    for (size_t i = 0; i < labels.size(); ++i) {
      if (std::find(std::begin(kOrgans), std::end(kOrgans), labels[i]) == std::end(kOrgans)) continue;
      ++organ_voxels;
      const glm::ivec3 ijk = box.min + glm::ivec3(int(i % size_t(d.x)), int((i / size_t(d.x)) % size_t(d.y)),
                                                  int(i / (size_t(d.x) * size_t(d.y))));
      const int o = posed->field().owner_at_world(body->index_to_world(glm::dvec3(ijk)));
      const std::string name = o < 0 ? "(none)" : posed->rig().skeleton.joints[size_t(o)].name;
      if (!trunk.count(name)) ++limb_owned["label " + std::to_string(labels[i]) + " owned by " + name];
    }
    CHECK(organ_voxels > 100000);
    for (const auto& [what, n] : limb_owned) UNSCOPED_INFO(what << ": " << n << " voxels");
    CHECK(limb_owned.empty());
  }
  if (!kAustinManLayers) WARN("sanitizer build: AustinMan's skin only (the normal build checks every layer)");
  check_every_pose(*posed, kAustinManLayers);
}

TEST_CASE("display body: no two neighbouring voxels have owners that are not parent and child nor both trunk", "[rig][display]") {
  auto body = make_phantom({.voxel_mm = 4.0});
  REQUIRE(body.ok());
  auto posed = phantom_posed(*body);
  auto display = posed.display();
  REQUIRE(display.ok());
  const LabelVolume& cut = (*display)->volume();
  const Skeleton& sk = posed.rig().skeleton;
  // Parent and child, or both bones of the trunk (which bend together; display_body.h).
  const std::set<std::string> trunk = {"pelvis", "spine_lower", "spine_upper", "chest",      "neck",
                                       "head",   "head_end",    "clavicle.L",  "clavicle.R"};
  auto related = [&](int a, int b) {
    return a == b || sk.joints[size_t(a)].parent == b || sk.joints[size_t(b)].parent == a ||
           (trunk.count(sk.joints[size_t(a)].name) && trunk.count(sk.joints[size_t(b)].name));
  };
  const IndexBox box = cut.active_bbox();
  size_t bad = 0, body_voxels = 0, removed = 0;
  for (int z = box.min.z; z <= box.max.z; ++z)
    for (int y = box.min.y; y <= box.max.y; ++y)
      for (int x = box.min.x; x <= box.max.x; ++x) {
        const glm::dvec3 p = cut.index_to_world(glm::dvec3(x, y, z));
        const uint8_t l = cut.label_at({x, y, z});
        if (body->label_at_world(p) != 0) ++body_voxels;
        if (l == 0) {
          removed += body->label_at_world(p) != 0;
          continue;
        }
        const int a = posed.field().owner_at_world(p);
        for (int dz = 0; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (dz == 0 && (dy < 0 || (dy == 0 && dx <= 0))) continue;
              if (cut.label_at({x + dx, y + dy, z + dz}) == 0) continue;
              const int b = posed.field().owner_at_world(cut.index_to_world(glm::dvec3(x + dx, y + dy, z + dz)));
              if (a >= 0 && b >= 0 && !related(a, b)) {
                if (bad < 5) UNSCOPED_INFO(sk.joints[size_t(a)].name << " next to " << sk.joints[size_t(b)].name << " at " << p.x << ", " << p.y << ", " << p.z);
                ++bad;
              }
            }
      }
  INFO(removed << " of " << body_voxels << " body voxels removed; stats " << (*display)->stats().removed_voxels);
  CHECK(bad == 0);
  CHECK(removed == (*display)->stats().removed_voxels);
  CHECK(removed > 0);
}
