// One measurement of loading a PNG label stack, as JSON on stdout:
//   bench_load grid  FOLDER   → LabelVolume (sparse OpenVDB uint8 grid), the product's path
//   bench_load dense FOLDER   → the same slices decoded into one dense uint8 array (the baseline)
// Each mode runs in its own process so that peak RSS belongs to it alone (bench/load.py drives both).
#include <sys/resource.h>

#include <chrono>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include "sonovox/volume/png_stack.h"

using namespace sonovox;

static uint64_t peak_rss_bytes() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return uint64_t(ru.ru_maxrss) * 1024;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: bench_load grid|dense FOLDER\n";
    return 2;
  }
  const std::string mode = argv[1], folder = argv[2];
  nlohmann::json j;
  j["mode"] = mode;
  j["folder"] = folder;
  const auto t0 = std::chrono::steady_clock::now();
  if (mode == "grid") {
    auto v = load_png_stack({folder});
    if (!v) {
      std::cerr << v.error().message << "\n";
      return 1;
    }
    j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["data_bytes"] = v->memory_bytes();
    j["active_voxels"] = v->active_voxels();
    j["leaf_nodes"] = v->leaf_count();
  } else if (mode == "dense") {
    auto files = list_png_stack(folder);
    if (!files) {
      std::cerr << files.error().message << "\n";
      return 1;
    }
    // The first slice gives the size (read whole, then decoded).
    std::ifstream f(files->front().path, std::ios::binary);
    const std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(f), {}};
    auto s0 = decode_png_slice(bytes.data(), bytes.size(), files->front().path);
    if (!s0) {
      std::cerr << s0.error().message << "\n";
      return 1;
    }
    j["width"] = s0->width;
    j["height"] = s0->height;
    const int w = j["width"], h = j["height"];
    const size_t plane = size_t(w) * h;
    std::vector<uint8_t> dense(plane * files->size());
    std::atomic<bool> ok{true};
    tbb::parallel_for(size_t(0), files->size(), [&](size_t k) {
      if (!decode_png_slice_into((*files)[k].path, w, h, dense.data() + k * plane)) ok = false;
    });
    if (!ok) return 1;
    j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["data_bytes"] = dense.size();
    uint64_t active = 0;
    for (uint8_t v : dense) active += v != 0;
    j["active_voxels"] = active;
  } else {
    std::cerr << "unknown mode " << mode << "\n";
    return 2;
  }
  j["peak_rss_bytes"] = peak_rss_bytes();
  std::cout << j.dump() << "\n";
  return 0;
}
