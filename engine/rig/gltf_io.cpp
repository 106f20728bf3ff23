// glTF 2.0 rigs through tinygltf (its implementation lives in engine/mesh/mesh_io.cpp). glTF is metres,
// +Y up, +Z forward; the body frame is mm, +x anterior, +y left, +z up: body = 1000 * (g.z, g.x, g.y).
#include "sonovox/rig/gltf_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "sonovox/atomic_file.h"
#include "rig_core_math.h"

namespace sonovox {

namespace {

using rig_core::finite;
using tinygltf::Value;

// ---- frames ---------------------------------------------------------------------------------------------

glm::dvec3 body_dir(const glm::dvec3& g) { return {g.z, g.x, g.y}; }
glm::dvec3 gltf_dir(const glm::dvec3& b) { return {b.y, b.z, b.x}; }
// body = C g (mm from metres); as 4x4 for matrices: M_body = C M_gltf C^-1.
glm::dmat4 body_from_gltf_matrix() {
  glm::dmat4 c(0.0);
  c[0] = {0, 1000, 0, 0};
  c[1] = {0, 0, 1000, 0};
  c[2] = {1000, 0, 0, 0};
  c[3] = {0, 0, 0, 1};
  return c;
}
glm::dmat4 to_body(const glm::dmat4& m) { return body_from_gltf_matrix() * m * glm::inverse(body_from_gltf_matrix()); }
glm::dmat4 to_gltf(const glm::dmat4& m) { return glm::inverse(body_from_gltf_matrix()) * m * body_from_gltf_matrix(); }

// ---- accessors ------------------------------------------------------------------------------------------

struct AccessorSpec {
  const char* what;                 // "POSITION", "inverseBindMatrices", ...
  int type;                         // TINYGLTF_TYPE_*
  std::vector<int> components;      // allowed component types
  bool allow_normalized_ints = false;
};

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "other";
  }
}

// Reads accessor `index` as doubles (count * components), validating type, component type, ranges and
// finiteness. Integer components are read as their values (or normalized to 0..1 when the accessor is).
Result<std::vector<double>> read_accessor(const tinygltf::Model& m, int index, const AccessorSpec& spec,
                                          const std::string& name, size_t* count_out) {
  if (index < 0 || size_t(index) >= m.accessors.size()) {
    return fail(ErrorCode::InvalidArgument, name, ": ", spec.what, " refers to accessor ", index, ", which does not exist (",
                m.accessors.size(), " accessors)");
  }
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  const std::string where = name + ": accessor " + std::to_string(index) + " (" + spec.what + ")";
  if (a.type != spec.type) {
    return fail(ErrorCode::InvalidArgument, where, " has type ", type_name(a.type), ", expected ", type_name(spec.type));
  }
  if (std::find(spec.components.begin(), spec.components.end(), a.componentType) == spec.components.end()) {
    return fail(ErrorCode::InvalidArgument, where, " has component type ", a.componentType, ", which is not allowed here");
  }
  const bool is_float = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
  if (!is_float && a.normalized && !spec.allow_normalized_ints) {
    return fail(ErrorCode::InvalidArgument, where, " is normalized, which is not allowed here");
  }
  if (a.sparse.isSparse) return fail(ErrorCode::Unsupported, where, " is sparse (not supported)");
  if (a.bufferView < 0 || size_t(a.bufferView) >= m.bufferViews.size()) {
    return fail(ErrorCode::InvalidArgument, where, " refers to bufferView ", a.bufferView, ", which does not exist");
  }
  const tinygltf::BufferView& view = m.bufferViews[size_t(a.bufferView)];
  if (view.buffer < 0 || size_t(view.buffer) >= m.buffers.size()) {
    return fail(ErrorCode::InvalidArgument, name, ": bufferView ", a.bufferView, " refers to buffer ", view.buffer,
                ", which does not exist");
  }
  const std::vector<unsigned char>& data = m.buffers[size_t(view.buffer)].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
    return fail(ErrorCode::InvalidArgument, name, ": bufferView ", a.bufferView, " (offset ", view.byteOffset, ", length ",
                view.byteLength, ") reaches past the end of buffer ", view.buffer, " (", data.size(), " bytes)");
  }
  const int comps = tinygltf::GetNumComponentsInType(uint32_t(a.type));
  const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  if (comps <= 0 || csize <= 0) return fail(ErrorCode::InvalidArgument, where, " has an unknown type");
  const size_t elem = size_t(comps) * size_t(csize);
  const size_t stride = view.byteStride ? view.byteStride : elem;
  if (stride < elem) return fail(ErrorCode::InvalidArgument, where, ": bufferView stride ", stride, " is below the element size ", elem);
  if (a.count > 0 && (a.byteOffset > view.byteLength ||
                      (view.byteLength - a.byteOffset < elem) ||
                      (a.count - 1) > (view.byteLength - a.byteOffset - elem) / stride)) {
    return fail(ErrorCode::InvalidArgument, where, " (", a.count, " elements at offset ", a.byteOffset,
                ") reads past the end of bufferView ", a.bufferView, " (", view.byteLength, " bytes)");
  }
  std::vector<double> out(a.count * size_t(comps));
  const unsigned char* base = data.data() + view.byteOffset + a.byteOffset;
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* e = base + i * stride;
    for (int c = 0; c < comps; ++c) {
      const unsigned char* p = e + size_t(c) * size_t(csize);
      double v = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); v = f; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = *p; if (a.normalized) v /= 255.0; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, p, 2); v = s; if (a.normalized) v /= 65535.0; break; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t s; std::memcpy(&s, p, 4); v = s; break; }
        case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t s; std::memcpy(&s, p, 1); v = s; break; }
        case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t s; std::memcpy(&s, p, 2); v = s; break; }
        default: return fail(ErrorCode::InvalidArgument, where, " has component type ", a.componentType);
      }
      if (!std::isfinite(v)) {
        return fail(ErrorCode::InvalidArgument, where, ": element ", i, " component ", c, " is not finite");
      }
      out[i * size_t(comps) + size_t(c)] = v;
    }
  }
  if (count_out) *count_out = a.count;
  return out;
}

// ---- extras ---------------------------------------------------------------------------------------------

Result<double> extra_number(const Value& obj, const std::string& key, const std::string& where) {
  const Value& v = obj.Get(key);
  if (!v.IsNumber()) return fail(ErrorCode::InvalidArgument, where, ".", key, ": expected a number");
  const double x = v.GetNumberAsDouble();
  if (!std::isfinite(x)) return fail(ErrorCode::InvalidArgument, where, ".", key, " is not finite");
  return x;
}

Result<glm::dvec3> extra_vec3(const Value& obj, const std::string& key, const std::string& where) {
  const Value& v = obj.Get(key);
  if (!v.IsArray() || v.ArrayLen() != 3) return fail(ErrorCode::InvalidArgument, where, ".", key, ": expected 3 numbers");
  glm::dvec3 out;
  for (int i = 0; i < 3; ++i) {
    const Value& e = v.Get(i);
    if (!e.IsNumber() || !std::isfinite(e.GetNumberAsDouble())) {
      return fail(ErrorCode::InvalidArgument, where, ".", key, "[", i, "]: expected a finite number");
    }
    out[i] = e.GetNumberAsDouble();
  }
  return out;
}

Value vec3_value(const glm::dvec3& v) { return Value(Value::Array{Value(v.x), Value(v.y), Value(v.z)}); }

Status read_joint_extras(const tinygltf::Node& node, int node_index, Joint& j) {
  if (!node.extras.IsObject() || !node.extras.Has("sonovox_joint")) return ok_status();
  const std::string where = "node " + std::to_string(node_index) + " ('" + node.name + "') extras.sonovox_joint";
  const Value& x = node.extras.Get("sonovox_joint");
  if (!x.IsObject()) return fail(ErrorCode::InvalidArgument, where, ": expected an object");
  for (const std::string& k : x.Keys()) {
    if (k != "limits" && k != "radius_mm") return fail(ErrorCode::InvalidArgument, where, ": unknown key '", k, "'");
  }
  if (x.Has("radius_mm")) {
    auto r = extra_number(x, "radius_mm", where);
    if (!r) return r.error();
    if (*r < 0) return fail(ErrorCode::InvalidArgument, where, ".radius_mm is negative");
    j.radius_mm = *r;
  }
  if (x.Has("limits")) {
    const Value& l = x.Get("limits");
    const std::string lw = where + ".limits";
    if (!l.IsObject()) return fail(ErrorCode::InvalidArgument, lw, ": expected an object");
    auto lo = extra_vec3(l, "min_deg", lw);
    if (!lo) return lo.error();
    auto hi = extra_vec3(l, "max_deg", lw);
    if (!hi) return hi.error();
    j.limits.enabled = true;
    j.limits.min_deg = *lo;
    j.limits.max_deg = *hi;
  }
  return ok_status();
}

// The numeric fields of extras.sonovox_breathing, read and written through one table.
constexpr std::pair<const char*, double BreathingDesc::*> kBreathingNumbers[] = {
    {"period_s", &BreathingDesc::period_s},
    {"chest_scale", &BreathingDesc::chest_scale},
    {"organ_shift_mm", &BreathingDesc::organ_shift_mm},
    {"chest_expansion_mm", &BreathingDesc::chest_expansion_mm},
    {"diaphragm_z_mm", &BreathingDesc::diaphragm_z_mm},
    {"pelvis_z_mm", &BreathingDesc::pelvis_z_mm},
    {"top_z_mm", &BreathingDesc::top_z_mm},
    {"trunk_center_x_mm", &BreathingDesc::trunk_center_x_mm},
    {"trunk_center_y_mm", &BreathingDesc::trunk_center_y_mm},
    {"trunk_half_depth_mm", &BreathingDesc::trunk_half_depth_mm},
    {"trunk_half_width_mm", &BreathingDesc::trunk_half_width_mm}};

Status read_breathing(const Value& extras, const std::string& where_skin, BreathingDesc& b) {
  if (!extras.IsObject() || !extras.Has("sonovox_breathing")) return ok_status();
  const Value& x = extras.Get("sonovox_breathing");
  const std::string where = where_skin + " extras.sonovox_breathing";
  if (!x.IsObject()) return fail(ErrorCode::InvalidArgument, where, ": expected an object");
  for (const std::string& k : x.Keys()) {
    if (k == "chest_joint") {
      if (!x.Get(k).IsString()) return fail(ErrorCode::InvalidArgument, where, ".chest_joint: expected a string");
      b.chest_joint = x.Get(k).Get<std::string>();
      continue;
    }
    const auto* it = std::find_if(std::begin(kBreathingNumbers), std::end(kBreathingNumbers),
                                  [&](const auto& f) { return k == f.first; });
    if (it == std::end(kBreathingNumbers)) return fail(ErrorCode::InvalidArgument, where, ": unknown key '", k, "'");
    auto v = extra_number(x, k, where);
    if (!v) return v.error();
    b.*(it->second) = *v;
  }
  if (!(b.period_s > 0)) return fail(ErrorCode::InvalidArgument, where, ".period_s must be > 0");
  return ok_status();
}

Value breathing_value(const BreathingDesc& b) {
  Value::Object o;
  o["chest_joint"] = Value(b.chest_joint);
  for (const auto& [name, field] : kBreathingNumbers) o[name] = Value(b.*field);
  return Value(Value::Object{{"sonovox_breathing", Value(o)}});
}

// ---- nodes ----------------------------------------------------------------------------------------------

struct Trs {
  glm::dvec3 t{0.0};
  glm::dquat r{1, 0, 0, 0};
  glm::dvec3 s{1.0};
};

// A node's local transform in glTF units (matrix decomposed; shear, reflection and projection refused).
Result<Trs> node_trs(const tinygltf::Node& n, int index, const std::string& name) {
  const std::string where = name + ": node " + std::to_string(index) + " ('" + n.name + "')";
  Trs out;
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) return fail(ErrorCode::InvalidArgument, where, ": matrix must have 16 numbers");
    glm::dmat4 m;
    for (int i = 0; i < 16; ++i) {
      if (!std::isfinite(n.matrix[size_t(i)])) return fail(ErrorCode::InvalidArgument, where, ": matrix element ", i, " is not finite");
      m[i / 4][i % 4] = n.matrix[size_t(i)];
    }
    if (std::abs(m[0][3]) + std::abs(m[1][3]) + std::abs(m[2][3]) + std::abs(m[3][3] - 1) > 1e-9) {
      return fail(ErrorCode::InvalidArgument, where, ": matrix has a projective part");
    }
    out.t = glm::dvec3(m[3]);
    glm::dmat3 r;
    for (int c = 0; c < 3; ++c) {
      out.s[c] = glm::length(glm::dvec3(m[c]));
      if (!(out.s[c] > 1e-12)) return fail(ErrorCode::InvalidArgument, where, ": matrix is singular");
      r[c] = glm::dvec3(m[c]) / out.s[c];
    }
    const glm::dmat3 e = glm::transpose(r) * r;
    double err = 0;
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) err = std::max(err, std::abs(e[c][k] - (c == k ? 1.0 : 0.0)));
    if (err > 1e-5 || glm::determinant(r) < 0) {
      return fail(ErrorCode::InvalidArgument, where, ": matrix has shear or a reflection (not a TRS transform)");
    }
    out.r = glm::normalize(glm::quat_cast(r));
    return out;
  }
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) return fail(ErrorCode::InvalidArgument, where, ": translation must have 3 numbers");
    out.t = {n.translation[0], n.translation[1], n.translation[2]};
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) return fail(ErrorCode::InvalidArgument, where, ": rotation must have 4 numbers");
    out.r = glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF: x, y, z, w
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) return fail(ErrorCode::InvalidArgument, where, ": scale must have 3 numbers");
    out.s = {n.scale[0], n.scale[1], n.scale[2]};
  }
  if (!finite(out.t) || !finite(out.r) || !finite(out.s)) {
    return fail(ErrorCode::InvalidArgument, where, ": translation, rotation or scale is not finite");
  }
  if (std::abs(glm::length(out.r) - 1.0) > 1e-3) {
    return fail(ErrorCode::InvalidArgument, where, ": rotation is not a unit quaternion (length ", glm::length(out.r), ")");
  }
  out.r = glm::normalize(out.r);
  if (!(out.s.x > 0 && out.s.y > 0 && out.s.z > 0)) return fail(ErrorCode::InvalidArgument, where, ": scale must be positive");
  return out;
}

bool is_identity(const Trs& t) {
  return glm::length(t.t) < 1e-12 && std::abs(std::abs(t.r.w) - 1.0) < 1e-12 && glm::length(t.s - 1.0) < 1e-12;
}

// ---- the mesh -------------------------------------------------------------------------------------------

Status read_skin_mesh(const tinygltf::Model& m, const std::string& name, int mesh_index, const std::vector<int>& new_index,
                      SkinnedMesh& out) {
  const tinygltf::Mesh& mesh = m.meshes[size_t(mesh_index)];
  const tinygltf::Primitive* prim = nullptr;
  int prim_index = -1;
  for (size_t i = 0; i < mesh.primitives.size(); ++i) {
    const auto& a = mesh.primitives[i].attributes;
    if (a.count("JOINTS_0") && a.count("WEIGHTS_0")) {
      prim = &mesh.primitives[i];
      prim_index = int(i);
      break;
    }
  }
  const std::string where = name + ": mesh " + std::to_string(mesh_index);
  if (!prim) return fail(ErrorCode::InvalidArgument, where, " has no primitive with JOINTS_0 and WEIGHTS_0");
  if (prim->mode != -1 && prim->mode != TINYGLTF_MODE_TRIANGLES) {
    return fail(ErrorCode::Unsupported, where, " primitive ", prim_index, " has mode ", prim->mode, " (only triangles)");
  }
  auto attr = [&](const char* key) { auto it = prim->attributes.find(key); return it == prim->attributes.end() ? -1 : it->second; };
  if (attr("POSITION") < 0) return fail(ErrorCode::InvalidArgument, where, " primitive ", prim_index, " has no POSITION");
  size_t nv = 0, n2 = 0;
  auto pos = read_accessor(m, attr("POSITION"), {"POSITION", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT}}, name, &nv);
  if (!pos) return pos.error();
  auto check_count = [&](const char* what, int acc, size_t count) -> Status {
    if (count != nv) {
      return fail(ErrorCode::InvalidArgument, name, ": accessor ", acc, " (", what, ") has ", count, " elements but POSITION has ", nv);
    }
    return ok_status();
  };
  std::vector<double> nrm;
  if (attr("NORMAL") >= 0) {
    auto r = read_accessor(m, attr("NORMAL"), {"NORMAL", TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT}}, name, &n2);
    if (!r) return r.error();
    if (Status st = check_count("NORMAL", attr("NORMAL"), n2); !st) return st;
    nrm = std::move(r).value();
  }
  auto joints = read_accessor(m, attr("JOINTS_0"), {"JOINTS_0", TINYGLTF_TYPE_VEC4,
      {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT}}, name, &n2);
  if (!joints) return joints.error();
  if (Status st = check_count("JOINTS_0", attr("JOINTS_0"), n2); !st) return st;
  auto weights = read_accessor(m, attr("WEIGHTS_0"), {"WEIGHTS_0", TINYGLTF_TYPE_VEC4,
      {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT}, true},
      name, &n2);
  if (!weights) return weights.error();
  if (Status st = check_count("WEIGHTS_0", attr("WEIGHTS_0"), n2); !st) return st;
  std::vector<uint32_t> indices;
  if (prim->indices >= 0) {
    size_t ni = 0;
    auto idx = read_accessor(m, prim->indices, {"indices", TINYGLTF_TYPE_SCALAR, {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT}}, name, &ni);
    if (!idx) return idx.error();
    if (ni % 3) return fail(ErrorCode::InvalidArgument, name, ": accessor ", prim->indices, " (indices) has ", ni, " indices, not a multiple of 3");
    indices.resize(ni);
    for (size_t i = 0; i < ni; ++i) {
      if ((*idx)[i] >= double(nv)) {
        return fail(ErrorCode::InvalidArgument, name, ": accessor ", prim->indices, " (indices): index ", i, " is ",
                    uint64_t((*idx)[i]), ", out of range for ", nv, " vertices");
      }
      indices[i] = uint32_t((*idx)[i]);
    }
  } else {
    if (nv % 3) return fail(ErrorCode::InvalidArgument, where, ": non-indexed triangles need a multiple of 3 vertices");
    indices.resize(nv);
    for (size_t i = 0; i < nv; ++i) indices[i] = uint32_t(i);
  }
  const size_t joint_count = new_index.size();
  SurfaceMesh& sm = out.mesh;
  sm.label = kSkinLayer;
  sm.name = mesh.name.empty() ? "skin" : mesh.name;
  sm.positions_mm.resize(nv);
  sm.normals.resize(nv);
  out.influences.joints.resize(nv);
  out.influences.weights.resize(nv);
  for (size_t v = 0; v < nv; ++v) {
    const double* p = &(*pos)[3 * v];
    sm.positions_mm[v] = glm::vec3(1000.0 * body_dir({p[0], p[1], p[2]}));
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      const double w = (*weights)[4 * v + size_t(k)];
      const double j = (*joints)[4 * v + size_t(k)];
      if (w < 0) return fail(ErrorCode::InvalidArgument, name, ": accessor ", attr("WEIGHTS_0"), " (WEIGHTS_0): vertex ", v, " has a negative weight");
      if (j >= double(joint_count)) {
        return fail(ErrorCode::InvalidArgument, name, ": accessor ", attr("JOINTS_0"), " (JOINTS_0): vertex ", v, " uses joint ",
                    uint64_t(j), ", but the skin has ", joint_count, " joints");
      }
      sum += w;
      out.influences.joints[v][k] = uint16_t(new_index[size_t(j)]);
      out.influences.weights[v][k] = float(w);
    }
    if (std::abs(sum - 1.0) > 1e-3) {
      return fail(ErrorCode::InvalidArgument, name, ": accessor ", attr("WEIGHTS_0"), " (WEIGHTS_0): vertex ", v,
                  " weights sum to ", sum, ", not 1");
    }
  }
  if (!nrm.empty()) {
    for (size_t v = 0; v < nv; ++v) sm.normals[v] = glm::vec3(body_dir({nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]}));
  } else {  // area-weighted face normals
    std::vector<glm::dvec3> acc(nv, glm::dvec3(0.0));
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
      const glm::dvec3 a(sm.positions_mm[indices[t]]), b(sm.positions_mm[indices[t + 1]]), c(sm.positions_mm[indices[t + 2]]);
      const glm::dvec3 n = glm::cross(b - a, c - a);
      for (int k = 0; k < 3; ++k) acc[indices[t + size_t(k)]] += n;
    }
    for (size_t v = 0; v < nv; ++v) {
      const double l = glm::length(acc[v]);
      sm.normals[v] = l > 0 ? glm::vec3(acc[v] / l) : glm::vec3(0, 0, 1);
    }
  }
  sm.indices = std::move(indices);
  return ok_status();
}

// ---- the model -> Rig -----------------------------------------------------------------------------------

Result<Rig> rig_from_model(const tinygltf::Model& m, const std::string& name) {
  if (m.skins.empty()) return fail(ErrorCode::InvalidArgument, name, ": the glTF has no skin (a rig needs skins[0])");
  const tinygltf::Skin& skin = m.skins[0];
  const size_t nn = m.nodes.size();
  if (skin.joints.empty()) return fail(ErrorCode::InvalidArgument, name, ": skin 0 has no joints");
  if (skin.joints.size() > size_t(kMaxJoints)) {
    return fail(ErrorCode::InvalidArgument, name, ": skin 0 has ", skin.joints.size(), " joints; at most ", kMaxJoints);
  }
  // Node hierarchy: one parent per node, no cycles.
  std::vector<int> parent(nn, -1);
  for (size_t i = 0; i < nn; ++i) {
    for (int c : m.nodes[i].children) {
      if (c < 0 || size_t(c) >= nn) return fail(ErrorCode::InvalidArgument, name, ": node ", i, " has child ", c, ", which does not exist");
      if (c == int(i)) return fail(ErrorCode::InvalidArgument, name, ": node ", i, " is its own child (cycle)");
      if (parent[size_t(c)] >= 0) {
        return fail(ErrorCode::InvalidArgument, name, ": node ", c, " has two parents (nodes ", parent[size_t(c)], " and ", i, ")");
      }
      parent[size_t(c)] = int(i);
    }
  }
  for (size_t i = 0; i < nn; ++i) {
    size_t steps = 0;
    for (int p = parent[i]; p >= 0; p = parent[size_t(p)]) {
      if (++steps > nn) return fail(ErrorCode::InvalidArgument, name, ": the node hierarchy has a cycle through node ", i);
    }
  }
  // Skin joints -> node, and node -> skin joint.
  std::map<int, int> joint_of_node;
  for (size_t k = 0; k < skin.joints.size(); ++k) {
    const int n = skin.joints[k];
    if (n < 0 || size_t(n) >= nn) return fail(ErrorCode::InvalidArgument, name, ": skin 0 joint ", k, " is node ", n, ", which does not exist");
    if (!joint_of_node.emplace(n, int(k)).second) {
      return fail(ErrorCode::InvalidArgument, name, ": skin 0 lists node ", n, " twice (joints ", joint_of_node[n], " and ", k, ")");
    }
  }
  // The joint parent of each joint: its node's parent when that is a joint; exactly one root.
  std::vector<int> jparent(skin.joints.size(), -1);
  int root = -1;
  for (size_t k = 0; k < skin.joints.size(); ++k) {
    const int p = parent[size_t(skin.joints[k])];
    auto it = p >= 0 ? joint_of_node.find(p) : joint_of_node.end();
    if (it != joint_of_node.end()) {
      jparent[k] = it->second;
    } else if (root < 0) {
      root = int(k);
    } else {
      return fail(ErrorCode::InvalidArgument, name, ": skin 0 has two skeleton roots: joints ", root, " (node ",
                  skin.joints[size_t(root)], ") and ", k, " (node ", skin.joints[k], ") have no joint parent");
    }
  }
  if (root < 0) return fail(ErrorCode::InvalidArgument, name, ": skin 0 has no skeleton root (the joints form a cycle)");
  for (int p = parent[size_t(skin.joints[size_t(root)])]; p >= 0; p = parent[size_t(p)]) {
    auto t = node_trs(m.nodes[size_t(p)], p, name);
    if (!t) return t.error();
    if (!is_identity(*t)) {
      return fail(ErrorCode::Unsupported, name, ": node ", p, " ('", m.nodes[size_t(p)].name,
                  "'), above the skeleton root, has a non-identity transform (not supported)");
    }
  }
  // Parents before children: the skin's own order when it already has them so (what save_rig writes),
  // else depth-first from the root in the nodes' child order.
  std::vector<int> order, new_index(skin.joints.size(), -1);
  bool sorted = root == 0;
  for (size_t k = 1; k < skin.joints.size() && sorted; ++k) sorted = jparent[k] >= 0 && jparent[k] < int(k);
  std::vector<int> stack;
  if (sorted) {
    for (size_t k = 0; k < skin.joints.size(); ++k) new_index[k] = int(k), order.push_back(int(k));
  } else {
    stack.push_back(root);
  }
  while (!stack.empty()) {
    const int k = stack.back();
    stack.pop_back();
    new_index[size_t(k)] = int(order.size());
    order.push_back(k);
    const auto& kids = m.nodes[size_t(skin.joints[size_t(k)])].children;
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) {
      auto jt = joint_of_node.find(*it);
      if (jt != joint_of_node.end()) stack.push_back(jt->second);
    }
  }
  if (order.size() != skin.joints.size()) {
    return fail(ErrorCode::InvalidArgument, name, ": skin 0 joints are not all connected to the root");
  }
  Rig rig;
  rig.source = name;
  rig.name = skin.name.empty() ? name : skin.name;
  std::vector<double> ibm;
  if (skin.inverseBindMatrices >= 0) {
    size_t count = 0;
    auto r = read_accessor(m, skin.inverseBindMatrices, {"inverseBindMatrices", TINYGLTF_TYPE_MAT4, {TINYGLTF_COMPONENT_TYPE_FLOAT}},
                           name, &count);
    if (!r) return r.error();
    if (count != skin.joints.size()) {
      return fail(ErrorCode::InvalidArgument, name, ": accessor ", skin.inverseBindMatrices, " (inverseBindMatrices) has ", count,
                  " matrices for ", skin.joints.size(), " joints");
    }
    ibm = std::move(r).value();
  }
  for (size_t i = 0; i < order.size(); ++i) {
    const int k = order[i];
    const int node_index = skin.joints[size_t(k)];
    const tinygltf::Node& node = m.nodes[size_t(node_index)];
    auto t = node_trs(node, node_index, name);
    if (!t) return t.error();
    Joint j;
    j.name = node.name;
    if (j.name.empty()) return fail(ErrorCode::InvalidArgument, name, ": node ", node_index, " (skin joint ", k, ") has no name");
    j.parent = jparent[size_t(k)] < 0 ? -1 : new_index[size_t(jparent[size_t(k)])];
    j.rest_translation = 1000.0 * body_dir(t->t);
    j.rest_rotation = glm::dquat(t->r.w, body_dir({t->r.x, t->r.y, t->r.z}));
    j.rest_scale = body_dir(t->s);
    SVX_TRY(read_joint_extras(node, node_index, j));
    if (!ibm.empty()) {
      glm::dmat4 g;
      for (int e = 0; e < 16; ++e) g[e / 4][e % 4] = ibm[size_t(k) * 16 + size_t(e)];
      j.inverse_bind = to_body(g);
    }
    rig.skeleton.joints.push_back(j);
  }
  // Without inverse bind matrices the rest pose is the bind pose.
  const std::vector<glm::dmat4> world = rig.skeleton.rest_world();
  if (ibm.empty()) {
    for (size_t i = 0; i < world.size(); ++i) rig.skeleton.joints[i].inverse_bind = glm::inverse(world[i]);
  }
  if (Status st = rig.skeleton.validate(); !st) {
    // Name the skin joint / node too.
    return fail(ErrorCode::InvalidArgument, name, ": ", st.error().message);
  }
  // The stored matrices are float: keep the exact inverse of the (double) rest transforms once they agree.
  for (size_t i = 0; i < world.size(); ++i) rig.skeleton.joints[i].inverse_bind = glm::inverse(world[i]);
  // The breathing description: skin 0's extras, or the root joint node's (what save_rig writes).
  const int root_node = skin.joints[size_t(order[0])];
  if (skin.extras.IsObject() && skin.extras.Has("sonovox_breathing")) {
    SVX_TRY(read_breathing(skin.extras, name + ": skin 0", rig.breathing));
  } else if (Status st = read_breathing(m.nodes[size_t(root_node)].extras, name + ": node " + std::to_string(root_node),
                                        rig.breathing);
             !st) {
    return st.error();
  }
  // The skinned mesh: the first node that uses skin 0 with a mesh.
  for (size_t i = 0; i < nn; ++i) {
    const tinygltf::Node& node = m.nodes[i];
    if (node.skin != 0 || node.mesh < 0) continue;
    if (size_t(node.mesh) >= m.meshes.size()) {
      return fail(ErrorCode::InvalidArgument, name, ": node ", i, " refers to mesh ", node.mesh, ", which does not exist");
    }
    SkinnedMesh sm;
    SVX_TRY(read_skin_mesh(m, name, node.mesh, new_index, sm));
    rig.skin = std::move(sm);
    break;
  }
  return rig;
}

// No file access from memory: external URIs are refused.
bool no_file_exists(const std::string&, void*) { return false; }
std::string no_expand(const std::string& p, void*) { return p; }
bool no_read(std::vector<unsigned char>*, std::string* err, const std::string& path, void*) {
  if (err) *err += "external file '" + path + "' refused (rigs from memory must embed their buffers)";
  return false;
}
bool no_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing files is not allowed here";
  return false;
}

std::string lower_ext(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string e = dot == std::string::npos ? "" : path.substr(dot);
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

Result<Rig> finish_load(bool ok, const tinygltf::Model& model, const std::string& err, const std::string& name) {
  if (!ok) {
    std::string e = err;
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    return fail(ErrorCode::InvalidArgument, name, ": not a valid glTF: ", e.empty() ? "tinygltf refused it" : e);
  }
  return rig_from_model(model, name);
}

// ---- Rig -> model ---------------------------------------------------------------------------------------

template <class T>
size_t append(std::vector<unsigned char>& buf, const T* data, size_t n) {
  const size_t off = buf.size();
  buf.resize(off + n * sizeof(T));
  if (n) std::memcpy(buf.data() + off, data, n * sizeof(T));
  while (buf.size() % 4) buf.push_back(0);
  return off;
}

int add_accessor(tinygltf::Model& m, size_t offset, size_t bytes, int target, int component, int type, size_t count) {
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = offset;
  v.byteLength = bytes;
  if (target) v.target = target;
  m.bufferViews.push_back(v);
  tinygltf::Accessor a;
  a.bufferView = int(m.bufferViews.size() - 1);
  a.componentType = component;
  a.type = type;
  a.count = count;
  m.accessors.push_back(a);
  return int(m.accessors.size() - 1);
}

Result<tinygltf::Model> model_from_rig(const Rig& rig) {
  if (Status st = rig.skeleton.validate(); !st) return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': ", st.error().message);
  const Skeleton& sk = rig.skeleton;
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "sonovox";
  m.buffers.resize(1);
  auto& buf = m.buffers[0].data;
  const size_t n = sk.joints.size();
  m.nodes.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Joint& j = sk.joints[i];
    tinygltf::Node& node = m.nodes[i];
    node.name = j.name;
    const glm::dvec3 t = gltf_dir(j.rest_translation) / 1000.0;
    node.translation = {t.x, t.y, t.z};
    const glm::dvec3 qv = gltf_dir({j.rest_rotation.x, j.rest_rotation.y, j.rest_rotation.z});
    if (std::abs(std::abs(j.rest_rotation.w) - 1.0) > 0) node.rotation = {qv.x, qv.y, qv.z, j.rest_rotation.w};
    const glm::dvec3 s = gltf_dir(j.rest_scale);
    if (s != glm::dvec3(1.0)) node.scale = {s.x, s.y, s.z};
    Value::Object x;
    if (j.limits.enabled) {
      x["limits"] = Value(Value::Object{{"min_deg", vec3_value(j.limits.min_deg)}, {"max_deg", vec3_value(j.limits.max_deg)}});
    }
    x["radius_mm"] = Value(j.radius_mm);
    node.extras = Value(Value::Object{{"sonovox_joint", Value(x)}});
    if (j.parent >= 0) m.nodes[size_t(j.parent)].children.push_back(int(i));
  }
  std::vector<float> ibm(n * 16);
  for (size_t i = 0; i < n; ++i) {
    const glm::dmat4 g = to_gltf(sk.joints[i].inverse_bind);
    for (int e = 0; e < 16; ++e) ibm[i * 16 + size_t(e)] = float(g[e / 4][e % 4]);
  }
  const size_t ibm_off = append(buf, ibm.data(), ibm.size());
  tinygltf::Skin skin;
  skin.name = rig.name;
  skin.inverseBindMatrices = add_accessor(m, ibm_off, ibm.size() * 4, 0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, n);
  skin.skeleton = 0;
  for (size_t i = 0; i < n; ++i) skin.joints.push_back(int(i));
  skin.extras = breathing_value(rig.breathing);  // tinygltf 2.7 does not write skin extras: also on the root
  m.nodes[0].extras.Get<Value::Object>()["sonovox_breathing"] = breathing_value(rig.breathing).Get("sonovox_breathing");
  m.skins.push_back(skin);
  tinygltf::Scene scene;
  scene.name = rig.name;
  scene.nodes.push_back(0);
  if (rig.skin) {
    const SkinnedMesh& sm = *rig.skin;
    const size_t nv = sm.mesh.positions_mm.size();
    if (sm.mesh.normals.size() != nv || sm.influences.joints.size() != nv || sm.influences.weights.size() != nv) {
      return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': skin mesh has ", nv, " positions but ", sm.mesh.normals.size(),
                  " normals and ", sm.influences.size(), " influences");
    }
    std::vector<float> pos(nv * 3), nrm(nv * 3);
    glm::dvec3 lo(1e300), hi(-1e300);
    for (size_t v = 0; v < nv; ++v) {
      const glm::dvec3 p = gltf_dir(glm::dvec3(sm.mesh.positions_mm[v])) / 1000.0;
      const glm::dvec3 q = gltf_dir(glm::dvec3(sm.mesh.normals[v]));
      for (int c = 0; c < 3; ++c) {
        pos[v * 3 + size_t(c)] = float(p[c]);
        nrm[v * 3 + size_t(c)] = float(q[c]);
        lo[c] = std::min(lo[c], double(pos[v * 3 + size_t(c)]));
        hi[c] = std::max(hi[c], double(pos[v * 3 + size_t(c)]));
      }
      for (int k = 0; k < 4; ++k) {
        if (sm.influences.joints[v][k] >= n) {
          return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': skin vertex ", v, " uses joint ",
                      sm.influences.joints[v][k], " of ", n);
        }
      }
    }
    for (uint32_t i : sm.mesh.indices) {
      if (i >= nv) return fail(ErrorCode::InvalidArgument, "rig '", rig.name, "': skin index ", i, " out of range for ", nv, " vertices");
    }
    if (nv == 0) lo = hi = glm::dvec3(0.0);
    const int pa = add_accessor(m, append(buf, pos.data(), pos.size()), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER,
                                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    m.accessors[size_t(pa)].minValues = {lo.x, lo.y, lo.z};
    m.accessors[size_t(pa)].maxValues = {hi.x, hi.y, hi.z};
    const int na = add_accessor(m, append(buf, nrm.data(), nrm.size()), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER,
                                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
    const int ja = add_accessor(m, append(buf, sm.influences.joints.data(), nv), nv * 8, TINYGLTF_TARGET_ARRAY_BUFFER,
                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, nv);
    const int wa = add_accessor(m, append(buf, sm.influences.weights.data(), nv), nv * 16, TINYGLTF_TARGET_ARRAY_BUFFER,
                                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, nv);
    const int ia = add_accessor(m, append(buf, sm.mesh.indices.data(), sm.mesh.indices.size()), sm.mesh.indices.size() * 4,
                                TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                sm.mesh.indices.size());
    tinygltf::Primitive prim;
    prim.attributes = {{"POSITION", pa}, {"NORMAL", na}, {"JOINTS_0", ja}, {"WEIGHTS_0", wa}};
    prim.indices = ia;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh mesh;
    mesh.name = sm.mesh.name.empty() ? "skin" : sm.mesh.name;
    mesh.primitives.push_back(prim);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = "skin_mesh";
    node.mesh = 0;
    node.skin = 0;
    m.nodes.push_back(node);
    scene.nodes.push_back(int(m.nodes.size() - 1));
  }
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  return m;
}

}  // namespace

Result<Rig> load_rig(const std::string& path) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const std::string ext = lower_ext(path);
  if (ext != ".gltf" && ext != ".glb") return fail(ErrorCode::InvalidArgument, path, ": a rig must be a .gltf or .glb file");
  {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return fail(ErrorCode::NotFound, path, ": no such rig file");
  }
  const bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                                : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  auto rig = finish_load(ok, model, err, path);
  if (rig) rig->source = path;
  return rig;
}

Result<Rig> load_rig_from_memory(std::span<const uint8_t> bytes, bool glb, const std::string& name) {
  if (bytes.size() > 0xFFFFFFFFu) return fail(ErrorCode::InvalidArgument, name, ": larger than 4 GiB");
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&no_file_exists, &no_expand, &no_read, &no_write, nullptr});
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), "")
                      : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                                   unsigned(bytes.size()), "");
  return finish_load(ok, model, err, name);
}

Status save_rig(const Rig& rig, const std::string& path) {
  const std::string ext = lower_ext(path);
  if (ext != ".gltf" && ext != ".glb") return fail(ErrorCode::InvalidArgument, path, ": a rig must be written as .gltf or .glb");
  auto model = model_from_rig(rig);
  if (!model) return model.error();
  tinygltf::TinyGLTF writer;
  std::ostringstream os;
  if (!writer.WriteGltfSceneToStream(&*model, os, ext == ".gltf", ext == ".glb")) {
    return fail(ErrorCode::Internal, path, ": tinygltf could not serialize the rig");
  }
  const std::string bytes = os.str();
  return write_bytes_atomically(path, bytes.data(), bytes.size());
}

}  // namespace sonovox
