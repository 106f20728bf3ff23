// Blend weights from an owner and the joint geometry (the C++ twin of shaders/rig_weights.glsl), the
// joint table the shaders read, and per-vertex weights of a skin mesh.
//
// Joint k's blend zone sits at its head, between its parent P and k: along k's bone axis a, the child's
// share is s = smooth((p - head) . a, r) (C1 smoothstep from 0 at -r to 1 at +r), faded to 0 radially
// (distance from the axis line between fade.x and fade.y) so that the trunk beside a shoulder is not
// pulled by the arm, and along the child's bone beyond the zone (t from fade.z = r to fade.w = 2r) so that
// the trunk beside the whole arm is not either. The two sides agree wherever f = 1: within the zone
// (t <= r) near the axis (rho <= fade.x), where the owner boundary at a joint lies. A point owned by k gives P the share (1 - s) f; a point owned by P gives k the share
// s f; at the owner boundary near the axis (f = 1) both sides therefore compute the same pair, and the
// weights are continuous across it. The owner keeps 1 - (sum of the other shares); at most four
// influences are kept (the largest) and renormalised.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <tbb/parallel_for.h>

#include "rig/rig_skin_internal.h"

namespace sonovox {
namespace rig_internal {

namespace sh = gpu::shader;

std::vector<sh::RigJointGpu> joint_geometry(const Skeleton& skeleton) {
  const std::vector<glm::dmat4> world = skeleton.rest_world();
  const int n = int(skeleton.joints.size());
  auto head = [&](int j) { return glm::dvec3(world[size_t(j)][3]); };
  std::vector<sh::RigJointGpu> table(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    sh::RigJointGpu& J = table[size_t(k)];
    J.skinning = J.inverse_skinning = J.dq_scale = glm::mat4(1.0f);
    J.dq_real = glm::vec4(0, 0, 0, 1);
    J.dq_dual = glm::vec4(0.0f);
    const int parent = skeleton.joints[size_t(k)].parent;
    const std::vector<int> kids = skeleton.children(k);
    glm::dvec3 axis(0.0);
    double len_own = 0.0;
    for (int c : kids) {
      const glm::dvec3 d = head(c) - head(k);
      const double l = glm::length(d);
      len_own += l / double(kids.size());
      if (l > 1e-9) axis += d / l;
    }
    const double len_parent = parent >= 0 ? glm::length(head(k) - head(parent)) : 0.0;
    if (glm::length(axis) < 1e-6) {
      axis = parent >= 0 && len_parent > 1e-9 ? (head(k) - head(parent)) / len_parent : glm::dvec3(0, 0, 1);
    }
    axis = glm::normalize(axis);
    if (kids.empty()) len_own = 0.5 * len_parent;
    double lmin = 0.0;
    for (double l : {len_own, len_parent})
      if (l > 1e-9) lmin = lmin > 0 ? std::min(lmin, l) : l;
    const double given = skeleton.joints[size_t(k)].radius_mm;
    const double r = given > 0 ? given : std::clamp(0.2 * lmin, 8.0, 60.0);
    J.head_radius = glm::vec4(glm::vec3(head(k)), float(r));
    J.axis = glm::vec4(glm::vec3(axis), 0.0f);
    J.fade = glm::vec4(float(1.5 * r), float(2.5 * r), float(r), float(2.0 * r));
    J.children = glm::uvec4(sh::kRigNoJoint);
    const size_t used = std::min<size_t>(kids.size(), sh::kRigMaxChildren);
    for (size_t c = 0; c < used; ++c) J.children[int(c)] = uint32_t(kids[c]);
    J.info = glm::uvec4(parent >= 0 ? uint32_t(parent) : sh::kRigNoJoint, uint32_t(used), 0u, 0u);
  }
  return table;
}

namespace {

// Written exactly as in rig_weights.glsl (float, same operation order).
float smooth_share(float x, float r) {
  const float t = std::clamp((x + r) / (2.0f * r), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}
float radial_keep(float rho, float e0, float e1) {
  const float t = std::clamp((rho - e0) / (e1 - e0), 0.0f, 1.0f);
  return 1.0f - t * t * (3.0f - 2.0f * t);
}
// Child share s and radial factor f of joint k's zone at p.
void zone(const sh::RigJointGpu& J, const glm::vec3& p, float& s, float& f) {
  const glm::vec3 d = p - glm::vec3(J.head_radius);
  const glm::vec3 a = glm::vec3(J.axis);
  const float t = glm::dot(d, a);
  const float rho = glm::length(d - t * a);
  s = smooth_share(t, J.head_radius.w);
  f = radial_keep(rho, J.fade.x, J.fade.y) * radial_keep(std::max(t, 0.0f), J.fade.z, J.fade.w);
}

}  // namespace

JointWeights blend_weights(const std::vector<sh::RigJointGpu>& table, int owner, const glm::vec3& p) {
  const sh::RigJointGpu& O = table[size_t(owner)];
  uint32_t cj[6];
  float cw[6];
  int n = 1;
  cj[0] = uint32_t(owner);
  float others = 0.0f;
  float s, f;
  if (O.info.x != sh::kRigNoJoint) {
    zone(O, p, s, f);
    cj[n] = O.info.x;
    cw[n] = (1.0f - s) * f;
    others += cw[n++];
  }
  for (uint32_t c = 0; c < O.info.y; ++c) {
    const uint32_t k = O.children[int(c)];
    zone(table[k], p, s, f);
    cj[n] = k;
    cw[n] = s * f;
    others += cw[n++];
  }
  if (others > 1.0f) {
    for (int i = 1; i < n; ++i) cw[i] /= others;
    cw[0] = 0.0f;
  } else {
    cw[0] = 1.0f - others;
  }
  // The four largest (first index wins ties), renormalised.
  JointWeights out;
  bool taken[6] = {false, false, false, false, false, false};
  float sum = 0.0f;
  for (int slot = 0; slot < 4; ++slot) {
    int best = -1;
    for (int i = 0; i < n; ++i)
      if (!taken[i] && cw[i] > 0.0f && (best < 0 || cw[i] > cw[best])) best = i;
    if (best < 0) break;
    taken[best] = true;
    out.joints[size_t(slot)] = uint16_t(cj[best]);
    out.weights[size_t(slot)] = cw[best];
    sum += cw[best];
    out.count = slot + 1;
  }
  for (int i = 0; i < out.count; ++i) out.weights[size_t(i)] /= sum;
  return out;
}

void quantize_weights(JointWeights& w) {
  int q[4] = {0, 0, 0, 0};
  int total = 0, top = 0;
  for (int i = 0; i < w.count; ++i) {
    q[i] = int(std::lround(double(w.weights[size_t(i)]) * 255.0));
    total += q[i];
    if (q[i] > q[top]) top = i;
  }
  if (w.count == 0) return;
  q[top] += 255 - total;  // the largest absorbs the rounding (stays >= 0: it is >= 255 / 4 before)
  JointWeights out;
  for (int i = 0; i < w.count; ++i) {
    if (q[i] <= 0) continue;
    out.joints[size_t(out.count)] = w.joints[size_t(i)];
    out.weights[size_t(out.count)] = float(q[i]) / 255.0f;
    ++out.count;
  }
  w = out;
}

}  // namespace rig_internal

using namespace rig_internal;

void rig_internal::set_pose(std::vector<gpu::shader::RigJointGpu>& table, const Deformation& deformation) {
  SVX_CHECK(deformation.skinning.size() == table.size(), "deformation has ", deformation.skinning.size(),
            " matrices for ", table.size(), " joints");
  for (size_t j = 0; j < table.size(); ++j) {
    const glm::dmat4& m = deformation.skinning[j];
    table[j].skinning = glm::mat4(m);
    table[j].inverse_skinning = glm::mat4(glm::inverse(m));
    const DqParts parts = decompose_for_dq(m);
    table[j].dq_scale = glm::mat4(glm::dmat4(parts.scale));
    const glm::dquat& r = parts.dq.real;
    const glm::dquat& d = parts.dq.dual;
    table[j].dq_real = glm::vec4(float(r.x), float(r.y), float(r.z), float(r.w));
    table[j].dq_dual = glm::vec4(float(d.x), float(d.y), float(d.z), float(d.w));
  }
}

std::vector<gpu::shader::RigJointGpu> rig_joint_table(const Skeleton& skeleton, const Deformation& deformation) {
  SVX_CHECK(deformation.skinning.size() == skeleton.joints.size(), "deformation has ",
            deformation.skinning.size(), " matrices for ", skeleton.joints.size(), " joints");
  std::vector<gpu::shader::RigJointGpu> table = joint_geometry(skeleton);
  set_pose(table, deformation);
  return table;
}

std::vector<gpu::shader::RigJointGpu> rig_joint_table(const OwnershipField& field, const Deformation& deformation) {
  return rig_joint_table(field.skeleton(), deformation);
}

namespace {

// The owner of the owned field voxel nearest to p within two voxels, -1 when there is none.
int nearest_owner(const OwnershipField& field, const glm::dvec3& p) {
  const LabelVolume& owners = field.owners();
  const glm::ivec3 c(glm::floor(owners.world_to_index(p) + 0.5));
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int dz = -2; dz <= 2; ++dz)
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const glm::ivec3 ijk = c + glm::ivec3(dx, dy, dz);
        const uint8_t v = owners.label_at(ijk);
        if (v == kNoOwner) continue;
        const double d = glm::length(owners.index_to_world(glm::dvec3(ijk)) - p);
        if (d < best_d) best_d = d, best = int(v) - 1;
      }
  return best;
}

}  // namespace

Result<SkinInfluences> skin_weights(const SurfaceMesh& skin, const OwnershipField& field) {
  const size_t n = skin.positions_mm.size();
  if (skin.normals.size() != n)
    return fail(ErrorCode::InvalidArgument, "skin_weights: ", n, " positions but ", skin.normals.size(), " normals");
  SkinInfluences out;
  out.joints.assign(n, glm::u16vec4(0));
  out.weights.assign(n, glm::vec4(0.0f));
  const double step = 0.5 * field.owners().voxel_mm();
  std::atomic<size_t> first_bad{n};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t v = range.begin(); v < range.end(); ++v) {
      const glm::dvec3 p(skin.positions_mm[v]);
      const glm::dvec3 nrm(skin.normals[v]);
      int owner = -1;
      for (int k = 0; k <= 4 && owner < 0; ++k) owner = field.owner_at_world(p - nrm * (step * k));
      if (owner < 0) owner = nearest_owner(field, p);  // thin parts, odd normals: the nearest owned voxel
      if (owner < 0) {
        size_t cur = first_bad.load();
        while (v < cur && !first_bad.compare_exchange_weak(cur, v)) {
        }
        continue;
      }
      JointWeights w = field.weights_for_owner(owner, p);
      quantize_weights(w);
      for (int i = 0; i < w.count; ++i) {
        out.joints[v][i] = w.joints[size_t(i)];
        out.weights[v][i] = w.weights[size_t(i)];
      }
    }
  });
  if (first_bad.load() < n) {
    const size_t v = first_bad.load();
    return fail(ErrorCode::InvalidArgument, "skin_weights: vertex ", v, " at (", skin.positions_mm[v].x, ", ",
                skin.positions_mm[v].y, ", ", skin.positions_mm[v].z,
                ") mm has no body voxel of the ownership field within two voxels inward");
  }
  return out;
}

}  // namespace sonovox
