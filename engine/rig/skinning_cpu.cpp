// CPU skinning, the reference of shaders/rig_skin.comp: breathing in the rest frame, then linear blend or
// dual-quaternion skinning.
//
// LBS: p' = (sum_j w_j M_j) b; normals by the cofactor of the blended 3x3 (det * inverse transpose, so no
// inverse is needed), renormalised. DQ (Kavan et al. 2007, "Skinning with dual quaternions"): each M_j is
// split into R_j S_j + t_j (Gram-Schmidt rotation; S_j = R_j^T A_j holds any scale, e.g. the seed's
// breathing bone scale); p' = DQ_blend(sum_j w_j S_j b) with the quaternions flipped into the pivot's
// hemisphere (antipodality) and normalised. Normals are not changed by the breathing field.
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <tbb/parallel_for.h>

#include "rig/rig_skin_internal.h"
#include "sonovox/rig/skinning.h"

namespace sonovox {
namespace rig_internal {

DqParts decompose_for_dq(const glm::dmat4& m) {
  const glm::dmat3 a(m);
  glm::dvec3 c0 = a[0], c1 = a[1];
  const double l0 = glm::length(c0);
  c0 = l0 > 1e-12 ? c0 / l0 : glm::dvec3(1, 0, 0);
  c1 -= glm::dot(c1, c0) * c0;
  const double l1 = glm::length(c1);
  c1 = l1 > 1e-12 ? c1 / l1 : glm::normalize(glm::cross(c0, std::abs(c0.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
  const glm::dmat3 r(c0, c1, glm::cross(c0, c1));
  DqParts out;
  out.dq.real = glm::normalize(glm::quat_cast(r));
  const glm::dvec3 t(m[3]);
  out.dq.dual = 0.5 * (glm::dquat(0.0, t.x, t.y, t.z) * out.dq.real);
  out.scale = glm::transpose(r) * a;
  return out;
}

glm::dvec3 dq_transform(const DualQuat& dq, const glm::dvec3& p) {
  const double n = glm::length(dq.real);
  const glm::dquat r = dq.real / n, d = dq.dual / n;
  const glm::dvec3 rv(r.x, r.y, r.z), dv(d.x, d.y, d.z);
  const glm::dvec3 rotated = p + 2.0 * glm::cross(rv, glm::cross(rv, p) + r.w * p);
  const glm::dvec3 t = 2.0 * (r.w * dv - d.w * rv + glm::cross(rv, dv));
  return rotated + t;
}

uint32_t pack_normal_oct(const glm::vec3& n_in) {
  glm::vec3 n = n_in / (std::abs(n_in.x) + std::abs(n_in.y) + std::abs(n_in.z) + 1e-30f);
  glm::vec2 e(n.x, n.y);
  if (n.z < 0.0f) {
    e = glm::vec2((1.0f - std::abs(n.y)) * (n.x >= 0.0f ? 1.0f : -1.0f),
                  (1.0f - std::abs(n.x)) * (n.y >= 0.0f ? 1.0f : -1.0f));
  }
  auto q = [](float v) { return uint32_t(uint16_t(int16_t(std::lround(std::clamp(v, -1.0f, 1.0f) * 32767.0f)))); };
  return q(e.x) | (q(e.y) << 16);
}

glm::vec3 unpack_normal_oct(uint32_t packed) {
  auto u = [](uint32_t bits) { return std::max(float(int16_t(uint16_t(bits))) / 32767.0f, -1.0f); };
  const glm::vec2 e(u(packed & 0xFFFFu), u(packed >> 16));
  glm::vec3 n(e.x, e.y, 1.0f - std::abs(e.x) - std::abs(e.y));
  const float t = std::max(-n.z, 0.0f);
  n.x += n.x >= 0.0f ? -t : t;
  n.y += n.y >= 0.0f ? -t : t;
  return glm::normalize(n);
}

}  // namespace rig_internal

using namespace rig_internal;

namespace {

glm::dmat3 cofactor(const glm::dmat3& a) {
  return glm::dmat3(glm::cross(a[1], a[2]), glm::cross(a[2], a[0]), glm::cross(a[0], a[1]));
}

struct Prepared {
  const Deformation* def;
  std::vector<DqParts> parts;  // per joint (DQ only)
};

Prepared prepare(const Deformation& def, SkinningMethod method) {
  Prepared p{&def, {}};
  if (method == SkinningMethod::DualQuaternion) {
    p.parts.reserve(def.skinning.size());
    for (const glm::dmat4& m : def.skinning) p.parts.push_back(decompose_for_dq(m));
  }
  return p;
}

// Skins one rest point and (optionally) its normal.
glm::dvec3 skin_one(const Prepared& prep, SkinningMethod method, const JointWeights& w, const glm::dvec3& q,
                    const glm::dvec3* normal, glm::dvec3* normal_out) {
  const Deformation& def = *prep.def;
  const glm::dvec3 b = def.breath.amount != 0.0 ? q + breath_offset(def.breath, q) : q;
  if (w.count == 0) {
    if (normal_out) *normal_out = *normal;
    return b;
  }
  if (method == SkinningMethod::LinearBlend) {
    glm::dmat4 m(0.0);
    for (int i = 0; i < w.count; ++i) m += double(w.weights[size_t(i)]) * def.skinning[w.joints[size_t(i)]];
    if (normal_out) *normal_out = glm::normalize(cofactor(glm::dmat3(m)) * *normal);
    return glm::dvec3(m * glm::dvec4(b, 1.0));
  }
  const glm::dquat pivot = prep.parts[w.joints[0]].dq.real;
  DualQuat sum{glm::dquat(0, 0, 0, 0), glm::dquat(0, 0, 0, 0)};
  glm::dmat3 s(0.0);
  for (int i = 0; i < w.count; ++i) {
    const DqParts& part = prep.parts[w.joints[size_t(i)]];
    const double wi = double(w.weights[size_t(i)]) * (glm::dot(part.dq.real, pivot) < 0.0 ? -1.0 : 1.0);
    sum.real += wi * part.dq.real;
    sum.dual += wi * part.dq.dual;
    s += double(w.weights[size_t(i)]) * part.scale;
  }
  if (normal_out) {
    const glm::dquat r = glm::normalize(sum.real);
    *normal_out = glm::normalize(r * glm::normalize(cofactor(s) * *normal));
  }
  return dq_transform(sum, s * b);
}

}  // namespace

JointWeights rig_internal::vertex_influence(const SkinInfluences& inf, size_t v) {
  JointWeights w;
  for (int i = 0; i < 4; ++i) {
    if (inf.weights[v][i] <= 0.0f) continue;
    w.joints[size_t(w.count)] = inf.joints[v][i];
    w.weights[size_t(w.count)] = inf.weights[v][i];
    ++w.count;
  }
  // The DQ pivot is the largest influence.
  for (int i = 1; i < w.count; ++i)
    if (w.weights[size_t(i)] > w.weights[0]) std::swap(w.weights[0], w.weights[size_t(i)]), std::swap(w.joints[0], w.joints[size_t(i)]);
  return w;
}

glm::dvec3 deform_point(const Deformation& deformation, const JointWeights& weights, const glm::dvec3& q_mm,
                        SkinningMethod method) {
  for (int i = 0; i < weights.count; ++i)
    SVX_CHECK(weights.joints[size_t(i)] < deformation.skinning.size(), "joint ", weights.joints[size_t(i)],
              " has no skinning matrix");
  JointWeights w = weights;
  for (int i = 1; i < w.count; ++i)
    if (w.weights[size_t(i)] > w.weights[0]) std::swap(w.weights[0], w.weights[size_t(i)]), std::swap(w.joints[0], w.joints[size_t(i)]);
  const Prepared prep = prepare(deformation, method);
  return skin_one(prep, method, w, q_mm, nullptr, nullptr);
}

PosedMesh skin_cpu(const SkinnedMesh& mesh, const Deformation& deformation, SkinningMethod method) {
  const size_t n = mesh.mesh.positions_mm.size();
  SVX_CHECK(mesh.influences.size() == n, mesh.influences.size(), " influences for ", n, " vertices");
  SVX_CHECK(mesh.mesh.normals.size() == n, mesh.mesh.normals.size(), " normals for ", n, " vertices");
  const Prepared prep = prepare(deformation, method);
  PosedMesh out;
  out.positions_mm.resize(n);
  out.normals.resize(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t v = range.begin(); v < range.end(); ++v) {
      const JointWeights w = vertex_influence(mesh.influences, v);
      for (int i = 0; i < w.count; ++i)
        SVX_CHECK(w.joints[size_t(i)] < deformation.skinning.size(), "vertex ", v, " uses joint ",
                  w.joints[size_t(i)], " without a skinning matrix");
      const glm::dvec3 nrm(mesh.mesh.normals[v]);
      glm::dvec3 nout;
      out.positions_mm[v] = glm::vec3(skin_one(prep, method, w, glm::dvec3(mesh.mesh.positions_mm[v]), &nrm, &nout));
      out.normals[v] = glm::vec3(nout);
    }
  });
  return out;
}

}  // namespace sonovox
