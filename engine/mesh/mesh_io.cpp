// .glb (tinygltf) and binary .ply export and import of MeshSets; outputs go through a temporary file.
#include "sonovox/mesh/mesh_io.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <glm/common.hpp>

#include "sonovox/atomic_file.h"
#include "mesh/mesh_internal.h"

namespace sonovox {

namespace {

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

template <class T>
size_t append_bytes(std::vector<unsigned char>& buf, const std::vector<T>& v) {
  const size_t off = buf.size();
  buf.resize(off + v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(buf.data() + off, v.data(), v.size() * sizeof(T));
  while (buf.size() % 4) buf.push_back(0);
  return off;
}

int add_view(tinygltf::Model& model, size_t offset, size_t length, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = length;
  view.target = target;
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, size_t count) {
  tinygltf::Accessor acc;
  acc.bufferView = view;
  acc.componentType = component;
  acc.type = type;
  acc.count = count;
  model.accessors.push_back(acc);
  return int(model.accessors.size() - 1);
}

// Reads accessor `index` as `n` components of T per element (tightly packed or strided).
template <class T>
Result<std::vector<T>> read_accessor(const tinygltf::Model& model, int index, int n, int component,
                                     const std::string& path) {
  if (index < 0 || size_t(index) >= model.accessors.size()) {
    return fail(ErrorCode::InvalidArgument, path, ": accessor ", index, " does not exist");
  }
  const tinygltf::Accessor& acc = model.accessors[size_t(index)];
  if (acc.componentType != component || tinygltf::GetNumComponentsInType(uint32_t(acc.type)) != n) {
    return fail(ErrorCode::Unsupported, path, ": accessor ", index, " has component type ", acc.componentType,
                " x ", tinygltf::GetNumComponentsInType(uint32_t(acc.type)), ", expected ", component, " x ", n);
  }
  const tinygltf::BufferView& view = model.bufferViews.at(size_t(acc.bufferView));
  const tinygltf::Buffer& buf = model.buffers.at(size_t(view.buffer));
  const size_t elem = sizeof(T) * size_t(n);
  const size_t stride = view.byteStride ? view.byteStride : elem;
  const size_t begin = view.byteOffset + acc.byteOffset;
  if (acc.count && begin + stride * (acc.count - 1) + elem > buf.data.size()) {
    return fail(ErrorCode::InvalidArgument, path, ": accessor ", index, " reads past the end of its buffer");
  }
  std::vector<T> out(acc.count * size_t(n));
  for (size_t i = 0; i < acc.count; ++i) std::memcpy(&out[i * size_t(n)], buf.data.data() + begin + i * stride, elem);
  return out;
}

}  // namespace

Status write_glb(const MeshSet& set, const std::string& path) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "sonovox";
  model.buffers.resize(1);
  auto& buf = model.buffers[0].data;
  tinygltf::Scene scene;
  for (const SurfaceMesh& layer : set.layers) {
    const size_t pos = append_bytes(buf, layer.positions_mm);
    const size_t nrm = append_bytes(buf, layer.normals);
    const size_t idx = append_bytes(buf, layer.indices);
    const int pa = add_accessor(model, add_view(model, pos, layer.positions_mm.size() * 12, TINYGLTF_TARGET_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, layer.vertex_count());
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const auto& p : layer.positions_mm) lo = glm::min(lo, p), hi = glm::max(hi, p);
    if (layer.positions_mm.empty()) lo = hi = glm::vec3(0);
    model.accessors[size_t(pa)].minValues = {lo.x, lo.y, lo.z};
    model.accessors[size_t(pa)].maxValues = {hi.x, hi.y, hi.z};
    const int na = add_accessor(model, add_view(model, nrm, layer.normals.size() * 12, TINYGLTF_TARGET_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, layer.vertex_count());
    const int ia = add_accessor(model, add_view(model, idx, layer.indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, layer.indices.size());
    tinygltf::Material mat;
    mat.name = layer.name;
    mat.pbrMetallicRoughness.baseColorFactor = {layer.color_rgb[0] / 255.0, layer.color_rgb[1] / 255.0,
                                                layer.color_rgb[2] / 255.0, 1.0};
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.doubleSided = false;
    model.materials.push_back(mat);
    tinygltf::Primitive prim;
    prim.attributes["POSITION"] = pa;
    prim.attributes["NORMAL"] = na;
    prim.indices = ia;
    prim.material = int(model.materials.size() - 1);
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh mesh;
    mesh.name = layer.name;
    mesh.primitives.push_back(prim);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.name = layer.name;
    node.mesh = int(model.meshes.size() - 1);
    node.extras = tinygltf::Value(tinygltf::Value::Object{{"sonovox_label", tinygltf::Value(int(layer.label))}});
    model.nodes.push_back(node);
    scene.nodes.push_back(int(model.nodes.size() - 1));
  }
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  std::ostringstream os;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, os, false, true)) {
    return fail(ErrorCode::Internal, path, ": tinygltf could not serialise the mesh");
  }
  const std::string bytes = os.str();
  return write_bytes_atomically(path, bytes.data(), bytes.size());
}

Result<MeshSet> read_glb(const std::string& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF gltf;
  std::string err, warn;
  if (!gltf.LoadBinaryFromFile(&model, &err, &warn, path)) {
    return fail(ErrorCode::InvalidArgument, path, ": not a readable .glb: ", err);
  }
  MeshSet set;
  for (const tinygltf::Node& node : model.nodes) {
    if (node.mesh < 0) continue;
    const tinygltf::Mesh& mesh = model.meshes.at(size_t(node.mesh));
    if (mesh.primitives.size() != 1) {
      return fail(ErrorCode::Unsupported, path, ": mesh '", mesh.name, "' has ", mesh.primitives.size(), " primitives, expected 1");
    }
    const tinygltf::Primitive& prim = mesh.primitives[0];
    SurfaceMesh layer;
    layer.name = node.name;
    if (node.extras.Has("sonovox_label")) layer.label = uint8_t(node.extras.Get("sonovox_label").GetNumberAsInt());
    if (prim.material >= 0) {
      const auto& c = model.materials.at(size_t(prim.material)).pbrMetallicRoughness.baseColorFactor;
      for (int k = 0; k < 3; ++k) layer.color_rgb[size_t(k)] = uint8_t(std::lround(c[size_t(k)] * 255.0));
    }
    auto find = [&](const char* name) { auto it = prim.attributes.find(name); return it == prim.attributes.end() ? -1 : it->second; };
    auto pos = read_accessor<float>(model, find("POSITION"), 3, TINYGLTF_COMPONENT_TYPE_FLOAT, path);
    if (!pos) return pos.error();
    auto nrm = read_accessor<float>(model, find("NORMAL"), 3, TINYGLTF_COMPONENT_TYPE_FLOAT, path);
    if (!nrm) return nrm.error();
    auto idx = read_accessor<uint32_t>(model, prim.indices, 1, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, path);
    if (!idx) return idx.error();
    layer.positions_mm.resize(pos->size() / 3);
    layer.normals.resize(nrm->size() / 3);
    std::memcpy(layer.positions_mm.data(), pos->data(), pos->size() * 4);
    std::memcpy(layer.normals.data(), nrm->data(), nrm->size() * 4);
    layer.indices = std::move(*idx);
    for (uint32_t i : layer.indices) {
      if (i >= layer.positions_mm.size()) return fail(ErrorCode::InvalidArgument, path, ": index ", i, " out of range in '", layer.name, "'");
    }
    set.layers.push_back(std::move(layer));
  }
  return set;
}

Status write_ply(const MeshSet& set, const std::string& path) {
  return write_file_atomically(path, [&](FILE* f) -> Status {
    std::ostringstream h;
    h << "ply\nformat binary_little_endian 1.0\ncomment sonovox mesh, mm, body world frame\n";
    for (const auto& l : set.layers) {
      h << "comment layer " << int(l.label) << " " << int(l.color_rgb[0]) << " " << int(l.color_rgb[1]) << " "
        << int(l.color_rgb[2]) << " " << l.name << "\n";
    }
    h << "element vertex " << set.vertex_count() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar label\n"
      << "element face " << set.triangle_count() << "\nproperty list uchar uint vertex_indices\nend_header\n";
    const std::string header = h.str();
    if (std::fwrite(header.data(), 1, header.size(), f) != header.size()) return fail(ErrorCode::Io, path, ": write failed");
    std::vector<unsigned char> buf;
    for (const auto& l : set.layers) {
      buf.resize(l.vertex_count() * 28);
      for (size_t v = 0; v < l.vertex_count(); ++v) {
        unsigned char* p = buf.data() + v * 28;
        std::memcpy(p, &l.positions_mm[v], 12);
        std::memcpy(p + 12, &l.normals[v], 12);
        p[24] = l.color_rgb[0], p[25] = l.color_rgb[1], p[26] = l.color_rgb[2], p[27] = l.label;
      }
      if (std::fwrite(buf.data(), 1, buf.size(), f) != buf.size()) return fail(ErrorCode::Io, path, ": write failed");
    }
    uint32_t base = 0;
    for (const auto& l : set.layers) {
      buf.resize(l.triangle_count() * 13);
      for (size_t t = 0; t < l.triangle_count(); ++t) {
        unsigned char* p = buf.data() + t * 13;
        p[0] = 3;
        for (int k = 0; k < 3; ++k) {
          const uint32_t i = l.indices[t * 3 + size_t(k)] + base;
          std::memcpy(p + 1 + 4 * k, &i, 4);
        }
      }
      if (std::fwrite(buf.data(), 1, buf.size(), f) != buf.size()) return fail(ErrorCode::Io, path, ": write failed");
      base += uint32_t(l.vertex_count());
    }
    return ok_status();
  });
}

Result<MeshSet> read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorCode::NotFound, path, ": cannot open");
  std::string line;
  size_t nv = 0, nf = 0;
  std::vector<SurfaceMesh> layers;
  std::vector<std::string> props;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (line_no == 1 && word != "ply") return fail(ErrorCode::InvalidArgument, path, ": not a PLY file");
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt != "binary_little_endian") return fail(ErrorCode::Unsupported, path, ": PLY format '", fmt, "', expected binary_little_endian");
    } else if (word == "comment") {
      std::string kind;
      ls >> kind;
      if (kind != "layer") continue;
      SurfaceMesh l;
      int label, r, g, b;
      ls >> label >> r >> g >> b;
      std::getline(ls >> std::ws, l.name);
      l.label = uint8_t(label);
      l.color_rgb = {uint8_t(r), uint8_t(g), uint8_t(b)};
      layers.push_back(std::move(l));
    } else if (word == "element") {
      std::string what;
      size_t n;
      ls >> what >> n;
      (what == "vertex" ? nv : nf) = n;
    } else if (word == "property") {
      props.push_back(line);
    } else if (word == "end_header") {
      break;
    }
  }
  if (props.size() != 11) return fail(ErrorCode::Unsupported, path, ": PLY has ", props.size(), " properties, expected sonovox's 11");
  std::array<int, 256> slot;
  slot.fill(-1);
  for (size_t i = 0; i < layers.size(); ++i) slot[layers[i].label] = int(i);
  std::vector<unsigned char> buf(nv * 28);
  in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(buf.size()));
  if (size_t(in.gcount()) != buf.size()) return fail(ErrorCode::InvalidArgument, path, ": vertex data ends early");
  std::vector<uint32_t> local(nv);
  std::vector<uint8_t> vlabel(nv);
  for (size_t v = 0; v < nv; ++v) {
    const unsigned char* p = buf.data() + v * 28;
    const uint8_t label = p[27];
    if (slot[label] < 0) {
      slot[label] = int(layers.size());
      layers.push_back(SurfaceMesh{});
      layers.back().label = label;
    }
    SurfaceMesh& l = layers[size_t(slot[label])];
    glm::vec3 pos, n;
    std::memcpy(&pos, p, 12);
    std::memcpy(&n, p + 12, 12);
    local[v] = uint32_t(l.positions_mm.size());
    vlabel[v] = label;
    l.positions_mm.push_back(pos);
    l.normals.push_back(n);
  }
  for (size_t t = 0; t < nf; ++t) {
    unsigned char f[13];
    in.read(reinterpret_cast<char*>(f), 13);
    if (in.gcount() != 13 || f[0] != 3) return fail(ErrorCode::InvalidArgument, path, ": face ", t, " is truncated or not a triangle");
    uint32_t idx[3];
    std::memcpy(idx, f + 1, 12);
    for (uint32_t i : idx) {
      if (i >= nv) return fail(ErrorCode::InvalidArgument, path, ": face ", t, " refers to vertex ", i, " of ", nv);
    }
    SurfaceMesh& l = layers[size_t(slot[vlabel[idx[0]]])];
    for (uint32_t i : idx) l.indices.push_back(local[i]);
  }
  MeshSet set;
  set.layers = std::move(layers);
  return set;
}

Status write_mesh(const MeshSet& set, const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".glb") return write_glb(set, path);
  if (ext == ".ply") return write_ply(set, path);
  return fail(ErrorCode::InvalidArgument, "output '", path, "' must end in .glb or .ply");
}

}  // namespace sonovox
