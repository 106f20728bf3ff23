// sonovox slice BODY [--rig RIG --pose POSE --breath PHASE --mapping sphere|hull|inverse]
//               --origin X,Y,Z --normal X,Y,Z --up X,Y,Z --size W,H --pixel-mm S --out labels.png
//               [--color color.png]
// Writes the raw label image (8-bit gray = tissue label at each pixel centre, nearest) and optionally a
// coloured "MRI" view. Plane coordinates in (posed-space) mm; --origin is the image centre, --up the image's
// top. With a rig, every pixel centre is mapped back to the rest pose (rig_options.h) before sampling.
#include <iostream>
#include <optional>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/volume/body.h"
#include "sonovox/volume/png_stack.h"
#include "sonovox/volume/slice.h"
#include "rig_options.h"

namespace sonovox::cli {

int cmd_slice(int argc, char** argv) {
  std::vector<std::string> options = {"--origin", "--normal", "--up", "--size", "--pixel-mm", "--out", "--color"};
  options.insert(options.end(), kRigOptions.begin(), kRigOptions.end());
  auto args = parse_args(argc, argv, 2, {}, options);
  if (!args) return report("slice", args.error());
  if (args->positional.size() != 1 || !args->value("--out")) {
    return report("slice", fail(ErrorCode::InvalidArgument,
                                "usage: sonovox slice BODY [--rig RIG --pose POSE --breath PHASE "
                                "--mapping sphere|hull|inverse] --origin X,Y,Z --normal X,Y,Z --up X,Y,Z --size W,H "
                                "--pixel-mm S --out labels.png [--color color.png]"));
  }
  SliceDesc d;
  struct Vec { const char* name; glm::dvec3* dst; };
  for (const Vec& o : {Vec{"--origin", &d.origin_mm}, Vec{"--normal", &d.normal}, Vec{"--up", &d.up}}) {
    if (const std::string* s = args->value(o.name)) {
      auto v = parse_vec3(o.name, *s);
      if (!v) return report("slice", v.error());
      *o.dst = *v;
    }
  }
  if (const std::string* s = args->value("--size")) {
    auto v = parse_size("--size", *s);
    if (!v) return report("slice", v.error());
    d.width_px = v->x;
    d.height_px = v->y;
  }
  if (const std::string* s = args->value("--pixel-mm")) {
    auto v = parse_number("--pixel-mm", *s);
    if (!v) return report("slice", v.error());
    d.pixel_mm = *v;
  }
  if (Status st = validate(d); !st) return report("slice", st.error());
  auto rig_request = parse_rig_options(*args, args->positional[0]);
  if (!rig_request) return report("slice", rig_request.error());
  auto body = load_body_with_progress(args->positional[0]);
  if (!body) return report("slice", body.error());
  PointMapFn map;
  std::optional<PosedBody> posed;
  std::optional<RestMapper> mapper;
  if (rig_request->active()) {
    auto pb = make_posed_body(*body, *rig_request);
    if (!pb) return report("slice", pb.error());
    posed.emplace(std::move(*pb));
    auto m = posed->mapper(rig_request->mapping);
    if (!m) return report("slice", m.error());
    mapper.emplace(std::move(*m));
    // Outside the body: a point far outside every grid reads as air.
    map = [&mapper](const glm::dvec3& p) { return mapper->map(p).value_or(glm::dvec3(-1.0e7)); };
  }
  auto img = sample_slice(*body, d, map);
  if (!img) return report("slice", img.error());
  if (Status st = write_png_gray(*args->value("--out"), img->width, img->height, img->labels.data()); !st) {
    return report("slice", st.error());
  }
  if (const std::string* color = args->value("--color")) {
    const auto rgb = colorize(*img, body->tissues());
    if (Status st = write_png_rgb(*color, img->width, img->height, rgb.data()); !st) return report("slice", st.error());
  }
  return 0;
}

}  // namespace sonovox::cli
