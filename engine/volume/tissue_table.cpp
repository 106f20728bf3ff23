#include "sonovox/volume/tissue_table.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "sonovox/embedded/tissues_tsv.h"

namespace sonovox {
namespace {

// The columns of assets/tissues.tsv, in order. The header line must be exactly these, tab-separated.
constexpr std::array<std::string_view, 10> kColumns = {
    "gray",           "name",           "color",           "speed_m_s",     "density_kg_m3",
    "impedance_mrayl", "attenuation_db_cm_mhz", "speckle_density", "speckle_sigma", "source"};

std::string header_line() {
  std::string h;
  for (size_t i = 0; i < kColumns.size(); ++i) {
    if (i) h += '\t';
    h += kColumns[i];
  }
  return h;
}

std::vector<std::string_view> split_tabs(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  for (;;) {
    size_t tab = line.find('\t', start);
    if (tab == std::string_view::npos) {
      out.push_back(line.substr(start));
      return out;
    }
    out.push_back(line.substr(start, tab - start));
    start = tab + 1;
  }
}

// Shows a field in an error message: quoted, and marked when empty.
std::string shown(std::string_view field) {
  if (field.empty()) return "an empty field";
  return "'" + std::string(field) + "'";
}

// Parses one row; `where` is "origin:line" for messages.
class RowParser {
 public:
  RowParser(const std::string& where, const std::vector<std::string_view>& fields)
      : where_(where), fields_(fields) {}

  Result<int> integer(size_t col, int lo, int hi) const {
    std::string_view f = fields_[col];
    int v = 0;
    auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (f.empty() || ec != std::errc() || end != f.data() + f.size()) {
      return bad(col, "an integer", f);
    }
    if (v < lo || v > hi) {
      return fail(ErrorCode::InvalidArgument, where_, ": column '", kColumns[col], "': expected an integer in [",
                  lo, ", ", hi, "], found ", v);
    }
    return v;
  }

  // A finite number >= lo (or > lo when `strict`), and <= hi.
  Result<float> number(size_t col, double lo, bool strict, double hi) const {
    std::string_view f = fields_[col];
    double v = 0;
    auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
    if (f.empty() || ec != std::errc() || end != f.data() + f.size() || !std::isfinite(v)) {
      return bad(col, "a finite number", f);
    }
    if ((strict ? v <= lo : v < lo) || v > hi) {
      std::ostringstream range;
      range << (strict ? "> " : ">= ") << lo;
      if (hi < std::numeric_limits<double>::max()) range << " and <= " << hi;
      return fail(ErrorCode::InvalidArgument, where_, ": column '", kColumns[col], "': expected a number ",
                  range.str(), ", found ", f);
    }
    return static_cast<float>(v);
  }

  Result<std::array<uint8_t, 3>> color(size_t col) const {
    std::string_view f = fields_[col];
    auto hex = [](char c) -> int {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    std::array<uint8_t, 3> rgb{};
    bool good = f.size() == 7 && f[0] == '#';
    for (size_t i = 0; good && i < 3; ++i) {
      int hi = hex(f[1 + 2 * i]), lo = hex(f[2 + 2 * i]);
      good = hi >= 0 && lo >= 0;
      rgb[i] = static_cast<uint8_t>(hi * 16 + lo);
    }
    if (!good) return bad(col, "a colour '#rrggbb'", f);
    return rgb;
  }

 private:
  Error bad(size_t col, const char* expected, std::string_view found) const {
    return fail(ErrorCode::InvalidArgument, where_, ": column '", kColumns[col], "': expected ", expected,
                ", found ", shown(found));
  }

  const std::string& where_;
  const std::vector<std::string_view>& fields_;
};

// Shortest text that parses back to exactly the same float.
std::string float_text(float v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  SVX_CHECK(ec == std::errc(), "to_chars failed for a float");
  return std::string(buf, end);
}

}  // namespace

Result<TissueTable> TissueTable::parse(std::string_view tsv, const std::string& origin) {
  TissueTable table;
  table.index_.fill(-1);
  const std::string header = header_line();
  bool have_header = false;
  size_t line_no = 0;
  size_t pos = 0;
  while (pos < tsv.size()) {
    size_t nl = tsv.find('\n', pos);
    std::string_view line = tsv.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? tsv.size() : nl + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // tolerate CRLF files
    if (line.empty() || line.front() == '#') continue;
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;

    const std::string where = origin + ":" + std::to_string(line_no);
    if (!have_header) {
      if (line != header) {
        const std::vector<std::string_view> names = split_tabs(line);
        size_t i = 0;
        while (i < names.size() && i < kColumns.size() && names[i] == kColumns[i]) ++i;
        const std::string_view found = i < names.size() ? names[i] : std::string_view();
        if (i < kColumns.size()) {
          return fail(ErrorCode::InvalidArgument, where, ": header: column ", i + 1, ": expected '", kColumns[i],
                      "', found ", shown(found), " (the header must be '", header, "', tab-separated)");
        }
        return fail(ErrorCode::InvalidArgument, where, ": header: unexpected column ", i + 1, " ",
                    shown(found), " after the last column 'source'");
      }
      have_header = true;
      continue;
    }

    const std::vector<std::string_view> fields = split_tabs(line);
    if (fields.size() < kColumns.size()) {
      return fail(ErrorCode::InvalidArgument, where, ": expected ", kColumns.size(),
                  " tab-separated columns, found ", fields.size(), ": column '", kColumns[fields.size()],
                  "' is missing");
    }
    if (fields.size() > kColumns.size()) {
      return fail(ErrorCode::InvalidArgument, where, ": expected ", kColumns.size(),
                  " tab-separated columns, found ", fields.size(), ": unexpected field ",
                  shown(fields[kColumns.size()]), " after the last column 'source'");
    }
    RowParser row(where, fields);
    TissueProperties t;

    auto gray = row.integer(0, 0, 255);
    if (!gray) return gray.error();
    t.gray = static_cast<uint8_t>(*gray);
    if (table.index_[t.gray] >= 0) {
      return fail(ErrorCode::InvalidArgument, where, ": column 'gray': duplicate gray value ", *gray, " (",
                  table.entries_[table.index_[t.gray]].name, " already has it)");
    }

    t.name = std::string(fields[1]);
    if (t.name.empty() || t.name.find_first_of(" \t") != std::string::npos) {
      return fail(ErrorCode::InvalidArgument, where, ": column 'name': expected a name without spaces, found ",
                  shown(fields[1]));
    }
    if (table.find(std::string_view(t.name)) != nullptr) {
      return fail(ErrorCode::InvalidArgument, where, ": column 'name': duplicate name '", t.name, "'");
    }

    auto rgb = row.color(2);
    if (!rgb) return rgb.error();
    t.color_rgb = *rgb;

    constexpr double kMax = std::numeric_limits<double>::max();
    struct NumberColumn {
      float TissueProperties::*field;
      double lo;
      bool strict;
      double hi;
    };
    const NumberColumn numbers[] = {
        {&TissueProperties::speed_m_s, 0.0, true, kMax},
        {&TissueProperties::density_kg_m3, 0.0, true, kMax},
        {&TissueProperties::impedance_mrayl, 0.0, true, kMax},
        {&TissueProperties::attenuation_db_cm_mhz, 0.0, false, kMax},
        {&TissueProperties::speckle_density, 0.0, false, 1.0},
        {&TissueProperties::speckle_sigma, 0.0, false, kMax},
    };
    for (size_t i = 0; i < std::size(numbers); ++i) {
      auto v = row.number(3 + i, numbers[i].lo, numbers[i].strict, numbers[i].hi);
      if (!v) return v.error();
      t.*numbers[i].field = *v;
    }
    t.source = std::string(fields[9]);

    table.index_[t.gray] = static_cast<int16_t>(table.entries_.size());
    table.entries_.push_back(std::move(t));
  }
  if (!have_header) {
    return fail(ErrorCode::InvalidArgument, origin, ": no header line; expected '", header, "'");
  }
  return table;
}

Result<TissueTable> TissueTable::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::FILE* probe = std::fopen(path.c_str(), "rb");
    if (probe == nullptr) return fail(ErrorCode::NotFound, "cannot open tissue table '", path, "'");
    std::fclose(probe);
    return fail(ErrorCode::Io, "cannot read tissue table '", path, "'");
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return fail(ErrorCode::Io, "error while reading tissue table '", path, "'");
  return parse(text, path);
}

const TissueTable& TissueTable::builtin() {
  static const TissueTable table = [] {
    auto parsed = parse(embedded::tissues_tsv, "<built-in assets/tissues.tsv>");
    if (!parsed) {
      throw std::logic_error("the built-in tissue table does not parse (a build bug): " + parsed.error().message);
    }
    return std::move(parsed).value();
  }();
  return table;
}

const TissueProperties* TissueTable::find(uint8_t gray) const {
  // A default-constructed table has index_ all zero; guard with the entry's own gray.
  int16_t i = index_[gray];
  if (i < 0 || static_cast<size_t>(i) >= entries_.size() || entries_[i].gray != gray) return nullptr;
  return &entries_[i];
}

const TissueProperties* TissueTable::find(std::string_view name) const {
  for (const TissueProperties& t : entries_) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::string TissueTable::to_tsv() const {
  std::string out = header_line();
  out += '\n';
  for (const TissueProperties& t : entries_) {
    char color[8];
    std::snprintf(color, sizeof(color), "#%02x%02x%02x", t.color_rgb[0], t.color_rgb[1], t.color_rgb[2]);
    out += std::to_string(t.gray);
    for (const std::string& field :
         {t.name, std::string(color), float_text(t.speed_m_s), float_text(t.density_kg_m3),
          float_text(t.impedance_mrayl), float_text(t.attenuation_db_cm_mhz), float_text(t.speckle_density),
          float_text(t.speckle_sigma), t.source}) {
      out += '\t';
      out += field;
    }
    out += '\n';
  }
  return out;
}

}  // namespace sonovox
