// sonovox slice BODY --origin X,Y,Z --normal X,Y,Z --up X,Y,Z --size W,H --pixel-mm S --out labels.png
//               [--color color.png]
// Writes the raw label image (8-bit gray = tissue label at each pixel centre, nearest) and optionally a
// coloured "MRI" view. Plane coordinates in mm; --origin is the image centre, --up the image's top.
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "sonovox/volume/body.h"
#include "sonovox/volume/png_stack.h"
#include "sonovox/volume/slice.h"

namespace sonovox::cli {

int cmd_slice(int argc, char** argv) {
  auto args = parse_args(argc, argv, 2, {}, {"--origin", "--normal", "--up", "--size", "--pixel-mm", "--out", "--color"});
  if (!args) return report("slice", args.error());
  if (args->positional.size() != 1 || !args->value("--out")) {
    return report("slice", fail(ErrorCode::InvalidArgument,
                                "usage: sonovox slice BODY --origin X,Y,Z --normal X,Y,Z --up X,Y,Z --size W,H "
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
  auto body = load_body(args->positional[0], terminal_progress("loading"));
  end_progress();
  if (!body) return report("slice", body.error());
  auto img = sample_slice(*body, d);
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
