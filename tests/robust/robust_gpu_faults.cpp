// GPU faults (issue 8): a device-memory allocation that fails and a device that is lost come back through
// the CLI as errors (exit 6 out of memory, 7 device lost) naming the Vulkan call, with nothing written.
// The faults are injected by SONOVOX_GPU_FAULT (sonovox/gpu/fault.h) in the CLI's process.
#include <catch2/generators/catch_generators.hpp>

#include "robust_util.h"

using namespace sonovox;
using namespace sonovox::robust;

namespace {

test::CommandResult cli_with_fault(const std::string& fault, const std::string& args) {
  return test::run_command("SONOVOX_GPU_FAULT=" + fault + " " + test::cli() + " " + args + " 2>&1");
}

const std::string kScan =
    "scan phantom:8 --probe convex --at 250,-70,1150 --beam -1,0,0 --lateral 0,0,1 --snap-to-skin --lines 32 "
    "--samples 128 --image 64,64";

}  // namespace

TEST_CASE("GPU faults: a failed device-memory allocation makes `scan` exit 6 naming the buffer, no files",
          "[robust][gpu-fault]") {
  const std::string fault = GENERATE("alloc:1", "alloc:6");  // the first buffer, and one mid-set-up
  test::ScratchDir out("robust_fault_alloc_scan");
  auto r = cli_with_fault(fault, kScan + " --out " + out.file("us.png") + " --labels " + out.file("labels.png"));
  require_cli_error(r, kOutOfMemory, {"vkAllocateMemory (", "VK_ERROR_OUT_OF_DEVICE_MEMORY"}, out);
}

TEST_CASE("GPU faults: a lost device makes `scan` exit 7 with VK_ERROR_DEVICE_LOST, no files", "[robust][gpu-fault]") {
  const std::string fault = GENERATE("submit:1", "submit:3");
  test::ScratchDir out("robust_fault_lost_scan");
  auto r = cli_with_fault(fault, kScan + " --out " + out.file("us.png"));
  require_cli_error(r, kDeviceLost, {"vkQueueSubmit", "VK_ERROR_DEVICE_LOST"}, out);
}

TEST_CASE("GPU faults: `render` and `mesh --method mc` report allocation failure and device loss",
          "[robust][gpu-fault]") {
  test::ScratchDir out("robust_fault_render_mesh");
  const std::string render = "render phantom:8 --size 64,48 --out " + out.file("view.png");
  const std::string mesh = "mesh phantom:8 --method mc --skin --out " + out.file("skin.glb");
  for (const std::string& cmd : {render, mesh}) {
    INFO(cmd);
    require_cli_error(cli_with_fault("alloc:2", cmd), kOutOfMemory, {"VK_ERROR_OUT_OF_DEVICE_MEMORY"}, out);
    require_cli_error(cli_with_fault("submit:2", cmd), kDeviceLost, {"VK_ERROR_DEVICE_LOST"}, out);
  }
}

TEST_CASE("GPU faults: a malformed SONOVOX_GPU_FAULT is named on stderr and injects nothing", "[robust][gpu-fault]") {
  test::ScratchDir out("robust_fault_bad_spec");
  auto r = cli_with_fault("alloc:zero", kScan + " --out " + out.file("us.png"));
  INFO(r.out);
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, ContainsSubstring("ignoring SONOVOX_GPU_FAULT='alloc:zero'"));
  CHECK(out.entries() == std::vector<std::string>{"us.png"});
}
