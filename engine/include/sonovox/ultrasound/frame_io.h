#pragma once
// Writing an UltrasoundFrame to files, all or nothing: every output goes to a temporary beside its target
// and they are renamed into place only when all are written; on any error none is left behind.
#include <string>

#include "sonovox/result.h"
#include "sonovox/ultrasound/scanner.h"

namespace sonovox {

struct FrameOutputPaths {
  std::string image;     // B-mode PNG (8-bit gray); required
  std::string labels;    // label PNG (tissue gray values, 0 outside the fan); empty: not written
  std::string mask;      // fan mask PNG (255 inside); empty: not written
  std::string envelope;  // float32 lines x samples row-major, little-endian; empty: not written
};

// InvalidArgument when the envelope is asked for but the frame holds none (ScanOptions::read_envelope).
Status write_frame(const UltrasoundFrame& frame, const FrameOutputPaths& paths);

}  // namespace sonovox
