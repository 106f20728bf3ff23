#pragma once
// The tissue table: for each AustinMan label (gray value) its name, display colour and acoustic
// properties, each row naming its sources. The built-in table is assets/tissues.tsv, embedded at
// build time.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sonovox/result.h"

namespace sonovox {

struct TissueProperties {
  uint8_t gray = 0;                  // label value in the slices
  std::string name;                  // AustinMan name, e.g. "Liver"
  std::array<uint8_t, 3> color_rgb{};  // display colour
  float speed_m_s = 0;               // speed of sound
  float density_kg_m3 = 0;
  float impedance_mrayl = 0;         // acoustic impedance Z
  float attenuation_db_cm_mhz = 0;   // attenuation slope α
  float speckle_density = 0;         // μ0: scatterer density-like (0..1), NVIDIA ray tracer convention
  float speckle_sigma = 0;           // σ: scatterer amplitude spread
  std::string source;                // citation keys for the values, e.g. "[G] Goss 1978; [N] IT'IS v5.3"
};

class TissueTable {
 public:
  TissueTable() { index_.fill(-1); }
  // Parses the TSV format of assets/tissues.tsv. `origin` names the text in error messages
  // (a path, or "<built-in>"); errors give the line and column.
  static Result<TissueTable> parse(std::string_view tsv, const std::string& origin);
  static Result<TissueTable> load(const std::string& path);
  // The table compiled into the binary from assets/tissues.tsv.
  static const TissueTable& builtin();

  const TissueProperties* find(uint8_t gray) const;
  const TissueProperties* find(std::string_view name) const;
  bool contains(uint8_t gray) const { return find(gray) != nullptr; }
  const std::vector<TissueProperties>& entries() const { return entries_; }
  size_t size() const { return entries_.size(); }
  // Serialises back to the TSV format (round-trips through parse()).
  std::string to_tsv() const;

 private:
  std::vector<TissueProperties> entries_;
  std::array<int16_t, 256> index_;  // gray -> entry index, -1 if absent
};

}  // namespace sonovox
