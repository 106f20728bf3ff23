#pragma once
// Names of an enum's values, and parsing them back with an error that lists the choices:
//   constexpr EnumName<ProbeType> kNames[] = {{ProbeType::Convex, "convex"}, ...};
//   enum_name(kNames, t);  parse_enum(kNames, text, "probe type");  // "unknown probe type 'x': expected ..."
#include <cstddef>
#include <string>
#include <string_view>

#include "sonovox/result.h"

namespace sonovox {

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

// The value's name; "?" for a value the table lacks.
template <class E, size_t N>
constexpr std::string_view enum_name(const EnumName<E> (&table)[N], E value) {
  for (const EnumName<E>& t : table)
    if (t.value == value) return t.name;
  return "?";
}

// The value named `text`; InvalidArgument "unknown <what> '<text>': expected a, b or c" otherwise.
template <class E, size_t N>
Result<E> parse_enum(const EnumName<E> (&table)[N], std::string_view text, std::string_view what) {
  std::string choices;
  for (size_t i = 0; i < N; ++i) {
    if (table[i].name == text) return table[i].value;
    choices += (i == 0 ? "" : i + 1 == N ? " or " : ", ");
    choices += table[i].name;
  }
  return fail(ErrorCode::InvalidArgument, "unknown ", what, " '", text, "': expected ", choices);
}

}  // namespace sonovox
