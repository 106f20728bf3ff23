#pragma once
// The process exit status the command-line hosts (sonovox, sonovox-sim) use for an error of each kind.
#include "sonovox/result.h"

namespace sonovox {

// 2 invalid argument, 3 not found, 4 I/O, 5 unsupported, 6 out of memory, 7 device lost, 9 timeout, 70 internal (the simulator exits 8 on validation messages).
int exit_status(ErrorCode code);

}  // namespace sonovox
