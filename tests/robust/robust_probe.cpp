// Bad-input catalogue, probes and outputs: NaN/Inf placements, zero or negative depth, more lines than the
// device allows, a probe outside the body, and output folders that cannot be written (a path under a
// regular file fails for root too) — each with the exact kind of error, the CLI's exit code, and no file
// or temporary left behind.
#include <cmath>

#include "robust_util.h"
#include "sonovox/ultrasound/probe.h"
#include "sonovox/volume/phantom.h"

using namespace sonovox;
using namespace sonovox::robust;

namespace {

const LabelVolume& phantom8() {
  static const LabelVolume v = [] {
    auto p = make_phantom({8.0});
    REQUIRE(p.ok());
    return std::move(p).value();
  }();
  return v;
}

const std::string kScanAt = " --at 250,-70,1150 --beam -1,0,0 --lateral 0,0,1 --snap-to-skin";
const std::string kSmall = " --lines 32 --samples 128 --image 64,64";

// A folder holding one regular file, "blocker": every output path below it is unwritable.
struct Blocked {
  test::ScratchDir dir;
  explicit Blocked(const std::string& name) : dir(name) { std::ofstream(dir.file("blocker")) << "a file, not a folder"; }
  std::string out(const std::string& leaf) const { return dir.file("blocker/" + leaf); }
};

}  // namespace

TEST_CASE("NaN/Inf in probe placements: a NaN position is refused naming it", "[robust][probe]") {
  ProbePlacement at{.position_mm = {std::nan(""), 0, 1000}, .beam = {-1, 0, 0}, .lateral = {0, 0, 1}};
  require_error(validate(at), ErrorCode::InvalidArgument, {"probe position", "NaN/Inf"});
  require_error(validate(probe_preset(ProbeType::Convex), at), ErrorCode::InvalidArgument, {"probe position"});
}

TEST_CASE("NaN/Inf in probe placements: an infinite beam or lateral axis is refused naming the axis",
          "[robust][probe]") {
  ProbePlacement beam{.position_mm = {200, 0, 1000}, .beam = {-INFINITY, 0, 0}, .lateral = {0, 0, 1}};
  require_error(validate(beam), ErrorCode::InvalidArgument, {"beam axis must be finite"});
  ProbePlacement lat{.position_mm = {200, 0, 1000}, .beam = {-1, 0, 0}, .lateral = {0, std::nan(""), 1}};
  require_error(validate(lat), ErrorCode::InvalidArgument, {"lateral axis must be finite"});
}

TEST_CASE("NaN/Inf in probe placements: the CLI refuses --beam 0,inf,0 with exit 2 and writes nothing",
          "[robust][probe][cli]") {
  test::ScratchDir out("robust_probe_inf_cli");
  auto r = sonovox_cli("scan phantom:8 --probe convex --at 250,-70,1150 --beam 0,inf,0 --lateral 0,0,1" + kSmall +
                       " --out " + out.file("us.png") + " --labels " + out.file("l.png"));
  require_cli_error(r, kInvalid, {"--beam"}, out);
}

TEST_CASE("zero depth: depth_mm 0 is refused naming the parameter and its range", "[robust][probe]") {
  ProbeDesc p = probe_preset(ProbeType::Linear);
  p.depth_mm = 0;
  require_error(validate(p), ErrorCode::InvalidArgument, {"depth_mm", "[1, 400]", "got 0"});
}

TEST_CASE("negative depth: depth_mm -50 on a phased probe, and through the CLI (exit 2, no files)",
          "[robust][probe][cli]") {
  ProbeDesc p = probe_preset(ProbeType::Phased);
  p.depth_mm = -50;
  require_error(validate(p), ErrorCode::InvalidArgument, {"depth_mm", "got -50"});
  test::ScratchDir out("robust_probe_negdepth");
  auto r = sonovox_cli("scan phantom:8 --probe phased --depth-mm -50" + kScanAt + kSmall + " --out " +
                       out.file("us.png") + " --envelope " + out.file("e.f32"));
  require_cli_error(r, kInvalid, {"depth_mm"}, out);
}

TEST_CASE("more lines than allowed: kMaxScanLines + 1 lines, and lines x samples above the device budget",
          "[robust][probe]") {
  ProbeDesc p = probe_preset(ProbeType::Convex);
  p.lines = kMaxScanLines + 1;
  require_error(validate(p), ErrorCode::InvalidArgument, {"lines must be in [2, 1024]", "got 1025"});
  p.lines = kMaxScanLines;
  p.samples = kMaxSamplesPerLine;  // 1024 x 4096 = 4 Mi samples > 2^20
  require_error(validate(p), ErrorCode::InvalidArgument, {"lines x samples = 4194304"});
}

TEST_CASE("more lines than allowed: the CLI refuses --lines 1025 with exit 2 and writes nothing",
          "[robust][probe][cli]") {
  test::ScratchDir out("robust_probe_lines_cli");
  auto r = sonovox_cli("scan phantom:8 --probe convex --lines 1025 --samples 128" + kScanAt + " --out " +
                       out.file("us.png"));
  require_cli_error(r, kInvalid, {"lines"}, out);
}

TEST_CASE("probe outside the body: snap_to_skin looking away from the body is NotFound with the position",
          "[robust][probe]") {
  ProbePlacement above{.position_mm = {0, 0, 2600}, .beam = {0, 0, 1}, .lateral = {1, 0, 0}};  // above the head, up
  require_error(snap_to_skin(phantom8(), above, 500.0), ErrorCode::NotFound, {"no skin surface within 500 mm"});
}

TEST_CASE("probe outside the body: `scan --snap-to-skin` from above the head exits 3 and writes nothing",
          "[robust][probe][cli][vulkan]") {
  test::ScratchDir out("robust_probe_outside_cli");
  auto r = sonovox_cli("scan phantom:8 --probe convex --at 0,0,2600 --beam 0,0,1 --lateral 1,0,0 --snap-to-skin" +
                       kSmall + " --out " + out.file("us.png") + " --labels " + out.file("l.png"));
  require_cli_error(r, kNotFound, {"skin"}, out);
}

TEST_CASE("unwritable output folder: `slice --out` under a regular file exits 4, nothing written",
          "[robust][output][cli]") {
  Blocked b("robust_out_slice");
  auto r = sonovox_cli("slice phantom:8 --origin 0,0,1000 --normal 1,0,0 --up 0,0,1 --size 32,32 --pixel-mm 4 --out " +
                       b.out("labels.png"));
  require_cli_error(r, kIo, {"blocker"}, b.dir, {"blocker"});
}

TEST_CASE("unwritable output folder: `scan --out` under a regular file exits 4, nothing written",
          "[robust][output][cli][vulkan]") {
  Blocked b("robust_out_scan");
  auto r = sonovox_cli("scan phantom:8 --probe convex" + kScanAt + kSmall + " --out " + b.out("us.png") +
                       " --labels " + b.out("l.png"));
  require_cli_error(r, kIo, {"blocker"}, b.dir, {"blocker"});
}

TEST_CASE("unwritable output folder: `mesh --out` under a regular file exits 4, nothing written",
          "[robust][output][cli]") {
  Blocked b("robust_out_mesh");
  auto r = sonovox_cli("mesh phantom:16 --method greedy --skin --out " + b.out("skin.glb"));
  require_cli_error(r, kIo, {"blocker"}, b.dir, {"blocker"});
}

TEST_CASE("unwritable output folder: `convert` to a .vdb under a regular file or in /proc exits 4",
          "[robust][output][cli]") {
  Blocked b("robust_out_convert");
  require_cli_error(sonovox_cli("convert phantom:16 " + b.out("body.vdb")), kIo, {"blocker"}, b.dir, {"blocker"});
  auto proc = sonovox_cli("convert phantom:16 /proc/sonovox_robust/body.vdb");
  CHECK(proc.exit_code == kIo);
  CHECK_THAT(proc.out, ContainsSubstring("/proc/sonovox_robust"));
}
