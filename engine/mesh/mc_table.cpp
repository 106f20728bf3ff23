// The marching-cubes case table, generated from one face rule so that neighbouring cubes agree on every
// shared face (no holes), instead of copying a table whose ambiguous cases may disagree across a face.
#include <algorithm>

#include <glm/geometric.hpp>

#include "mesh/mesh_internal.h"

namespace sonovox::mesh_internal {

namespace {

glm::ivec3 corner_offset(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }

// The edge from corner `c` along `axis` (the corner's bit `axis` is 0).
int edge_from(int c, int axis) {
  const glm::ivec3 o = corner_offset(c);
  int u = 0, v = 0;
  if (axis == 0) u = o.y, v = o.z;
  if (axis == 1) u = o.x, v = o.z;
  if (axis == 2) u = o.x, v = o.y;
  return axis * 4 + (u | (v << 1));
}

// The four corners of face (axis, side) in cyclic order.
std::array<int, 4> face_corners(int axis, int side) {
  const int p = axis == 0 ? 1 : 0, q = axis == 2 ? 1 : 2;
  const int base = side << axis;
  return {base, base | (1 << p), base | (1 << p) | (1 << q), base | (1 << q)};
}

int edge_between(int c0, int c1) {
  const int diff = c0 ^ c1;
  const int axis = diff == 1 ? 0 : diff == 2 ? 1 : 2;
  return edge_from(std::min(c0, c1), axis);
}

bool edges_share_face(int e0, int e1) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const auto c = face_corners(axis, side);
      bool has0 = false, has1 = false;
      for (int i = 0; i < 4; ++i) {
        const int e = edge_between(c[i], c[(i + 1) % 4]);
        has0 |= e == e0;
        has1 |= e == e1;
      }
      if (has0 && has1) return true;
    }
  }
  return false;
}

glm::dvec3 axis_unit(int e) { return glm::dvec3(e / 4 == 0, e / 4 == 1, e / 4 == 2); }
glm::dvec3 edge_mid(int e) { return glm::dvec3(edge_origin(e)) + 0.5 * axis_unit(e); }

// Triangulates one closed loop of edge vertices: ears whose chord does not lie in a cube face first.
void triangulate(std::vector<int> loop, int inside_mask, std::vector<std::array<int, 3>>& out) {
  // Orientation: the loop's area vector must point from inside corners to outside ones.
  glm::dvec3 area(0), outward(0);
  for (size_t i = 0; i < loop.size(); ++i) {
    area += glm::cross(edge_mid(loop[i]), edge_mid(loop[(i + 1) % loop.size()]));
    const int e = loop[i];
    const bool start_inside = (inside_mask >> edge_corner(e, 0)) & 1;
    outward += start_inside ? axis_unit(e) : -axis_unit(e);
  }
  if (glm::dot(area, outward) < 0) std::reverse(loop.begin(), loop.end());
  while (loop.size() > 3) {
    const size_t n = loop.size();
    size_t pick = n;
    for (size_t i = 0; i < n && pick == n; ++i) {
      if (!edges_share_face(loop[(i + n - 1) % n], loop[(i + 1) % n])) pick = i;
    }
    SVX_CHECK(pick != n, "marching-cubes loop of case ", inside_mask, " has no chord off the cube faces");
    out.push_back({loop[(pick + n - 1) % n], loop[pick], loop[(pick + 1) % n]});
    loop.erase(loop.begin() + long(pick));
  }
  out.push_back({loop[0], loop[1], loop[2]});
}

CaseTable generate() {
  CaseTable table;
  for (int mask = 0; mask < 256; ++mask) {
    // Segments on each face: every run of inside corners around the face is cut off by one segment.
    std::array<std::vector<int>, 12> adjacent;
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        const auto c = face_corners(axis, side);
        int start = -1;
        for (int i = 0; i < 4; ++i) {  // a corner whose predecessor is outside and itself inside
          if (!((mask >> c[(i + 3) % 4]) & 1) && ((mask >> c[i]) & 1)) { start = i; break; }
        }
        if (start < 0) continue;  // all inside or all outside
        for (int k = 0; k < 4; ++k) {
          const int i = (start + k) % 4;
          const bool in_prev = (mask >> c[(i + 3) % 4]) & 1, in_here = (mask >> c[i]) & 1;
          if (in_prev || !in_here) continue;  // not the start of a run
          const int enter = edge_between(c[(i + 3) % 4], c[i]);
          int j = i;
          while ((mask >> c[(j + 1) % 4]) & 1) j = (j + 1) % 4;
          const int leave = edge_between(c[j], c[(j + 1) % 4]);
          adjacent[enter].push_back(leave);
          adjacent[leave].push_back(enter);
        }
      }
    }
    // Close the segments into loops and triangulate them.
    std::vector<std::array<int, 3>> tris;
    std::array<bool, 12> used{};
    for (int e0 = 0; e0 < 12; ++e0) {
      if (used[e0] || adjacent[e0].empty()) continue;
      SVX_CHECK(adjacent[e0].size() == 2, "edge ", e0, " of case ", mask, " is in ", adjacent[e0].size(), " segments");
      std::vector<int> loop{e0};
      used[e0] = true;
      int prev = e0, cur = adjacent[e0][0];
      while (cur != e0) {
        loop.push_back(cur);
        used[cur] = true;
        const int next = adjacent[cur][0] == prev ? adjacent[cur][1] : adjacent[cur][0];
        prev = cur;
        cur = next;
      }
      triangulate(loop, mask, tris);
    }
    SVX_CHECK(tris.size() <= size_t(kMaxCaseTriangles), "case ", mask, " has ", tris.size(), " triangles");
    table.triangle_count[mask] = uint8_t(tris.size());
    for (size_t t = 0; t < tris.size(); ++t) {
      for (int k = 0; k < 3; ++k) table.edges[mask][t * 3 + k] = uint8_t(tris[t][k]);
    }
  }
  return table;
}

}  // namespace

glm::ivec3 edge_origin(int edge) {
  const int a = edge / 4, u = edge & 1, v = (edge >> 1) & 1;
  if (a == 0) return {0, u, v};
  if (a == 1) return {u, 0, v};
  return {u, v, 0};
}

int edge_axis(int edge) { return edge / 4; }

int edge_corner(int edge, int end) {
  const glm::ivec3 o = edge_origin(edge);
  int c = o.x | (o.y << 1) | (o.z << 2);
  if (end) c |= 1 << edge_axis(edge);
  return c;
}

const CaseTable& case_table() {
  static const CaseTable table = generate();
  return table;
}

}  // namespace sonovox::mesh_internal
