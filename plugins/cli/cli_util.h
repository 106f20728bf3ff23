#pragma once
// Small helpers shared by the CLI's commands: argument scanning, progress on a terminal, errors.
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "sonovox/result.h"
#include "sonovox/volume/label_volume.h"

namespace sonovox::cli {

struct Args {
  std::vector<std::string> positional;
  std::vector<std::string> flags;                            // "--json", "--gpu"
  std::vector<std::pair<std::string, std::string>> options;  // "--out" -> "x.png"
  bool has(const std::string& flag) const;
  const std::string* value(const std::string& option) const;
};

// Splits argv into positionals, --flags (in `flags`) and --options with a value (in `options`, as
// "--out X" or "--out=X"); anything else starting with -- is an error naming it.
Result<Args> parse_args(int argc, char** argv, int first, const std::vector<std::string>& flags,
                        const std::vector<std::string>& options = {});

// "X,Y,Z" -> three finite numbers; errors name the option.
Result<glm::dvec3> parse_vec3(const std::string& option, const std::string& text);
// "W,H" -> two positive integers.
Result<glm::ivec2> parse_size(const std::string& option, const std::string& text);
// A finite number.
Result<double> parse_number(const std::string& option, const std::string& text);

// A progress callback that draws "label  done/total" on stderr when stderr is a terminal; else silent.
ProgressFn terminal_progress(const std::string& label);
void end_progress();
// load_body (a path or a built-in body's name) with "loading" progress on a terminal.
Result<LabelVolume> load_body_with_progress(const std::string& spec);

// Prints "sonovox <command>: <message>" to stderr and returns the exit code for `code`.
int report(const std::string& command, const Error& error);

}  // namespace sonovox::cli
