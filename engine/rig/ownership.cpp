// The rest-pose ownership field: bone voxels seed the bone segment nearest to them (axial segments reach
// further, see Segment::seed_reach), then ownership
// spreads through the body (geodesic, 26 neighbours) without ever stepping out of a skin voxel into the
// inside, so an arm whose skin touches the trunk's skin is not glued to it. Body voxels that no seed
// reaches take the nearest segment. The field lives on a dense box over the body's active bounding box
// (one byte per voxel for the classes and one for the owners, two for the distances).
//
// A coarser field (OwnershipOptions::voxel_mm) groups r^3 body voxels per cell (r = round(voxel_mm /
// body voxel)): a cell is skin if any of its voxels is skin, else bone if any is bone, else body if any is
// body, so the skin barrier stays closed and every body voxel lies in an owned cell.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

#include <glm/geometric.hpp>
#include <tbb/parallel_for.h>

#include "rig/rig_skin_internal.h"

namespace sonovox {
namespace rig_internal {

std::vector<bool> trunk_chain(const Skeleton& skeleton) {
  const std::vector<glm::dmat4> world = skeleton.rest_world();
  const double mid_y = world[0][3].y;
  std::vector<bool> trunk(skeleton.joints.size(), false);
  for (size_t j = 0; j < skeleton.joints.size(); ++j) {
    const int p = skeleton.joints[j].parent;  // parents come first
    trunk[j] = std::abs(world[j][3].y - mid_y) < kAxialMidlineMm && (p < 0 || trunk[size_t(p)]);
  }
  return trunk;
}

std::vector<Segment> bone_segments(const Skeleton& skeleton) {
  const std::vector<glm::dmat4> world = skeleton.rest_world();
  const int n = int(skeleton.joints.size());
  auto head = [&](int j) { return glm::dvec3(world[size_t(j)][3]); };
  std::vector<Segment> segs;
  for (int j = 0; j < n; ++j) {
    const std::vector<int> kids = skeleton.children(j);
    for (int c : kids) segs.push_back({head(j), head(c), j});
    if (!kids.empty()) continue;
    const int p = skeleton.joints[size_t(j)].parent;
    if (p < 0) {
      segs.push_back({head(j), head(j), j});
      continue;
    }
    const glm::dvec3 d = head(j) - head(p);
    segs.push_back({head(j), head(j) + 0.5 * d, j});
  }
  const double mid_y = head(0).y;
  auto near_midline = [&](const glm::dvec3& q) { return std::abs(q.y - mid_y) < kAxialMidlineMm; };
  const std::vector<bool> trunk = trunk_chain(skeleton);
  for (Segment& s : segs) {
    if (near_midline(s.a) && near_midline(s.b) && trunk[size_t(s.joint)]) s.seed_reach = kAxialSeedReach;
    const double r = skeleton.joints[size_t(s.joint)].radius_mm;
    s.reach_mm = r > 0 ? kSeedRadii * r : std::numeric_limits<double>::infinity();
  }
  return segs;
}

int seed_segment(const std::vector<Segment>& segments, const glm::dvec3& p) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < segments.size(); ++i) {
    const double d = segment_distance(segments[i], p) / segments[i].seed_reach;
    if (d < best_d) best_d = d, best = int(i);
  }
  return best;
}

double segment_distance(const Segment& s, const glm::dvec3& p) {
  const glm::dvec3 ab = s.b - s.a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - s.a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (s.a + t * ab));
}

int nearest_segment(const std::vector<Segment>& segments, const glm::dvec3& p) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < segments.size(); ++i) {
    const double d = segment_distance(segments[i], p);
    if (d < best_d) best_d = d, best = int(i);
  }
  return best;
}

namespace {

struct Step {
  int64_t offset;
  int dx, dy, dz;
  uint16_t cost;
};

// The 26 neighbour steps in tenths of a voxel: face 10, edge 14 (10 sqrt 2), corner 17 (10 sqrt 3).
std::vector<Step> neighbour_steps(const glm::ivec3& d) {
  std::vector<Step> steps;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int k = std::abs(dx) + std::abs(dy) + std::abs(dz);
        if (k == 0) continue;
        steps.push_back({int64_t(dx) + int64_t(d.x) * (int64_t(dy) + int64_t(d.y) * dz), dx, dy, dz,
                         uint16_t(k == 1 ? 10 : k == 2 ? 14 : 17)});
      }
  return steps;
}

// Multi-source Dijkstra with Dial's circular bucket queue (integer step costs <= 17) from `seeds`
// (distance 0, owner already set) into the voxels whose class `enter` accepts. Returns the voxels settled.
template <class Enter>
size_t dial(const DenseClasses& grid, std::vector<uint8_t>& owner, const std::vector<uint32_t>& seeds,
            Enter enter) {
  const glm::ivec3 d = grid.dims;
  constexpr uint16_t kFar = 0xFFFF;
  std::vector<uint16_t> dist(grid.cls.size(), kFar);
  const std::vector<Step> steps = neighbour_steps(d);
  constexpr int kBuckets = 18;  // > the largest step
  std::array<std::vector<uint32_t>, kBuckets> buckets;
  for (uint32_t i : seeds) dist[i] = 0;
  buckets[0] = seeds;
  size_t pending = seeds.size(), settled = 0;
  for (uint32_t cur = 0; pending > 0; ++cur) {
    std::vector<uint32_t>& bucket = buckets[cur % kBuckets];
    for (size_t e = 0; e < bucket.size(); ++e) {  // steps cost >= 10: nothing is added to this bucket now
      const uint32_t i = bucket[e];
      --pending;
      if (dist[i] != cur) continue;  // stale: reached cheaper since
      ++settled;
      const int x = int(i % uint32_t(d.x)), y = int((i / uint32_t(d.x)) % uint32_t(d.y)),
                z = int(i / (uint32_t(d.x) * uint32_t(d.y)));
      const bool interior = x > 0 && y > 0 && z > 0 && x < d.x - 1 && y < d.y - 1 && z < d.z - 1;
      for (const Step& s : steps) {
        if (!interior) {
          const int nx = x + s.dx, ny = y + s.dy, nz = z + s.dz;
          if (nx < 0 || ny < 0 || nz < 0 || nx >= d.x || ny >= d.y || nz >= d.z) continue;
        }
        const size_t n = size_t(int64_t(i) + s.offset);
        if (!enter(grid.cls[n])) continue;
        const uint32_t nd = cur + s.cost;
        if (nd >= kFar || nd >= dist[n]) continue;
        dist[n] = uint16_t(nd);
        owner[n] = owner[i];
        buckets[nd % kBuckets].push_back(uint32_t(n));
        ++pending;
      }
    }
    bucket.clear();
  }
  return settled;
}

}  // namespace

size_t propagate_owners(const DenseClasses& grid, std::vector<uint8_t>& owner) {
  // 1. From the seeds through the inside (bone and body), never into skin.
  std::vector<uint32_t> seeds;
  for (size_t i = 0; i < grid.cls.size(); ++i)
    if (owner[i] != kNoOwner && grid.cls[i] != kAir && grid.cls[i] != kSkin) seeds.push_back(uint32_t(i));
  size_t reached = dial(grid, owner, seeds, [](uint8_t c) { return c == kBody || c == kBone; });
  // 2. Into the skin only, from every owned inside voxel that touches skin: a skin voxel takes the owner
  //    of the inside nearest to it (through skin), so each side of a contact keeps its own.
  seeds.clear();
  const std::vector<Step> steps = neighbour_steps(grid.dims);
  const glm::ivec3 d = grid.dims;
  for (int z = 1; z < d.z - 1; ++z)
    for (int y = 1; y < d.y - 1; ++y)
      for (int x = 1; x < d.x - 1; ++x) {
        const size_t i = grid.index(x, y, z);
        if (owner[i] == kNoOwner || grid.cls[i] == kSkin || grid.cls[i] == kAir) continue;
        for (const Step& s : steps)
          if (grid.cls[size_t(int64_t(i) + s.offset)] == kSkin) {
            seeds.push_back(uint32_t(i));
            break;
          }
      }
  reached += dial(grid, owner, seeds, [](uint8_t c) { return c == kSkin; }) - seeds.size();
  return reached;
}

}  // namespace rig_internal

using namespace rig_internal;

Result<OwnershipField> OwnershipField::build(const LabelVolume& body, const Skeleton& skeleton,
                                             const OwnershipOptions& options) {
  if (auto st = skeleton.validate(); !st) return fail(st.error().code, "ownership field: ", st.error().message);
  if (skeleton.joints.size() > size_t(kMaxJoints))
    return fail(ErrorCode::InvalidArgument, "ownership field: ", skeleton.joints.size(), " joints (at most ",
                kMaxJoints, ")");
  if (!std::isfinite(options.voxel_mm) || options.voxel_mm < 0)
    return fail(ErrorCode::InvalidArgument, "ownership field: voxel_mm ", options.voxel_mm, " must be >= 0");
  const IndexBox box = body.active_bbox();
  if (box.empty()) return fail(ErrorCode::InvalidArgument, "ownership field: the body has no voxels");
  const double body_vox = body.voxel_mm();
  const int r = options.voxel_mm > 0 ? std::max(1, int(std::lround(options.voxel_mm / body_vox))) : 1;
  const double vox = body_vox * r;
  // One air cell of margin on every side so propagation never needs the border test on body cells.
  const glm::ivec3 body_dims = box.dims();
  DenseClasses grid;
  grid.dims = (body_dims + r - 1) / r + 2;
  const size_t total = size_t(grid.dims.x) * size_t(grid.dims.y) * size_t(grid.dims.z);
  if (total >= size_t(0xFFFFFFFFu))
    return fail(ErrorCode::OutOfMemory, "ownership field: a ", grid.dims.x, "x", grid.dims.y, "x", grid.dims.z,
                " box is too large; use a coarser OwnershipOptions::voxel_mm");
  // Cell (1,1,1) covers body voxels box.min + [0, r)^3; its centre is their centre.
  const glm::ivec3 cell0 = box.min - r;  // body index of the first voxel of cell (0,0,0)
  const glm::dvec3 origin = body.index_to_world(glm::dvec3(cell0) + 0.5 * (r - 1));
  grid.cls.assign(total, kAir);
  const std::vector<Segment> segs = bone_segments(skeleton);
  std::vector<uint8_t> owner(total, kNoOwner);
  tbb::parallel_for(tbb::blocked_range<int>(1, grid.dims.z - 1), [&](const tbb::blocked_range<int>& zr) {
    LabelVolume::Reader reader(body);
    for (int cz = zr.begin(); cz < zr.end(); ++cz)
      for (int cy = 1; cy < grid.dims.y - 1; ++cy)
        for (int cx = 1; cx < grid.dims.x - 1; ++cx) {
          bool any_body = false, any_bone = false, any_skin = false;
          const glm::ivec3 b0 = cell0 + glm::ivec3(cx, cy, cz) * r;
          for (int k = 0; k < r; ++k)
            for (int j = 0; j < r; ++j)
              for (int i = 0; i < r; ++i) {
                const uint8_t l = reader.at(b0 + glm::ivec3(i, j, k));
                if (l == 0) continue;
                any_body = true;
                any_bone |= is_bone_label(l);
                any_skin |= l == kSkinDry;
              }
          if (!any_body) continue;
          const size_t idx = grid.index(cx, cy, cz);
          grid.cls[idx] = any_skin ? kSkin : any_bone ? kBone : kBody;
          if (grid.cls[idx] == kBone) {
            // A bone voxel seeds its segment only within the segment's reach; farther ones (the pubic
            // bone under a hand resting on the groin, nearer to the finger stub than to the pelvis) are
            // owned by the propagation below, through the inside, from the nearest seed.
            const glm::dvec3 p = origin + vox * glm::dvec3(cx, cy, cz);
            const Segment& seg = segs[size_t(seed_segment(segs, p))];
            if (segment_distance(seg, p) <= seg.reach_mm) owner[idx] = uint8_t(seg.joint + 1);
          }
        }
  });
  propagate_owners(grid, owner);
  // Whatever no bone reached (a body part without labelled bone) takes the nearest segment.
  tbb::parallel_for(tbb::blocked_range<int>(1, grid.dims.z - 1), [&](const tbb::blocked_range<int>& zr) {
    for (int cz = zr.begin(); cz < zr.end(); ++cz)
      for (int cy = 1; cy < grid.dims.y - 1; ++cy)
        for (int cx = 1; cx < grid.dims.x - 1; ++cx) {
          const size_t idx = grid.index(cx, cy, cz);
          if (grid.cls[idx] == kAir || owner[idx] != kNoOwner) continue;
          const glm::dvec3 p = origin + vox * glm::dvec3(cx, cy, cz);
          owner[idx] = uint8_t(segs[size_t(nearest_segment(segs, p))].joint + 1);
        }
  });
  grid.cls.clear();
  grid.cls.shrink_to_fit();
  SliceStackGeometry geo{grid.dims.x, grid.dims.y, grid.dims.z, vox, origin};
  const size_t slice = size_t(grid.dims.x) * size_t(grid.dims.y);
  auto owners = LabelVolume::from_slices(geo, [&](int k, uint8_t* out) -> Status {
    std::copy_n(owner.data() + size_t(k) * slice, slice, out);
    return ok_status();
  });
  if (!owners) return fail(owners.error().code, "ownership field: ", owners.error().message);
  VolumeMetadata meta;
  meta.source = "ownership field (joint + 1) of " + body.metadata().source;
  meta.provenance = "sonovox OwnershipField::build, voxel " + std::to_string(vox) + " mm";
  owners->set_metadata(meta);
  auto impl = std::make_unique<Impl>();
  impl->skeleton = skeleton;
  impl->owners = std::move(owners).value();
  impl->geometry = joint_geometry(skeleton);
  return OwnershipField(std::move(impl));
}

OwnershipField::OwnershipField(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OwnershipField::OwnershipField(OwnershipField&&) noexcept = default;
OwnershipField& OwnershipField::operator=(OwnershipField&&) noexcept = default;
OwnershipField::~OwnershipField() = default;

const LabelVolume& OwnershipField::owners() const { return impl_->owners; }
const Skeleton& OwnershipField::skeleton() const { return impl_->skeleton; }

int OwnershipField::owner_at_world(const glm::dvec3& p_mm) const {
  const uint8_t v = impl_->owners.label_at_world(p_mm);
  return v == kNoOwner ? -1 : int(v) - 1;
}

JointWeights OwnershipField::weights_at(const glm::dvec3& p_mm) const {
  const int owner = owner_at_world(p_mm);
  if (owner < 0) return {};
  return weights_for_owner(owner, p_mm);
}

JointWeights OwnershipField::weights_for_owner(int owner_joint, const glm::dvec3& p_mm) const {
  SVX_CHECK(owner_joint >= 0 && size_t(owner_joint) < impl_->geometry.size(), "owner joint ", owner_joint,
            " out of range");
  return blend_weights(impl_->geometry, owner_joint, glm::vec3(p_mm));
}

}  // namespace sonovox
