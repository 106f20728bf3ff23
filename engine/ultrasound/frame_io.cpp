// write_frame: the frame's files, all or nothing.
#include "sonovox/ultrasound/frame_io.h"

#include <cstdio>
#include <functional>
#include <utility>
#include <vector>

#include "sonovox/atomic_file.h"
#include "sonovox/volume/png_stack.h"

namespace sonovox {

Status write_frame(const UltrasoundFrame& f, const FrameOutputPaths& paths) {
  if (paths.image.empty()) return fail(ErrorCode::InvalidArgument, "write_frame: no image path given");
  if (!paths.envelope.empty() && f.envelope.size() != size_t(f.lines) * f.samples) {
    return fail(ErrorCode::InvalidArgument, "write_frame: the envelope was not read back (ScanOptions::read_envelope)");
  }
  std::vector<std::pair<std::string, std::string>> staged;  // temporary, target
  auto remove_staged = [&](const Error& e) -> Status {
    for (auto& s : staged) std::remove(s.first.c_str());
    return e;
  };
  auto stage = [&](const std::string& path, const std::function<Status(const std::string&)>& write) -> Status {
    if (path.empty()) return ok_status();
    const std::string tmp = temp_path_beside(path);
    if (Status st = write(tmp); !st) return st;
    staged.emplace_back(tmp, path);
    return ok_status();
  };
  const int w = int(f.width), h = int(f.height);
  const std::pair<const std::string*, const std::vector<uint8_t>*> pngs[] = {
      {&paths.image, &f.image}, {&paths.labels, &f.labels}, {&paths.mask, &f.mask}};
  for (const auto& entry : pngs) {  // no structured binding: clang 14 (fuzz build) cannot capture one
    const std::vector<uint8_t>* pixels = entry.second;
    Status st = stage(*entry.first, [&](const std::string& t) { return write_png_gray(t, w, h, pixels->data()); });
    if (!st) return remove_staged(st.error());
  }
  Status st = stage(paths.envelope, [&](const std::string& t) {
    return write_bytes_atomically(t, f.envelope.data(), f.envelope.size() * sizeof(float));
  });
  if (!st) return remove_staged(st.error());
  for (size_t i = 0; i < staged.size(); ++i) {
    if (Status c = commit_temp_file(staged[i].first, staged[i].second); !c) {
      for (size_t j = i + 1; j < staged.size(); ++j) std::remove(staged[j].first.c_str());
      return c;
    }
  }
  return ok_status();
}

}  // namespace sonovox
