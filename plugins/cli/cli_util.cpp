#include "cli_util.h"
#include "sonovox/exit_status.h"
#include "sonovox/volume/body.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <iostream>

namespace sonovox::cli {

bool Args::has(const std::string& flag) const {
  return std::find(flags.begin(), flags.end(), flag) != flags.end();
}

const std::string* Args::value(const std::string& option) const {
  for (auto it = options.rbegin(); it != options.rend(); ++it) {
    if (it->first == option) return &it->second;
  }
  return nullptr;
}

Result<Args> parse_args(int argc, char** argv, int first, const std::vector<std::string>& flags,
                        const std::vector<std::string>& options) {
  auto known = [](const std::vector<std::string>& list, const std::string& s) {
    return std::find(list.begin(), list.end(), s) != list.end();
  };
  Args a;
  for (int i = first; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) != 0) {
      a.positional.push_back(s);
      continue;
    }
    std::string name = s, val;
    const size_t eq = s.find('=');
    if (eq != std::string::npos) {
      name = s.substr(0, eq);
      val = s.substr(eq + 1);
    }
    if (known(flags, name) && eq == std::string::npos) {
      a.flags.push_back(name);
    } else if (known(options, name)) {
      if (eq == std::string::npos) {
        if (i + 1 >= argc) return fail(ErrorCode::InvalidArgument, "option '", name, "' needs a value");
        val = argv[++i];
      }
      a.options.emplace_back(name, val);
    } else {
      return fail(ErrorCode::InvalidArgument, "unknown option '", s, "'");
    }
  }
  return a;
}

namespace {
Result<std::vector<double>> parse_list(const std::string& option, const std::string& text, size_t n) {
  std::vector<double> out;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    const std::string part = text.substr(pos, comma - pos);
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size() || !std::isfinite(v)) {
      return fail(ErrorCode::InvalidArgument, "option ", option, ": '", part, "' in '", text,
                  "' is not a finite number");
    }
    out.push_back(v);
    pos = comma + 1;
  }
  if (out.size() != n) {
    return fail(ErrorCode::InvalidArgument, "option ", option, ": expected ", n, " comma-separated numbers, got '",
                text, "'");
  }
  return out;
}
}  // namespace

Result<glm::dvec3> parse_vec3(const std::string& option, const std::string& text) {
  auto v = parse_list(option, text, 3);
  if (!v) return v.error();
  return glm::dvec3((*v)[0], (*v)[1], (*v)[2]);
}

Result<glm::ivec2> parse_size(const std::string& option, const std::string& text) {
  auto v = parse_list(option, text, 2);
  if (!v) return v.error();
  const double w = (*v)[0], h = (*v)[1];
  if (w < 1 || h < 1 || w != std::floor(w) || h != std::floor(h) || w > 16384 || h > 16384) {
    return fail(ErrorCode::InvalidArgument, "option ", option, ": expected two whole numbers 1..16384, got '", text, "'");
  }
  return glm::ivec2(int(w), int(h));
}

Result<double> parse_number(const std::string& option, const std::string& text) {
  auto v = parse_list(option, text, 1);
  if (!v) return v.error();
  return (*v)[0];
}

namespace {
bool g_progress_drawn = false;
}

ProgressFn terminal_progress(const std::string& label) {
  if (!::isatty(STDERR_FILENO)) return {};
  return [label](int done, int total) {
    const int pct = total > 0 ? int(100.0 * done / total) : 100;
    std::fprintf(stderr, "\r%s %d/%d (%d%%)", label.c_str(), done, total, pct);
    std::fflush(stderr);
    g_progress_drawn = true;
  };
}

void end_progress() {
  if (g_progress_drawn) {
    std::fprintf(stderr, "\n");
    g_progress_drawn = false;
  }
}

Result<LabelVolume> load_body_with_progress(const std::string& spec) {
  auto body = load_body(spec, terminal_progress("loading"));
  end_progress();
  return body;
}

int report(const std::string& command, const Error& error) {
  end_progress();
  std::cerr << "sonovox " << command << ": error: " << error.message << "\n";
  return exit_status(error.code);
}

}  // namespace sonovox::cli
