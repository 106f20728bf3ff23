// GPU meshes, vertex-clustering decimation and the procedural probe body.
#include "sonovox/render/mesh.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "render_layout.h"

namespace sonovox::render {

namespace sh = gpu::shader;

Result<GpuMesh> GpuMesh::upload(gpu::Context& ctx, const std::vector<glm::vec3>& positions,
                                const std::vector<glm::vec3>& normals, const std::vector<uint32_t>& indices,
                                const char* debug_name) {
  const std::string name = debug_name ? debug_name : "mesh";
  if (positions.size() != normals.size()) {
    return fail(ErrorCode::InvalidArgument, "GpuMesh::upload(", name, "): ", positions.size(), " positions but ",
                normals.size(), " normals");
  }
  if (indices.empty() || indices.size() % 3 != 0) {
    return fail(ErrorCode::InvalidArgument, "GpuMesh::upload(", name, "): ", indices.size(),
                " indices (need a positive multiple of 3)");
  }
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= positions.size()) {
      return fail(ErrorCode::InvalidArgument, "GpuMesh::upload(", name, "): index ", i, " is ", indices[i], " but there are ",
                  positions.size(), " vertices");
    }
  }
  std::vector<sh::RenderVertexGpu> verts(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    verts[i].position_mm = glm::vec4(positions[i], 1.0f);
    verts[i].normal = glm::vec4(normals[i], 0.0f);
  }
  GpuMesh m;
  auto vb = gpu::Buffer::create(ctx, {.size = verts.size() * sizeof(sh::RenderVertexGpu),
                                      .usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                      .debug_name = debug_name});
  if (!vb) return vb.error();
  auto ib = gpu::Buffer::create(ctx, {.size = indices.size() * sizeof(uint32_t),
                                      .usage = VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                      .debug_name = debug_name});
  if (!ib) return ib.error();
  SVX_TRY(gpu::upload(ctx, *vb, std::span<const sh::RenderVertexGpu>(verts)));
  SVX_TRY(gpu::upload(ctx, *ib, std::span<const uint32_t>(indices)));
  m.vertices_ = std::move(*vb);
  m.indices_ = std::move(*ib);
  m.vertex_count_ = uint32_t(positions.size());
  m.index_count_ = uint32_t(indices.size());
  return m;
}

Result<GpuMesh> GpuMesh::upload(gpu::Context& ctx, const SurfaceMesh& mesh) {
  return upload(ctx, mesh.positions_mm, mesh.normals, mesh.indices, mesh.name.empty() ? nullptr : mesh.name.c_str());
}

DecimatedMesh decimate_clustered(const SurfaceMesh& in, double cell_mm, const std::vector<int>& parts) {
  DecimatedMesh out;
  out.mesh.label = in.label;
  out.mesh.name = in.name;
  out.mesh.color_rgb = in.color_rgb;
  if (!(cell_mm > 0.0) || in.positions_mm.empty()) {
    out.mesh = in;
    out.representative.resize(in.positions_mm.size());
    for (size_t i = 0; i < in.positions_mm.size(); ++i) out.representative[i] = uint32_t(i);
    return out;
  }
  // 19 bits per axis (+-262k cells) and 7 for the part (owner + 1 of at most 64 joints; 0: none).
  const bool by_part = parts.size() == in.positions_mm.size();
  auto key_of = [&](size_t i) {
    const glm::vec3& p = in.positions_mm[i];
    const auto c = [cell_mm](float v) { return uint64_t(int64_t(std::floor(v / cell_mm)) + (1 << 18)) & 0x7ffff; };
    const uint64_t part = by_part ? uint64_t(std::clamp(parts[i] + 1, 0, 127)) : 0;
    return c(p.x) | (c(p.y) << 19) | (c(p.z) << 38) | (part << 57);
  };
  std::unordered_map<uint64_t, uint32_t> cell_index;
  cell_index.reserve(in.positions_mm.size() / 2);
  std::vector<uint32_t> remap(in.positions_mm.size());
  std::vector<glm::dvec3> sum;
  std::vector<uint32_t> count;
  for (size_t i = 0; i < in.positions_mm.size(); ++i) {
    auto [it, inserted] = cell_index.try_emplace(key_of(i), uint32_t(sum.size()));
    if (inserted) {
      sum.emplace_back(0.0);
      count.push_back(0);
    }
    remap[i] = it->second;
    sum[it->second] += glm::dvec3(in.positions_mm[i]);
    ++count[it->second];
  }
  const size_t n = sum.size();
  out.mesh.positions_mm.resize(n);
  for (size_t c = 0; c < n; ++c) out.mesh.positions_mm[c] = glm::vec3(sum[c] / double(count[c]));
  out.representative.assign(n, 0);
  std::vector<float> best(n, INFINITY);
  std::vector<glm::vec3> in_normal(n, glm::vec3(0.0f));
  for (size_t i = 0; i < in.positions_mm.size(); ++i) {
    const uint32_t c = remap[i];
    const glm::vec3 d = in.positions_mm[i] - out.mesh.positions_mm[c];
    const float d2 = glm::dot(d, d);
    if (d2 < best[c]) {
      best[c] = d2;
      out.representative[c] = uint32_t(i);
    }
    if (i < in.normals.size()) in_normal[c] += in.normals[i];
  }
  std::vector<glm::vec3> acc(n, glm::vec3(0.0f));
  out.mesh.indices.reserve(in.indices.size() / 4);
  for (size_t t = 0; t + 2 < in.indices.size(); t += 3) {
    const uint32_t a = remap[in.indices[t]], b = remap[in.indices[t + 1]], c = remap[in.indices[t + 2]];
    if (a == b || b == c || a == c) continue;
    out.mesh.indices.insert(out.mesh.indices.end(), {a, b, c});
    const glm::vec3& pa = out.mesh.positions_mm[a];
    const glm::vec3 fn = glm::cross(out.mesh.positions_mm[b] - pa, out.mesh.positions_mm[c] - pa);
    acc[a] += fn;
    acc[b] += fn;
    acc[c] += fn;
  }
  out.mesh.normals.resize(n);
  for (size_t c = 0; c < n; ++c) {
    glm::vec3 v = acc[c];
    if (glm::dot(v, v) < 1e-12f) v = in_normal[c];
    if (glm::dot(v, v) < 1e-12f) v = glm::vec3(0, 0, 1);
    out.mesh.normals[c] = glm::normalize(v);
  }
  return out;
}

void smooth_normals(SurfaceMesh& mesh, int passes) {
  const size_t n = mesh.positions_mm.size();
  if (mesh.normals.size() != n) return;
  std::vector<glm::vec3> sum(n);
  for (int pass = 0; pass < passes; ++pass) {
    std::fill(sum.begin(), sum.end(), glm::vec3(0.0f));
    // Over a triangle's three corners each corner gets the other two once; a vertex shared by k
    // triangles gets each neighbour twice (two triangles per interior edge) and itself k times.
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
      const glm::vec3 s = mesh.normals[a] + mesh.normals[b] + mesh.normals[c];
      sum[a] += s;
      sum[b] += s;
      sum[c] += s;
    }
    for (size_t v = 0; v < n; ++v) {
      if (glm::dot(sum[v], sum[v]) > 1e-12f) mesh.normals[v] = glm::normalize(sum[v]);
    }
  }
}

double cell_for_triangle_budget(const SurfaceMesh& mesh, size_t target) {
  if (target == 0 || mesh.triangle_count() <= target) return 0.0;
  // Triangles scale with 1 / cell^2 on a surface: start from the mean edge length.
  double edge = 0.0;
  const size_t step = std::max<size_t>(1, mesh.triangle_count() / 4096);
  size_t samples = 0;
  for (size_t t = 0; t < mesh.triangle_count(); t += step, ++samples) {
    edge += glm::length(mesh.positions_mm[mesh.indices[3 * t]] - mesh.positions_mm[mesh.indices[3 * t + 1]]);
  }
  edge /= double(std::max<size_t>(samples, 1));
  // 1.15: measured on marching-cubes skins (clustering keeps ~1 triangle per cell face crossed, twice
  // the naive estimate).
  return edge * std::sqrt(double(mesh.triangle_count()) / double(target)) * 1.15;
}

namespace internal {

// A prism over a convex polygon (counter-clockwise in x-y seen from +z), from z0 to z1, flat normals.
void append_prism(SurfaceMesh& m, const std::vector<glm::vec2>& poly, float z0, float z1) {
  const size_t k = poly.size();
  auto add = [&m](const glm::vec3& p, const glm::vec3& nrm) {
    m.positions_mm.push_back(p);
    m.normals.push_back(nrm);
    return uint32_t(m.positions_mm.size() - 1);
  };
  for (size_t i = 0; i < k; ++i) {
    const glm::vec2 a = poly[i], b = poly[(i + 1) % k];
    const glm::vec2 e = b - a;
    const glm::vec3 nrm = glm::normalize(glm::vec3(e.y, -e.x, 0.0f));
    const uint32_t i0 = add({a, z0}, nrm), i1 = add({b, z0}, nrm), i2 = add({b, z1}, nrm), i3 = add({a, z1}, nrm);
    m.indices.insert(m.indices.end(), {i0, i1, i2, i0, i2, i3});
  }
  for (int cap = 0; cap < 2; ++cap) {
    const float z = cap ? z1 : z0;
    const glm::vec3 nrm(0, 0, cap ? 1.0f : -1.0f);
    const uint32_t base = uint32_t(m.positions_mm.size());
    for (const glm::vec2& p : poly) add({p, z}, nrm);
    for (uint32_t i = 1; i + 1 < k; ++i) {
      if (cap) m.indices.insert(m.indices.end(), {base, base + i, base + i + 1});
      else m.indices.insert(m.indices.end(), {base, base + i + 1, base + i});
    }
  }
}

void append_box(SurfaceMesh& m, const glm::vec3& lo, const glm::vec3& hi) {
  append_prism(m, {{lo.x, lo.y}, {hi.x, lo.y}, {hi.x, hi.y}, {lo.x, hi.y}}, lo.z, hi.z);
}

}  // namespace internal

SurfaceMesh make_probe_mesh(const ProbeDesc& probe) {
  SurfaceMesh m;
  m.name = std::string("probe ") + to_string(probe.type);
  m.color_rgb = {225, 228, 235};
  constexpr float kPi = 3.14159265f;
  const float head_back = -28.0f;  // the head's back (towards the handle), mm behind the face centre
  float half_elev = 7.0f, half_width = 10.0f;
  std::vector<glm::vec2> poly;
  if (probe.type == ProbeType::Convex) {
    const float r = float(probe.radius_mm), half = float(probe.field_of_view_deg) * kPi / 360.0f;
    // The face: the arc of the array, centre of curvature r behind the face centre; CCW seen from +z
    // runs from the +x end of the arc through the face to the -x end, then along the back.
    const int steps = 16;
    for (int i = 0; i <= steps; ++i) {
      const float a = half - 2.0f * half * float(i) / steps;
      poly.push_back({r * std::sin(a), -r + r * std::cos(a)});
    }
    half_width = r * std::sin(half);
    poly.push_back({-half_width - 3.0f, head_back});
    poly.push_back({half_width + 3.0f, head_back});
    half_elev = 8.0f;
  } else {
    half_width = probe.type == ProbeType::Linear ? float(probe.width_mm) * 0.5f + 2.0f : 10.0f;
    half_elev = probe.type == ProbeType::Linear ? 6.0f : 9.0f;
    poly = {{half_width, 0.0f}, {-half_width, 0.0f}, {-half_width, head_back}, {half_width, head_back}};
  }
  // poly above runs clockwise in (x, y) for the convex face order; make it CCW.
  float area2 = 0.0f;
  for (size_t i = 0; i < poly.size(); ++i) {
    const glm::vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    area2 += a.x * b.y - b.x * a.y;
  }
  if (area2 < 0) std::reverse(poly.begin(), poly.end());
  internal::append_prism(m, poly, -half_elev, half_elev);
  // Handle: narrower, 90 mm long, behind the head.
  const float hw = std::min(half_width * 0.6f, 14.0f);
  internal::append_box(m, {-hw, head_back - 95.0f, -half_elev * 0.8f}, {hw, head_back, half_elev * 0.8f});
  // A marker ridge on the +x side (the orientation mark sonographers use).
  internal::append_box(m, {hw, head_back - 20.0f, -2.0f}, {hw + 3.0f, head_back - 5.0f, 2.0f});
  return m;
}

glm::mat4 probe_model_matrix(const ProbeFrame& f) {
  glm::dmat4 m(1.0);
  m[0] = glm::dvec4(f.lateral, 0.0);
  m[1] = glm::dvec4(f.beam, 0.0);
  m[2] = glm::dvec4(f.elevation, 0.0);
  m[3] = glm::dvec4(f.position_mm, 1.0);
  return glm::mat4(m);
}

}  // namespace sonovox::render
