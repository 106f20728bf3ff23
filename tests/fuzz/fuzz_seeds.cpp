// Writes the seed corpora of the fuzz targets into OUT/<target>/ (scripts/fuzz runs it): small PNG slices
// and a stack cut from the built-in phantom, small .vdb files, the phantom rig and a tiny rig as .gltf and
// .glb, the shipped poses, scan argument lines and C ABI call programs. Nothing comes from AustinMan.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sonovox/volume/phantom.h"
#include "sonovox/volume/png_stack.h"
#include "sonovox/volume/vdb_io.h"
#if SONOVOX_FUZZ_HAVE_RIG
#include "sonovox/rig/gltf_io.h"
#include "sonovox/rig/posed_body.h"
#endif

namespace fs = std::filesystem;
using namespace sonovox;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void put(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

void must(const Status& st) {
  if (!st.ok()) {
    std::fprintf(stderr, "fuzz_seeds: %s\n", st.error().message.c_str());
    std::exit(1);
  }
}

// A w x h axial slice of the phantom at height z (mm), pixel s mm, centred on the trunk.
std::vector<uint8_t> phantom_slice(int w, int h, double z, double s) {
  std::vector<uint8_t> px(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      px[size_t(y) * w + x] = phantom_label_at({(x - w / 2 + 0.5) * s, (y - h / 2 + 0.5) * s, z});
  return px;
}

std::string png_bytes(const fs::path& tmp, int w, int h, const std::vector<uint8_t>& px, bool rgb = false) {
  if (rgb) {
    std::vector<uint8_t> c(px.size() * 3);
    for (size_t i = 0; i < px.size(); ++i) c[3 * i] = c[3 * i + 1] = c[3 * i + 2] = px[i];
    must(write_png_rgb(tmp.string(), w, h, c.data()));
  } else {
    must(write_png_gray(tmp.string(), w, h, px.data()));
  }
  std::string b = read_text(tmp);
  fs::remove(tmp);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds OUT_DIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  fs::create_directories(out);
  const fs::path tmp = out / "tmp.png";

  // PNG slices: phantom cross-sections (trunk, thighs), one RGB, one 1x1.
  put(out / "fuzz_png_slice/trunk.png", png_bytes(tmp, 24, 16, phantom_slice(24, 16, 1200, 16)));
  put(out / "fuzz_png_slice/thigh.png", png_bytes(tmp, 16, 12, phantom_slice(16, 12, 600, 24)));
  put(out / "fuzz_png_slice/rgb.png", png_bytes(tmp, 8, 8, phantom_slice(8, 8, 1200, 40), true));
  put(out / "fuzz_png_slice/one.png", png_bytes(tmp, 1, 1, {136}));

  // A 3-slice stack (parts joined by SVXSLICE; the first byte of a part picks the file name).
  {
    std::string s;
    for (int k = 0; k < 3; ++k) {
      if (k) s += "SVXSLICE";
      s += char(1);  // stride-2 names
      s += png_bytes(tmp, 12, 10, phantom_slice(12, 10, 1100 + 40 * k, 30));
    }
    put(out / "fuzz_png_stack/three.bin", s);
    put(out / "fuzz_png_stack/one.bin", std::string(1, char(0)) + png_bytes(tmp, 6, 6, phantom_slice(6, 6, 1200, 60)));
  }

  // .vdb: the phantom at 64 mm and a tiny from_slices volume.
  {
    auto ph = make_phantom({64.0, 0});
    if (!ph.ok()) return 1;
    fs::create_directories(out / "fuzz_vdb");
    must(write_vdb(*ph, (out / "fuzz_vdb/phantom64.vdb").string()));
    SliceStackGeometry g{4, 3, 2, 2.0, {0, 0, 0}};
    auto v = LabelVolume::from_slices(g, [](int k, uint8_t* o) {
      for (int i = 0; i < 12; ++i) o[i] = (i + k) % 3 ? 180 : 0;
      return ok_status();
    });
    if (!v.ok()) return 1;
    v->set_tissues(TissueTable::builtin());
    must(write_vdb(*v, (out / "fuzz_vdb/tiny.vdb").string()));
  }

#if SONOVOX_FUZZ_HAVE_RIG
  // Rigs: the phantom rig as .gltf and .glb, and the same without its skin mesh.
  {
    auto rig = load_rig_spec("phantom");
    if (!rig.ok()) return 1;
    fs::create_directories(out / "fuzz_gltf");
    must(save_rig(*rig, (out / "fuzz_gltf/phantom.gltf").string()));
    must(save_rig(*rig, (out / "fuzz_gltf/phantom.glb").string()));
    Rig bare = *rig;
    bare.skin.reset();
    bare.skeleton.joints.resize(std::min<size_t>(bare.skeleton.joints.size(), 3));
    must(save_rig(bare, (out / "fuzz_gltf/bare3.glb").string()));
    must(save_rig(bare, (out / "fuzz_gltf/bare3.gltf").string()));
  }
#endif
  for (const auto& e : fs::directory_iterator(fs::path(SONOVOX_SOURCE_DIR) / "assets/poses")) {
    put(out / "fuzz_pose" / e.path().filename(), read_text(e.path()));
  }
  put(out / "fuzz_pose/quat.json",
      R"({"name":"q","joints":{"spine":{"quat_wxyz":[0.9659,0,0.2588,0]}},"root":{"translation_mm":[1,2,3]}})");

  put(out / "fuzz_probe_args/convex.txt",
      "--probe convex --at 120,-60,1150 --beam -1,0,0 --lateral 0,0,1 --depth-mm 120 --lines 64 --samples 256");
  put(out / "fuzz_probe_args/linear.txt",
      "--probe linear --at=90,40,600 --beam=-1,0,0 --lateral=0,1,0 --frequency-mhz 7.5 --gain-db 3 "
      "--tgc 0,1,2,3,4,5,6,7 --dynamic-range-db 50 --focal-depth-mm 20 --image 128,96 --seed 9 --snap-to-skin");
  put(out / "fuzz_probe_args/phased.txt",
      "--probe phased --at 100,20,1300 --beam -1,0.1,0 --lateral 0,0,1 --depth-mm 160 --out x.png --json");

  // C ABI programs: load phantom:32 -> simulator -> scan; with the rig, pose and breath; slices.
  auto bytes = [](std::initializer_list<int> v, size_t pad, char fill) {
    std::string s;
    for (int x : v) s += char(x);
    return s + std::string(pad, fill);
  };
  // op 0 load body (slot, spec), 6 simulator, 10 scan (type, mode bits, lines, samples, image...), 8 pose,
  // 9 breath, 4 rig, 12 slice, 13 stages, 2 info.
  put(out / "fuzz_capi/scan.bin", bytes({0, 0, 0, 6, 0, 0, 10, 0, 0, 8, 48, 16, 16, 6}, 40, 1));
  put(out / "fuzz_capi/rig.bin", bytes({0, 0, 0, 4, 0, 6, 0, 1, 8, 0, 9, 0, 64, 0, 10, 1, 0, 16, 32, 16, 16}, 40, 2));
  put(out / "fuzz_capi/slice.bin", bytes({0, 1, 0, 6, 1, 0, 12, 0, 32, 32, 0, 64, 0, 16, 13, 3, 2, 1, 1, 1}, 0, 0));
  std::printf("fuzz_seeds: wrote %s\n", out.c_str());
  return 0;
}
