// Speckle is fixed to the tissue in rest space: it moves with the probe's view of the tissue, not with
// the probe; the same seed gives bit-identical frames; the mapping stage really maps the sample points.
#include <cmath>
#include <cstring>

#include <catch2/catch_test_macros.hpp>

#include "gpu_test_util.h"
#include "us_test_util.h"

using namespace sonovox;
using namespace sonovox::test;

namespace {

LabelVolume speckle_block() {
  // Liver-like speckle (mu0 0.7, sigma 0.3, built-in table) with a few inclusions for structure.
  const TissueRow liver{108, "Liver", 1578, 1060, 0.5, 0.7, 0.3};
  const TissueRow fat{136, "Fat", 1450, 950, 0.63, 1.0, 1.0};
  auto label = [](double x, double y, double depth) -> uint8_t {
    const double dx = x - 5, dz = depth - 25;
    return dx * dx + dz * dz + y * y < 36 ? 136 : 108;
  };
  return make_block(40, 10, 0.5, label, make_table({liver, fat}));
}

// A 40 mm linear probe with lines 0.25 mm apart: a 1 mm move is exactly 4 lines.
ProbeDesc sticky_probe() { return linear_probe(40, 161, 45, 768, 6.0); }

}  // namespace

TEST_CASE("moving the probe 1 mm laterally shifts the speckle with it (NCC >= 0.9); same seed is bit-identical, another seed uncorrelated (|NCC| <= 0.1)", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const LabelVolume body = speckle_block();
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  const ProbeDesc p = sticky_probe();
  const UltrasoundFrame a = require_scan(scanner, p, top_placement(0.0));
  const UltrasoundFrame b = require_scan(scanner, p, top_placement(1.0));
  const uint32_t shift = 4, margin = 12, count = p.lines - shift - 2 * margin;
  const uint32_t s0 = sample_at(p, 3), s1 = sample_at(p, 42);
  // Line l + 4 of the first frame looks where line l of the second does.
  const double moved = ncc(envelope_block(a, margin + shift, count, s0, s1), envelope_block(b, margin, count, s0, s1));
  const double unmoved = ncc(envelope_block(a, margin, count, s0, s1), envelope_block(b, margin, count, s0, s1));
  INFO("NCC after following the 1 mm move " << moved << ", without following it " << unmoved);
  CHECK(moved >= 0.9);
  CHECK(unmoved < 0.5);  // the pattern really moved: this is not a blurred, featureless image

  const UltrasoundFrame again = require_scan(scanner, p, top_placement(0.0));
  CHECK(again.image == a.image);
  CHECK(again.labels == a.labels);
  REQUIRE(again.envelope.size() == a.envelope.size());
  CHECK(std::memcmp(again.envelope.data(), a.envelope.data(), a.envelope.size() * sizeof(float)) == 0);

  ProbeDesc other = p;
  other.seed = p.seed + 1;
  const UltrasoundFrame c = require_scan(scanner, other, top_placement(0.0));
  // Compared away from the fat inclusion (x in [-1, 11] mm), whose brightness any seed shares.
  const uint32_t l0 = line_at(p, -18.0), n = line_at(p, -3.0) - l0;
  const double reseeded = ncc(envelope_block(a, l0, n, s0, s1), envelope_block(c, l0, n, s0, s1));
  INFO("NCC with another seed " << reseeded);
  CHECK(std::abs(reseeded) <= 0.1);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}

TEST_CASE("the mapping stage maps posed sample points to rest space: a moved body keeps its speckle", "[vulkan]") {
  auto ctx = gpu::test::make_test_context();
  const LabelVolume body = speckle_block();
  auto scanner = SVX_REQUIRE_OK(Scanner::create(ctx, body));
  CHECK(std::string(scanner.mapping().name()) == "identity");
  const ProbeDesc p = sticky_probe();
  const UltrasoundFrame rest = require_scan(scanner, p, top_placement(0.0));

  // The body moved by (1.5, 0, -2) mm in posed space, the probe moved with it: the same image.
  std::shared_ptr<TranslationMapping> move = SVX_REQUIRE_OK(TranslationMapping::create(ctx));
  move->offset_mm = {1.5, 0.0, -2.0};
  scanner.set_mapping(move);
  CHECK(std::string(scanner.mapping().name()) == "translation");
  ProbePlacement at = top_placement(0.0);
  at.position_mm += move->offset_mm;
  const UltrasoundFrame followed = require_scan(scanner, p, at);
  const uint32_t s0 = sample_at(p, 3), s1 = sample_at(p, 42);
  const double same = ncc(envelope_block(rest, 0, p.lines, s0, s1), envelope_block(followed, 0, p.lines, s0, s1));
  // The probe left where it was: the body moved under it, so the image changes.
  const UltrasoundFrame stayed = require_scan(scanner, p, top_placement(0.0));
  const double changed = ncc(envelope_block(rest, 0, p.lines, s0, s1), envelope_block(stayed, 0, p.lines, s0, s1));
  INFO("NCC probe moved with the body " << same << ", probe left behind " << changed);
  CHECK(same >= 0.99);
  CHECK(changed < 0.5);
  SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
}
