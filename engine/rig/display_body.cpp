// DisplayBody: the rest body cut open at the contacts between independently moving parts (display_body.h).
#include "sonovox/rig/display_body.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "rig/rig_skin_internal.h"

namespace sonovox {
namespace {

constexpr int kMargin = 1;  // air around the body's box: every voxel tested has all 26 neighbours

// Dense labels and owners (joint + 1) over the body's box plus a margin of air.
struct DenseBody {
  IndexBox box;  // body index space
  glm::ivec3 d{0};
  std::vector<uint8_t> label, owner;
  size_t index(int x, int y, int z) const { return size_t(x) + size_t(d.x) * (size_t(y) + size_t(d.y) * size_t(z)); }
};

DenseBody read_dense(const LabelVolume& body, const OwnershipField& field) {
  DenseBody b;
  b.box = body.active_bbox();
  b.box.min -= kMargin;
  b.box.max += kMargin;
  b.d = b.box.dims();
  const size_t n = size_t(b.d.x) * size_t(b.d.y) * size_t(b.d.z);
  b.label.resize(n);
  body.read_box(b.box, b.label.data());
  // The owners' voxel for each body index along each axis (both grids are axis-aligned and uniform).
  const LabelVolume& owners = field.owners();
  std::array<std::vector<int>, 3> map;
  glm::ivec3 lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
  for (int a = 0; a < 3; ++a) {
    map[size_t(a)].resize(size_t(b.d[a]));
    for (int i = 0; i < b.d[a]; ++i) {
      glm::dvec3 ijk(b.box.min);
      ijk[a] += i;
      const int o = int(std::floor(owners.world_to_index(body.index_to_world(ijk))[a] + 0.5));
      map[size_t(a)][size_t(i)] = o;
      lo[a] = std::min(lo[a], o);
      hi[a] = std::max(hi[a], o);
    }
  }
  const IndexBox obox{lo, hi};
  const glm::ivec3 od = obox.dims();
  std::vector<uint8_t> ob(size_t(od.x) * size_t(od.y) * size_t(od.z));
  owners.read_box(obox, ob.data());
  b.owner.assign(n, kNoOwner);
  tbb::parallel_for(tbb::blocked_range<int>(0, b.d.z), [&](const tbb::blocked_range<int>& zr) {
    for (int z = zr.begin(); z < zr.end(); ++z)
      for (int y = 0; y < b.d.y; ++y)
        for (int x = 0; x < b.d.x; ++x) {
          const size_t i = b.index(x, y, z);
          if (b.label[i] == 0) continue;
          const glm::ivec3 o = glm::ivec3(map[0][size_t(x)], map[1][size_t(y)], map[2][size_t(z)]) - lo;
          b.owner[i] = ob[size_t(o.x) + size_t(od.x) * (size_t(o.y) + size_t(od.y) * size_t(o.z))];
        }
  });
  return b;
}

// Owner ids (joint + 1) that may share a surface: the same bone, or parent and child.
struct Relations {
  std::vector<int> parent, depth;  // by owner id; parent is an owner id too (0: none)
  std::vector<bool> trunk;         // by owner id: on the trunk chain (see relations())
  bool related(uint8_t a, uint8_t b) const {
    return a == b || a == kNoOwner || b == kNoOwner || parent[a] == b || parent[b] == a || (trunk[a] && trunk[b]);
  }
  // Of two unrelated owners, the one that loses its voxel at their contact.
  uint8_t yields(uint8_t a, uint8_t b) const {
    if (depth[a] != depth[b]) return depth[a] > depth[b] ? a : b;
    return std::max(a, b);
  }
};

Relations relations(const Skeleton& sk) {
  Relations r;
  const size_t n = sk.joints.size() + 1;
  r.parent.assign(n, 0);
  r.depth.assign(n, 0);
  r.trunk.assign(n, false);
  // Bones of the trunk chain bend together through overlapping blend zones: not cut from each other (a
  // cut would show as a groove round the waist where spine_lower's region meets chest's).
  const std::vector<bool> trunk = rig_internal::trunk_chain(sk);
  for (size_t j = 0; j < sk.joints.size(); ++j) {
    const int p = sk.joints[j].parent;
    r.parent[j + 1] = p < 0 ? 0 : p + 1;
    r.depth[j + 1] = p < 0 ? 0 : r.depth[size_t(p) + 1] + 1;  // parents come first
    r.trunk[j + 1] = trunk[j];
  }
  return r;
}

struct Offsets {
  std::array<int64_t, 13> forward{};  // one of each opposite pair of the 26 neighbours
};

Offsets offsets(const glm::ivec3& d) {
  Offsets o;
  size_t nf = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const int64_t off = int64_t(dx) + int64_t(d.x) * (int64_t(dy) + int64_t(d.y) * dz);
        if (off > 0) o.forward[nf++] = off;
      }
  return o;
}

}  // namespace

struct DisplayBody::Impl {
  const OwnershipField* field = nullptr;
  LabelVolume volume;
  ContactCutStats stats;
};

DisplayBody::DisplayBody(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DisplayBody::DisplayBody(DisplayBody&&) noexcept = default;
DisplayBody& DisplayBody::operator=(DisplayBody&&) noexcept = default;
DisplayBody::~DisplayBody() = default;

Result<DisplayBody> DisplayBody::create(const LabelVolume& body, const OwnershipField& field) {
  if (body.active_bbox().empty()) return fail(ErrorCode::InvalidArgument, "display body: the body has no voxels");
  const DenseBody b = read_dense(body, field);
  const Relations rel = relations(field.skeleton());
  for (uint8_t o : b.owner)
    if (size_t(o) >= rel.parent.size())
      return fail(ErrorCode::InvalidArgument, "display body: owner ", int(o) - 1, " is not a joint of the skeleton");
  const Offsets off = offsets(b.d);
  std::vector<std::atomic<uint8_t>> cut(b.label.size());
  std::atomic<uint64_t> pairs{0};
  tbb::parallel_for(tbb::blocked_range<int>(kMargin, b.d.z - kMargin), [&](const tbb::blocked_range<int>& zr) {
    uint64_t found = 0;
    for (int z = zr.begin(); z < zr.end(); ++z)
      for (int y = kMargin; y < b.d.y - kMargin; ++y)
        for (int x = kMargin; x < b.d.x - kMargin; ++x) {
          const size_t i = b.index(x, y, z);
          const uint8_t a = b.owner[i];
          if (b.label[i] == 0 || a == kNoOwner) continue;
          for (int64_t s : off.forward) {
            const size_t j = size_t(int64_t(i) + s);
            const uint8_t c = b.owner[j];
            if (b.label[j] == 0 || rel.related(a, c)) continue;
            ++found;
            cut[rel.yields(a, c) == a ? i : j].store(1, std::memory_order_relaxed);
          }
        }
    pairs += found;
  });
  auto impl = std::make_unique<Impl>();
  impl->field = &field;
  impl->stats.contact_pairs = pairs.load();
  const size_t slice = size_t(b.d.x) * size_t(b.d.y);
  std::atomic<uint64_t> removed{0};
  SliceStackGeometry geo{b.d.x, b.d.y, b.d.z, body.voxel_mm(), body.index_to_world(glm::dvec3(b.box.min))};
  auto volume = LabelVolume::from_slices(geo, [&](int k, uint8_t* out) -> Status {
    uint64_t n = 0;
    for (size_t i = 0; i < slice; ++i) {
      const size_t g = size_t(k) * slice + i;
      const bool gone = cut[g].load(std::memory_order_relaxed) != 0;
      out[i] = gone ? 0 : b.label[g];
      n += gone;
    }
    removed += n;
    return ok_status();
  });
  if (!volume) return fail(volume.error().code, "display body: ", volume.error().message);
  volume->set_tissues(body.tissues());
  VolumeMetadata meta = body.metadata();
  meta.provenance += (meta.provenance.empty() ? "" : "; ") + std::string("contacts cut for display (DisplayBody)");
  volume->set_metadata(meta);
  impl->volume = std::move(*volume);
  impl->stats.removed_voxels = removed.load();
  return DisplayBody(std::move(impl));
}

const LabelVolume& DisplayBody::volume() const { return impl_->volume; }
const ContactCutStats& DisplayBody::stats() const { return impl_->stats; }

std::vector<int> DisplayBody::vertex_owners(const SurfaceMesh& mesh) const {
  const LabelVolume& v = impl_->volume;
  const bool skin = mesh.label == kSkinLayer;
  std::vector<int> out(mesh.positions_mm.size(), -1);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, out.size()), [&](const tbb::blocked_range<size_t>& r) {
    LabelVolume::Reader reader(v);
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const glm::dvec3 p(mesh.positions_mm[i]);
      const glm::dvec3 f = v.world_to_index(p);
      const glm::ivec3 c0(glm::floor(f));
      double best = std::numeric_limits<double>::infinity();
      glm::ivec3 pick(0);
      for (int k = 0; k < 8; ++k) {
        const glm::ivec3 c = c0 + glm::ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
        const uint8_t l = reader.at(c);
        if (skin ? l == 0 : l != mesh.label) continue;
        const glm::dvec3 dd = glm::dvec3(c) - f;
        const double d2 = glm::dot(dd, dd);
        if (d2 < best) best = d2, pick = c;
      }
      if (std::isfinite(best)) out[i] = impl_->field->owner_at_world(v.index_to_world(glm::dvec3(pick)));
    }
  });
  return out;
}

SkinInfluences DisplayBody::influences(const std::vector<int>& owners, const std::vector<glm::vec3>& positions) const {
  SkinInfluences out;
  out.joints.assign(positions.size(), glm::u16vec4(0));
  out.weights.assign(positions.size(), glm::vec4(0.0f));
  const OwnershipField& field = *impl_->field;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, positions.size()), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const glm::dvec3 p(positions[i]);
      JointWeights w = i < owners.size() && owners[i] >= 0 ? field.weights_for_owner(owners[i], p) : field.weights_at(p);
      if (w.count == 0) w = JointWeights{.joints = {0, 0, 0, 0}, .weights = {1, 0, 0, 0}, .count = 1};
      rig_internal::quantize_weights(w);
      for (int k = 0; k < w.count; ++k) {
        out.joints[i][k] = w.joints[size_t(k)];
        out.weights[i][k] = w.weights[size_t(k)];
      }
    }
  });
  return out;
}

SkinInfluences DisplayBody::influences(const SurfaceMesh& mesh) const {
  return influences(vertex_owners(mesh), mesh.positions_mm);
}

void smooth_influences(const SurfaceMesh& mesh, SkinInfluences& inf, double radius_mm) {
  const size_t n = mesh.positions_mm.size();
  if (n == 0 || inf.size() != n || mesh.indices.size() < 3 || !(radius_mm > 0)) return;
  // Vertex adjacency (CSR) from the triangles' edges, each neighbour once.
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  edges.reserve(mesh.indices.size() * 2);
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.indices[t + size_t(k)], b = mesh.indices[t + size_t((k + 1) % 3)];
      edges.push_back({a, b});
      edges.push_back({b, a});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<uint32_t> start(n + 1, 0), nbr(edges.size());
  for (const auto& e : edges) ++start[e.first + 1];
  for (size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  for (size_t e = 0; e < edges.size(); ++e) nbr[e] = edges[e].second;
  std::vector<float> lengths;
  lengths.reserve(edges.size() / 2);
  for (const auto& e : edges)
    if (e.first < e.second) lengths.push_back(glm::length(mesh.positions_mm[e.first] - mesh.positions_mm[e.second]));
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  const double h = std::max(1e-3, double(lengths[lengths.size() / 2]));
  const int passes = std::min(kMaxWeightPasses, int(std::ceil((radius_mm / h) * (radius_mm / h))));
  SkinInfluences next = inf;
  for (int pass = 0; pass < passes; ++pass) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](const tbb::blocked_range<size_t>& r) {
      std::vector<std::pair<uint16_t, float>> acc;
      for (size_t v = r.begin(); v < r.end(); ++v) {
        // A vertex whose whole 1-ring has its weights keeps them (most of the body: one bone).
        bool uniform = true;
        for (uint32_t e = start[v]; e < start[v + 1] && uniform; ++e)
          uniform = inf.joints[nbr[e]] == inf.joints[v] && inf.weights[nbr[e]] == inf.weights[v];
        if (uniform) {
          next.joints[v] = inf.joints[v];
          next.weights[v] = inf.weights[v];
          continue;
        }
        acc.clear();
        auto add = [&](size_t u) {
          for (int k = 0; k < 4; ++k) {
            const float w = inf.weights[u][k];
            if (w <= 0) continue;
            const uint16_t j = inf.joints[u][k];
            auto it = std::find_if(acc.begin(), acc.end(), [j](const auto& e) { return e.first == j; });
            if (it == acc.end()) acc.push_back({j, w});
            else it->second += w;
          }
        };
        add(v);
        for (uint32_t e = start[v]; e < start[v + 1]; ++e) add(nbr[e]);
        std::sort(acc.begin(), acc.end(), [](const auto& x, const auto& y) {
          return x.second != y.second ? x.second > y.second : x.first < y.first;
        });
        const size_t keep = std::min<size_t>(4, acc.size());
        float sum = 0;
        for (size_t k = 0; k < keep; ++k) sum += acc[k].second;
        next.joints[v] = glm::u16vec4(0);
        next.weights[v] = glm::vec4(0.0f);
        for (size_t k = 0; k < keep; ++k) {
          next.joints[v][int(k)] = acc[k].first;
          next.weights[v][int(k)] = acc[k].second / sum;
        }
      }
    });
    std::swap(inf, next);
  }
  // Quantised as GpuSkinner stores them (skin_cpu and the GPU then agree exactly).
  tbb::parallel_for(size_t(0), n, [&](size_t v) {
    JointWeights w;
    for (int k = 0; k < 4; ++k) {
      w.joints[size_t(k)] = inf.joints[v][k];
      w.weights[size_t(k)] = inf.weights[v][k];
      if (inf.weights[v][k] > 0) w.count = k + 1;
    }
    rig_internal::quantize_weights(w);
    for (int k = 0; k < 4; ++k) {
      inf.joints[v][k] = k < w.count ? w.joints[size_t(k)] : 0;
      inf.weights[v][k] = k < w.count ? w.weights[size_t(k)] : 0.0f;
    }
  });
}

}  // namespace sonovox
