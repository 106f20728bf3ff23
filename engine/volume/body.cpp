#include "sonovox/volume/body.h"

#include <charconv>
#include <filesystem>

#include "sonovox/volume/phantom.h"
#include "sonovox/volume/png_stack.h"
#include "sonovox/volume/vdb_io.h"

namespace sonovox {

Result<LabelVolume> load_body(const std::string& spec, const ProgressFn& progress) {
  if (spec == "phantom" || spec.rfind("phantom:", 0) == 0) {
    PhantomDesc desc;
    if (spec.size() > 8) {
      const std::string num = spec.substr(8);
      double v = 0;
      auto [p, ec] = std::from_chars(num.data(), num.data() + num.size(), v);
      if (ec != std::errc() || p != num.data() + num.size()) {
        return fail(ErrorCode::InvalidArgument, "body '", spec, "': voxel size '", num,
                    "' is not a number (expected e.g. phantom:2)");
      }
      desc.voxel_mm = v;
    }
    return make_phantom(desc, progress);
  }
  std::error_code ec;
  const std::filesystem::path p(spec);
  if (std::filesystem::is_directory(p, ec)) return load_png_stack({spec}, progress);
  if (p.extension() == ".vdb") return read_vdb(spec);
  if (!std::filesystem::exists(p, ec)) {
    return fail(ErrorCode::NotFound, "body '", spec, "': no such file or folder (expected phantom[:VOXEL_MM], a "
                "folder of PNG slices or a .vdb file)");
  }
  return fail(ErrorCode::InvalidArgument, "body '", spec, "': not a folder of PNG slices and not a .vdb file");
}

}  // namespace sonovox
