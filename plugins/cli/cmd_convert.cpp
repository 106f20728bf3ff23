#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/volume/body.h"
#include "sonovox/volume/vdb_io.h"

namespace sonovox::cli {

int cmd_convert(int argc, char** argv) {
  auto args = parse_args(argc, argv, 2, {});
  if (!args) return report("convert", args.error());
  if (args->positional.size() != 2) {
    return report("convert", fail(ErrorCode::InvalidArgument, "usage: sonovox convert BODY OUT.vdb"));
  }
  const std::string& out = args->positional[1];
  if (out.size() < 4 || out.substr(out.size() - 4) != ".vdb") {
    return report("convert", fail(ErrorCode::InvalidArgument, "output '", out, "' must end in .vdb"));
  }
  auto body = load_body_with_progress(args->positional[0]);
  if (!body) return report("convert", body.error());
  if (Status st = write_vdb(*body, out); !st) return report("convert", st.error());
  std::cerr << "wrote " << out << " (" << body->active_voxels() << " active voxels)\n";
  return 0;
}

}  // namespace sonovox::cli
