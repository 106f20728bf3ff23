// The C ABI against the engine's C++ API: the same scan through svx_simulator_scan and through
// sonovox::Scanner (same body, probe, placement, seed) gives the same image, labels, mask and envelope
// bit for bit. Also compiles sonovox.h as C++ (-pedantic -Werror).
#include <cstring>
#include <vector>

#include "capi_test.h"
#include "sonovox/gpu/gpu.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/body.h"

int main() {
  svx_probe_desc pd{};
  svx_placement pl{};
  liver_view(&pd, &pl);
  pd.lines = 192;
  pd.samples = 768;
  pd.image_width = 400;
  pd.image_height = 300;
  const size_t px = size_t(pd.image_width) * pd.image_height;
  const size_t bins = size_t(pd.lines) * pd.samples;
  std::vector<uint8_t> image(px), labels(px), mask(px);
  std::vector<float> envelope(bins);
  svx_frame_info info{};
  info.struct_size = sizeof info;
  {
    svx_context_desc cd{};
    svx_context_desc_init(&cd);
    cd.flags = SVX_CONTEXT_VALIDATION;
    svx_context* ctx = nullptr;
    REQUIRE_OK(nullptr, svx_context_create(&cd, &ctx));
    svx_body* body = nullptr;
    REQUIRE_OK(ctx, svx_body_load(ctx, "phantom", &body));
    svx_simulator_desc sd{};
    svx_simulator_desc_init(&sd);
    sd.body = body;
    svx_simulator* sim = nullptr;
    REQUIRE_OK(ctx, svx_simulator_create(ctx, &sd, &sim));
    svx_scan_output out{};
    svx_scan_output_init(&out);
    out.image = image.data(); out.image_size = px;
    out.labels = labels.data(); out.labels_size = px;
    out.mask = mask.data(); out.mask_size = px;
    out.envelope = envelope.data(); out.envelope_size = bins;
    out.info = &info;
    REQUIRE_OK(ctx, svx_simulator_scan(sim, &pd, &pl, &out));
    svx_simulator_destroy(sim);
    svx_body_destroy(body);
    svx_context_destroy(ctx);
  }

  // The same through the C++ API.
  using namespace sonovox;
  auto ctx = gpu::Context::create({.validation = true});
  if (!ctx) { std::fprintf(stderr, "context: %s\n", ctx.error().message.c_str()); return 1; }
  auto body = load_body("phantom");
  if (!body) return 1;
  ProbeDesc probe = probe_preset(ProbeType::Convex);
  probe.depth_mm = pd.depth_mm;
  probe.seed = pd.seed;
  probe.lines = pd.lines;
  probe.samples = pd.samples;
  probe.image_width = pd.image_width;
  probe.image_height = pd.image_height;
  ProbePlacement at{.position_mm = {pl.position_mm[0], pl.position_mm[1], pl.position_mm[2]},
                    .beam = {pl.beam[0], pl.beam[1], pl.beam[2]},
                    .lateral = {pl.lateral[0], pl.lateral[1], pl.lateral[2]}};
  auto snapped = snap_to_skin(*body, at);
  if (!snapped) return 1;
  auto scanner = Scanner::create(*ctx, *body);
  if (!scanner) return 1;
  auto frame = scanner->scan(probe, *snapped);
  if (!frame) { std::fprintf(stderr, "scan: %s\n", frame.error().message.c_str()); return 1; }

  CHECK(frame->image.size() == px);
  CHECK(frame->image == image);
  CHECK(frame->labels == labels);
  CHECK(frame->mask == mask);
  CHECK(frame->envelope.size() == bins && std::memcmp(frame->envelope.data(), envelope.data(), bins * 4) == 0);
  CHECK(frame->frame.position_mm.x == info.position_mm[0] && frame->frame.position_mm.z == info.position_mm[2]);
  CHECK(frame->fan.mm_per_px == info.mm_per_px);
  size_t lit = 0;
  for (uint8_t v : image) lit += v != 0;
  CHECK(lit > px / 5);
  CHECK(ctx->validation_message_count() == 0);
  if (g_failures) std::fprintf(stderr, "%d check(s) failed\n", g_failures);
  return g_failures ? 1 : 0;
}
