// Tests of the tissue table: the built-in table against the AustinMan label list, the acoustic
// constraints the simulation relies on, and the parser's error messages.
#include <catch2/catch_test_macros.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sonovox/volume/tissue_table.h"

using sonovox::ErrorCode;
using sonovox::TissueProperties;
using sonovox::TissueTable;

namespace {

// The 64 labels of AustinMan v2.6 (shared/austinman/tissues.tsv is the spec; copied, not read).
const std::vector<std::pair<int, std::string>> kAustinManLabels = {
    {0, "ExternalAir"},
    {2, "InternalAir"},
    {4, "Colon"},
    {6, "ColonInternal"},
    {9, "Pons"},
    {10, "Medulla"},
    {11, "Midbrain"},
    {12, "BrainGreyMatter"},
    {15, "Urethra"},
    {16, "Bladder"},
    {20, "Aorta"},
    {24, "Duodenum"},
    {25, "DuodenumInternal"},
    {27, "VentricleAtrium"},
    {28, "BloodVessel"},
    {32, "BrainWhiteMatter"},
    {44, "GallBladder"},
    {52, "Cerebellum"},
    {61, "HeartMuscle"},
    {62, "HeartDCT"},
    {72, "Cornea"},
    {76, "Prostate"},
    {80, "CerebroSpinalFluid"},
    {84, "BoneCortical"},
    {88, "Kidney"},
    {92, "BoneMarrow"},
    {96, "EyeSclera"},
    {99, "DuctusDeferens"},
    {100, "Testis"},
    {108, "Liver"},
    {110, "PeritonealCavity"},
    {111, "Meniscus"},
    {112, "Cartilage"},
    {116, "Lens"},
    {124, "Dura"},
    {128, "LungInflated"},
    {132, "Nail"},
    {136, "Fat"},
    {144, "Esophagus"},
    {148, "Pancreas"},
    {152, "Gland"},
    {156, "Tongue"},
    {160, "Thymus"},
    {164, "SmallIntestine"},
    {165, "SmallIntestineInternal"},
    {168, "Lymph"},
    {172, "Tooth"},
    {179, "ErectileTissue"},
    {180, "Muscle"},
    {181, "Diaphragm"},
    {184, "SpinalCord"},
    {188, "Spleen"},
    {192, "Nerve"},
    {196, "VitreousHumor"},
    {200, "Stomach"},
    {201, "StomachInternal"},
    {204, "SkinDry"},
    {208, "MucousMembrane"},
    {214, "Fascia"},
    {215, "ITBand"},
    {216, "Trachea"},
    {218, "DarkTendon"},
    {219, "DCT"},
    {220, "Tendon"}
};

const char* kHeader =
    "gray\tname\tcolor\tspeed_m_s\tdensity_kg_m3\timpedance_mrayl\tattenuation_db_cm_mhz\tspeckle_density\t"
    "speckle_sigma\tsource\n";

bool is_air(const TissueProperties& t) {
  return t.name == "ExternalAir" || t.name == "InternalAir" || t.name == "ColonInternal";
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

// Parses `body` (after the header) as "test.tsv" and returns the error message (empty when it parsed).
std::string parse_error(const std::string& text) {
  auto r = TissueTable::parse(text, "test.tsv");
  if (r) return {};
  CHECK(r.error().code == ErrorCode::InvalidArgument);
  return r.error().message;
}

const char* kGoodRow = "84\tBoneCortical\t#f0e8d0\t4080\t1900\t7.8\t15\t0.8\t0.5\t[N]\n";

}  // namespace

TEST_CASE("built-in tissue table has exactly the AustinMan labels", "[tissue]") {
  const TissueTable& t = TissueTable::builtin();
  REQUIRE(t.size() == kAustinManLabels.size());
  for (size_t i = 0; i < kAustinManLabels.size(); ++i) {
    const auto& [gray, name] = kAustinManLabels[i];
    INFO("gray " << gray << " " << name);
    const TissueProperties* by_gray = t.find(static_cast<uint8_t>(gray));
    REQUIRE(by_gray != nullptr);
    CHECK(by_gray->name == name);
    CHECK(t.find(std::string_view(name)) == by_gray);
    CHECK(t.entries()[i].gray == gray);  // file order = AustinMan order
  }
  int present = 0;
  for (int g = 0; g < 256; ++g) present += t.contains(static_cast<uint8_t>(g)) ? 1 : 0;
  CHECK(present == 64);
  CHECK(t.find(std::string_view("liver")) == nullptr);  // names are case-sensitive
  CHECK(&TissueTable::builtin() == &t);                 // parsed once
}

TEST_CASE("built-in tissue table respects the acoustic constraints", "[tissue]") {
  const TissueTable& t = TissueTable::builtin();
  for (const char* air : {"ExternalAir", "InternalAir"}) {
    const TissueProperties* a = t.find(std::string_view(air));
    REQUIRE(a != nullptr);
    CHECK(a->impedance_mrayl < 0.001f);
    CHECK(std::abs(a->speed_m_s - 343.f) < 5.f);
    CHECK(a->attenuation_db_cm_mhz >= 5.f);
    CHECK(a->speckle_density == 0.f);
  }
  const TissueProperties* bone = t.find(std::string_view("BoneCortical"));
  REQUIRE(bone != nullptr);
  CHECK(bone->impedance_mrayl >= 6.f);
  CHECK(bone->impedance_mrayl <= 8.f);
  CHECK(bone->attenuation_db_cm_mhz >= 5.f);
  const TissueProperties* lung = t.find(std::string_view("LungInflated"));
  REQUIRE(lung != nullptr);
  CHECK(lung->speed_m_s < 600.f);
  CHECK(lung->impedance_mrayl < 0.5f);
  CHECK(lung->attenuation_db_cm_mhz >= 20.f);
  // At least one bowel content is gas, so that bowel gas shadows.
  int gas_contents = 0;
  for (const char* name : {"ColonInternal", "SmallIntestineInternal", "StomachInternal", "DuodenumInternal"}) {
    const TissueProperties* c = t.find(std::string_view(name));
    REQUIRE(c != nullptr);
    gas_contents += c->impedance_mrayl < 0.001f ? 1 : 0;
  }
  CHECK(gas_contents >= 1);

  for (const TissueProperties& e : t.entries()) {
    INFO(e.name);
    CHECK(!e.source.empty());
    const double calc = double(e.density_kg_m3) * e.speed_m_s / 1e6;
    CHECK(std::abs(e.impedance_mrayl - calc) <= 0.05 * calc);
    CHECK(e.speckle_density >= 0.f);
    CHECK(e.speckle_density <= 1.f);
    if (!is_air(e) && e.name != "LungInflated") {
      CHECK(e.speed_m_s >= 1000.f);
      CHECK(e.speed_m_s <= 4500.f);
      CHECK(e.density_kg_m3 >= 900.f);
    }
  }
  // Display colours tell tissues apart: bone is light, muscle reddish, fat yellowish.
  const auto& muscle = t.find(std::string_view("Muscle"))->color_rgb;
  const auto& fat = t.find(std::string_view("Fat"))->color_rgb;
  CHECK(bone->color_rgb[0] > 200);
  CHECK(muscle[0] > 2 * muscle[2]);
  CHECK(fat[0] > 200);
  CHECK(fat[1] > 150);
  CHECK(fat[2] < 150);
}

TEST_CASE("tissue table round-trips through to_tsv", "[tissue]") {
  const TissueTable& t = TissueTable::builtin();
  auto again = TissueTable::parse(t.to_tsv(), "<to_tsv>");
  REQUIRE(again.ok());
  REQUIRE(again->size() == t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    const TissueProperties& a = t.entries()[i];
    const TissueProperties& b = again->entries()[i];
    INFO(a.name);
    CHECK(a.gray == b.gray);
    CHECK(a.name == b.name);
    CHECK(a.color_rgb == b.color_rgb);
    CHECK(a.speed_m_s == b.speed_m_s);
    CHECK(a.density_kg_m3 == b.density_kg_m3);
    CHECK(a.impedance_mrayl == b.impedance_mrayl);
    CHECK(a.attenuation_db_cm_mhz == b.attenuation_db_cm_mhz);
    CHECK(a.speckle_density == b.speckle_density);
    CHECK(a.speckle_sigma == b.speckle_sigma);
    CHECK(a.source == b.source);
  }
  CHECK(again->to_tsv() == t.to_tsv());
}

TEST_CASE("tissue table parser accepts comments, blank lines and CRLF", "[tissue]") {
  std::string text = std::string("# a comment\n\n") + kHeader + "# another\n" + kGoodRow + "\r\n" +
                     "0\tExternalAir\t#000000\t343\t1.2\t0.0004116\t7.5\t0\t0\tair\r\n";
  auto r = TissueTable::parse(text, "test.tsv");
  REQUIRE(r.ok());
  REQUIRE(r->size() == 2);
  const TissueProperties* bone = r->find(uint8_t{84});
  REQUIRE(bone != nullptr);
  CHECK(bone->color_rgb == std::array<uint8_t, 3>{0xf0, 0xe8, 0xd0});
  CHECK(bone->speed_m_s == 4080.f);
  CHECK(bone->source == "[N]");
  CHECK(r->find(uint8_t{0})->source == "air");
  CHECK(r->find(uint8_t{1}) == nullptr);
}

TEST_CASE("tissue table parse errors name the line and the column", "[tissue]") {
  SECTION("bad header") {
    std::string h = kHeader;
    h.replace(h.find("color"), 5, "colour");
    std::string msg = parse_error("# c\n" + h + kGoodRow);
    CHECK(contains(msg, "test.tsv:2"));
    CHECK(contains(msg, "'color'"));
    CHECK(contains(msg, "'colour'"));
  }
  SECTION("missing header") {
    std::string msg = parse_error("");
    CHECK(contains(msg, "test.tsv"));
    CHECK(contains(msg, "header"));
  }
  SECTION("wrong column count") {
    std::string msg = parse_error(std::string(kHeader) + kGoodRow + "88\tKidney\t#9a4444\t1557\t1050\t1.635\t1\t0.6\t0.3\tx\n");
    CHECK(msg.empty());
    msg = parse_error(std::string(kHeader) + kGoodRow + "88\tKidney\t#9a4444\t1557\t1050\t1.635\t1\t0.6\t0.3\n");
    CHECK(contains(msg, "test.tsv:3"));
    CHECK(contains(msg, "'source'"));
    CHECK(contains(msg, "found 9"));
    msg = parse_error(std::string(kHeader) + "88\tKidney\t#9a4444\t1557\t1050\t1.635\t1\t0.6\t0.3\tx\textra\n");
    CHECK(contains(msg, "test.tsv:2"));
    CHECK(contains(msg, "'source'"));
    CHECK(contains(msg, "found 11"));
  }
  SECTION("non-numeric speed") {
    std::string msg = parse_error(std::string(kHeader) + "84\tBoneCortical\t#f0e8d0\tfast\t1900\t7.8\t15\t0.8\t0.5\tx\n");
    CHECK(contains(msg, "test.tsv:2"));
    CHECK(contains(msg, "'speed_m_s'"));
    CHECK(contains(msg, "'fast'"));
  }
  SECTION("negative density") {
    std::string msg = parse_error(std::string(kHeader) + "84\tBoneCortical\t#f0e8d0\t4080\t-1\t7.8\t15\t0.8\t0.5\tx\n");
    CHECK(contains(msg, "test.tsv:2"));
    CHECK(contains(msg, "'density_kg_m3'"));
  }
  SECTION("speckle density above 1") {
    std::string msg = parse_error(std::string(kHeader) + "84\tBoneCortical\t#f0e8d0\t4080\t1900\t7.8\t15\t1.5\t0.5\tx\n");
    CHECK(contains(msg, "test.tsv:2"));
    CHECK(contains(msg, "'speckle_density'"));
  }
  SECTION("duplicate gray") {
    std::string msg = parse_error(std::string(kHeader) + kGoodRow + "\n" +
                                  "84\tOtherBone\t#ffffff\t4000\t1900\t7.6\t15\t0.8\t0.5\tx\n");
    CHECK(contains(msg, "test.tsv:4"));
    CHECK(contains(msg, "'gray'"));
    CHECK(contains(msg, "duplicate"));
  }
  SECTION("duplicate name") {
    std::string msg = parse_error(std::string(kHeader) + kGoodRow +
                                  "85\tBoneCortical\t#ffffff\t4000\t1900\t7.6\t15\t0.8\t0.5\tx\n");
    CHECK(contains(msg, "test.tsv:3"));
    CHECK(contains(msg, "'name'"));
  }
  SECTION("gray out of range") {
    std::string msg = parse_error(std::string(kHeader) + "300\tBoneCortical\t#f0e8d0\t4080\t1900\t7.8\t15\t0.8\t0.5\tx\n");
    CHECK(contains(msg, "test.tsv:2"));
    CHECK(contains(msg, "'gray'"));
    CHECK(contains(msg, "300"));
  }
  SECTION("bad colour") {
    for (const char* colour : {"f0e8d0", "#f0e8d", "#f0e8dz", "#f0e8d00"}) {
      INFO(colour);
      std::string msg = parse_error(std::string(kHeader) + "84\tBoneCortical\t" + colour +
                                    "\t4080\t1900\t7.8\t15\t0.8\t0.5\tx\n");
      CHECK(contains(msg, "test.tsv:2"));
      CHECK(contains(msg, "'color'"));
    }
  }
}

TEST_CASE("tissue table load reports missing files with the path", "[tissue]") {
  auto r = TissueTable::load("/nonexistent/dir/tissues.tsv");
  REQUIRE(!r.ok());
  CHECK(r.error().code == ErrorCode::NotFound);
  CHECK(contains(r.error().message, "/nonexistent/dir/tissues.tsv"));
}

TEST_CASE("tissue table load reads a file", "[tissue]") {
  const std::string path = (std::filesystem::temp_directory_path() / "sonovox_test_tissue_table_load.tsv").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    REQUIRE(f != nullptr);
    const std::string text = std::string(kHeader) + kGoodRow;
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  }
  auto r = TissueTable::load(path);
  std::remove(path.c_str());
  REQUIRE(r.ok());
  CHECK(r->size() == 1);
  CHECK(r->find(std::string_view("BoneCortical")) != nullptr);
}
