#pragma once
// Probe options shared by `sonovox scan`, `render` and `sim`: the probe type and its imaging parameters
// (--probe --depth-mm --frequency-mhz --bandwidth --aperture-mm --slice-thickness-mm --gain-db --tgc
// --dynamic-range-db --focal-depth-mm --lines --samples --seed --image) and its placement (--at --beam --lateral).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "cli_util.h"
#include "sonovox/result.h"
#include "sonovox/ultrasound/probe.h"

namespace sonovox::cli {

// The option names above (to pass to parse_args).
const std::vector<std::string>& probe_option_names();

// A non-negative integer; errors name the option.
Result<uint32_t> parse_count(const std::string& option, const std::string& text);
// Exactly 8 comma-separated dB values.
Status parse_tgc(const std::string& text, std::array<double, 8>& out);
// Applies the numeric options to `p` (the preset of the chosen probe type) and validates it.
Status apply_probe_options(const Args& a, ProbeDesc& p);
// The preset of --probe (convex by default) with the numeric options applied.
Result<ProbeDesc> probe_from_args(const Args& a);
// --at, --beam, --lateral (all three required), validated.
Result<ProbePlacement> placement_from_args(const Args& a);

}  // namespace sonovox::cli
