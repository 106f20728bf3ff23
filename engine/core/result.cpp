#include "sonovox/result.h"
#include "sonovox/exit_status.h"

namespace sonovox {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return "invalid argument";
    case ErrorCode::NotFound: return "not found";
    case ErrorCode::Io: return "i/o error";
    case ErrorCode::Unsupported: return "unsupported";
    case ErrorCode::OutOfMemory: return "out of memory";
    case ErrorCode::DeviceLost: return "device lost";
    case ErrorCode::Timeout: return "timeout";
    case ErrorCode::Internal: return "internal error";
  }
  return "unknown error";
}

int exit_status(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return 2;
    case ErrorCode::NotFound: return 3;
    case ErrorCode::Io: return 4;
    case ErrorCode::Unsupported: return 5;
    case ErrorCode::OutOfMemory: return 6;
    case ErrorCode::DeviceLost: return 7;
    case ErrorCode::Timeout: return 9;
    case ErrorCode::Internal: return 70;
  }
  return 1;
}

}  // namespace sonovox
