// Fuzz target: random call sequences on the C ABI (plugins/capi/include/sonovox/sonovox.h). The input is a
// little program: each byte picks a call, the following bytes its arguments (slots, enums, doubles that may
// be NaN/Inf, struct sizes, buffer sizes, fuzzed strings). Host contract kept: objects are destroyed only
// after what depends on them (a simulator before its body and rig). Every call must return a status and
// leave svx_last_error a valid string; crashes, sanitizer reports and leaks are findings.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "sonovox/sonovox.h"

namespace {

struct Reader {
  const uint8_t* p;
  size_t n;
  bool empty() const { return n == 0; }
  uint8_t u8() {
    if (!n) return 0;
    --n;
    return *p++;
  }
  uint32_t u32() { return uint32_t(u8()) | uint32_t(u8()) << 8 | uint32_t(u8()) << 16 | uint32_t(u8()) << 24; }
  // Mostly plausible values, sometimes raw bits (NaN, Inf, huge, denormal).
  double num(double scale) {
    const uint8_t k = u8();
    if (k < 200) return (double(int8_t(u8())) / 127.0) * scale;
    if (k < 210) return std::nan("");
    if (k < 220) return (k & 1) ? INFINITY : -INFINITY;
    uint64_t bits = uint64_t(u32()) | uint64_t(u32()) << 32;
    double d;
    std::memcpy(&d, &bits, 8);
    return d;
  }
  std::string str(size_t max) {
    const size_t len = std::min<size_t>(u8() % (max + 1), n);
    std::string s(reinterpret_cast<const char*>(p), len);
    p += len;
    n -= len;
    return s;
  }
};

svx_context* context() {
  static svx_context* ctx = [] {
    svx_context_desc d{};
    d.struct_size = sizeof d;
    if (svx_context_desc_init(&d) != SVX_OK) std::abort();
    svx_context* c = nullptr;
    if (svx_context_create(&d, &c) != SVX_OK || !c) std::abort();
    return c;
  }();
  return ctx;
}

// Coarse phantoms keep an input (body, rig ownership field, scans on lavapipe) well under a second.
const char* const kBodySpecs[] = {"phantom:64", "phantom:48", "phantom:0", "phantom:-3", "phantom:abc",
                                  "",           "/nonexistent/body.vdb", "phantom:1e308", "phantom:64"};
const char* const kRigSpecs[] = {"phantom", "/nonexistent.glb", "", "phantom.gltf"};
const char* const kPoses[] = {R"({"name":"a","joints":{"upper_arm.L":{"euler_deg":[-90,0,0]}}})",
                              R"({"name":"b","joints":{"nope":{"euler_deg":[0,0,0]}}})",
                              R"({"name":"c","root":{"translation_mm":[10,0,0],"euler_deg":[0,0,5]}})",
                              "{", "null", R"({"joints":{"spine":{"quat_wxyz":[2,0,0,0]}}})"};

void check_error_text(svx_context* ctx) {
  const char* e = svx_last_error(ctx);
  if (!e) std::abort();
  (void)std::strlen(e);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  svx_context* ctx = context();
  Reader in{data, size};
  svx_body* bodies[2] = {};
  svx_rig* rig = nullptr;
  svx_simulator* sim = nullptr;  // uses sim_body (and rig when sim_rig)
  int sim_body = -1;
  bool sim_rig = false;
  std::vector<uint8_t> buf;
  std::vector<float> env;
  for (int step = 0; step < 24 && !in.empty(); ++step) {
    const uint8_t op = in.u8() % 16;
    switch (op) {
      case 0: {  // load a body into a free slot
        const int slot = in.u8() & 1;
        if (bodies[slot] || sim_body == slot) break;
        const uint8_t k = in.u8();
        const std::string spec = k < 240 ? kBodySpecs[k % 9] : in.str(24);
        svx_body_load(ctx, spec.c_str(), (k & 16) ? nullptr : &bodies[slot]);
        break;
      }
      case 1: {  // destroy a body (never one a simulator uses)
        const int slot = in.u8() & 1;
        if (sim && sim_body == slot) break;
        svx_body_destroy(bodies[slot]);
        bodies[slot] = nullptr;
        break;
      }
      case 2: {
        svx_body_info info{};
        info.struct_size = (in.u8() & 1) ? uint32_t(sizeof info) : in.u8();
        svx_body_get_info(bodies[in.u8() & 1], (in.u8() & 7) ? &info : nullptr);
        break;
      }
      case 3: {
        const double p[3] = {in.num(400), in.num(400), in.num(2000)};
        uint8_t label = 0;
        svx_body_label_at(bodies[in.u8() & 1], p, &label);
        break;
      }
      case 4: {
        if (rig) break;
        const uint8_t k = in.u8();
        svx_rig_load(ctx, kRigSpecs[k % 4], &rig);
        break;
      }
      case 5:  // destroy the rig (never one a simulator uses)
        if (sim && sim_rig) break;
        svx_rig_destroy(rig);
        rig = nullptr;
        break;
      case 6: {  // create a simulator
        if (sim) break;
        const int slot = in.u8() & 1;
        svx_simulator_desc d{};
        d.struct_size = sizeof d;
        svx_simulator_desc_init(&d);
        d.body = bodies[slot];
        const uint8_t k = in.u8();
        d.rig = (k & 1) ? rig : nullptr;
        d.mapping = svx_mapping_mode((k >> 1) % 5);
        if (svx_simulator_create(ctx, &d, &sim) == SVX_OK && sim) {
          sim_body = slot;
          sim_rig = d.rig != nullptr;
        } else {
          sim = nullptr;
        }
        break;
      }
      case 7:
        svx_simulator_destroy(sim);
        sim = nullptr;
        sim_body = -1;
        sim_rig = false;
        break;
      case 8: {
        const uint8_t k = in.u8();
        const std::string text = k < 200 ? kPoses[k % 6] : in.str(64);
        svx_simulator_set_pose_json(sim, (k & 64) && k < 200 ? nullptr : text.c_str());
        break;
      }
      case 9:
        svx_simulator_set_breath(sim, in.num(3), svx_breath_model(in.u8() % 4));
        break;
      case 10: {  // scan
        svx_probe_desc p{};
        p.struct_size = sizeof p;
        svx_probe_preset(svx_probe_type(in.u8() % 4), &p);
        const uint8_t m = in.u8();
        p.lines = (m & 1) ? in.u32() : 8 + in.u8() % 56;
        p.samples = (m & 2) ? in.u32() : 16 + in.u8() % 240;
        p.image_width = (m & 4) ? in.u32() : 16 + in.u8() % 112;
        p.image_height = (m & 4) ? in.u32() : 16 + in.u8() % 112;
        if (m & 8) p.depth_mm = in.num(300);
        if (m & 16) p.frequency_mhz = in.num(20);
        if (m & 32) p.tgc_db[in.u8() % 8] = in.num(60);
        if (m & 64) p.elevation_samples = in.u8() % 9;
        if (m & 128) p.struct_size = in.u8();
        svx_placement pl{};
        pl.struct_size = sizeof pl;
        svx_placement_init(&pl);
        pl.flags = in.u8() & 1;
        pl.position_mm[0] = 120 + in.num(200);
        pl.position_mm[1] = in.num(200);
        pl.position_mm[2] = 1100 + in.num(600);
        pl.beam[0] = -1 + in.num(1);
        pl.lateral[2] = 1 + in.num(1);
        const size_t px = size_t(p.image_width) * p.image_height;
        const size_t ne = size_t(p.lines) * p.samples;
        const uint8_t b = in.u8();
        buf.assign(px < (1u << 24) ? px : 0, 0);
        env.assign(ne < (1u << 22) ? ne : 0, 0.f);
        svx_frame_info info{};
        info.struct_size = sizeof info;
        svx_scan_output out{};
        out.struct_size = sizeof out;
        svx_scan_output_init(&out);
        out.image = buf.data();
        out.image_size = (b & 1) ? buf.size() / 2 : buf.size();
        out.envelope = (b & 2) ? env.data() : nullptr;
        out.envelope_size = env.size();
        out.info = (b & 4) ? &info : nullptr;
        const svx_status st = svx_simulator_scan(sim, &p, &pl, (b & 8) ? nullptr : &out);
        if (st == SVX_OK && out.envelope) {
          for (float v : env)
            if (!std::isfinite(v)) std::abort();  // a scan that succeeds has a finite envelope
        }
        break;
      }
      case 11: {
        svx_placement pl{};
        pl.struct_size = sizeof pl;
        svx_placement_init(&pl);
        for (double& v : pl.position_mm) v = in.num(1500);
        for (double& v : pl.beam) v = in.num(1);
        for (double& v : pl.lateral) v = in.num(1);
        svx_placement out{};
        out.struct_size = sizeof out;
        svx_simulator_snap_to_skin(sim, &pl, in.num(2000), &out);
        break;
      }
      case 12: {
        svx_slice_desc d{};
        d.struct_size = sizeof d;
        svx_slice_desc_init(&d);
        d.width_px = (in.u8() & 1) ? in.u32() : in.u8() % 64;
        d.height_px = in.u8() % 64;
        d.pixel_mm = in.num(8);
        for (double& v : d.normal) v = in.num(1);
        const size_t need = size_t(d.width_px) * d.height_px;
        buf.assign(need < (1u << 20) ? need : 16, 0);
        svx_simulator_slice(sim, &d, buf.data(), (in.u8() & 1) ? buf.size() : buf.size() / 3);
        break;
      }
      case 13: {
        uint32_t count = 0;
        svx_simulator_stage_count(sim, &count);
        const char* name = nullptr;
        double ms = 0;
        svx_simulator_stage(sim, in.u8(), &name, &ms);
        break;
      }
      case 14: {
        uint32_t count = 0;
        svx_rig_joint_count(rig, &count);
        char name[64];
        svx_rig_joint_name(rig, in.u8(), (in.u8() & 1) ? name : nullptr, in.u8() % 65);
        break;
      }
      default:
        svx_simulator_set_mapping(sim, svx_mapping_mode(in.u8() % 6));
        (void)svx_status_string(svx_status(int8_t(in.u8())));
        break;
    }
    check_error_text(ctx);
  }
  svx_simulator_destroy(sim);
  svx_rig_destroy(rig);
  for (svx_body* b : bodies) svx_body_destroy(b);
  return 0;
}
