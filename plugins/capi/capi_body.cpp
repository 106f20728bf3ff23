// C ABI: bodies (phantom, PNG stack, .vdb), labels at points, mesh export.
#include "capi_internal.h"
#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/mesh/mesh_io.h"
#include "sonovox/mesh/voxel_mesh.h"
#include "sonovox/volume/body.h"

namespace ci = sonovox::capi_internal;
using namespace sonovox;

extern "C" {

SVX_API svx_status svx_body_load(svx_context* ctx, const char* spec, svx_body** out_body) {
  return ci::load_handle(ctx, "svx_body_load", spec, "spec", out_body, "out_body", &svx_body::volume,
                         [](const char* s) { return load_body(s); });
}

SVX_API svx_status svx_body_destroy(svx_body* body) {
  return ci::destroy_shared_handle(body, "svx_body_destroy", "body");
}

SVX_API svx_status svx_body_get_info(svx_body* body, svx_body_info* out) {
  constexpr const char* fn = "svx_body_get_info";
  return ci::guard(body ? body->ctx : nullptr, fn, [&]() -> svx_status {
    if (body == nullptr) return ci::null_arg(nullptr, fn, "body");
    const LabelVolume& v = body->volume;
    svx_body_info info{};
    info.struct_size = sizeof info;
    info.voxel_mm = v.voxel_mm();
    const glm::dvec3 o = v.origin_mm();
    info.origin_mm[0] = o.x; info.origin_mm[1] = o.y; info.origin_mm[2] = o.z;
    const IndexBox box = v.active_bbox();
    if (!box.empty()) {
      const glm::dvec3 lo = v.index_to_world(glm::dvec3(box.min) - 0.5);
      const glm::dvec3 hi = v.index_to_world(glm::dvec3(box.max) + 0.5);
      const double b[6] = {lo.x, lo.y, lo.z, hi.x, hi.y, hi.z};
      std::copy(b, b + 6, info.bbox_mm);
    }
    info.active_voxels = v.active_voxels();
    return ci::write_out(body->ctx, fn, "out", out, info);
  });
}

SVX_API svx_status svx_body_label_at(svx_body* body, const double point_mm[3], uint8_t* out_label) {
  constexpr const char* fn = "svx_body_label_at";
  return ci::guard(body ? body->ctx : nullptr, fn, [&]() -> svx_status {
    if (body == nullptr) return ci::null_arg(nullptr, fn, "body");
    if (point_mm == nullptr) return ci::null_arg(body->ctx, fn, "point_mm");
    if (out_label == nullptr) return ci::null_arg(body->ctx, fn, "out_label");
    const glm::dvec3 p(point_mm[0], point_mm[1], point_mm[2]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return ci::set_error(body->ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": point_mm must be finite (NaN/Inf given)");
    }
    *out_label = body->volume.label_at_world(p);
    return SVX_OK;
  });
}

SVX_API svx_status svx_mesh_desc_init(svx_mesh_desc* desc) {
  if (desc == nullptr) return ci::null_arg(nullptr, "svx_mesh_desc_init", "desc");
  *desc = svx_mesh_desc{};
  desc->struct_size = sizeof *desc;
  desc->method = SVX_MESH_GREEDY;
  desc->skin_only = 1;
  return SVX_OK;
}

SVX_API svx_status svx_body_export_mesh(svx_body* body, const svx_mesh_desc* desc_in, const char* path,
                                        svx_mesh_stats* stats) {
  constexpr const char* fn = "svx_body_export_mesh";
  svx_context* ctx = body ? body->ctx : nullptr;
  return ci::guard(ctx, fn, [&]() -> svx_status {
    if (body == nullptr) return ci::null_arg(nullptr, fn, "body");
    svx_mesh_desc defaults{};
    svx_mesh_desc_init(&defaults);
    svx_mesh_desc d{};
    if (svx_status st = ci::read_desc(ctx, fn, "desc", desc_in, defaults, d); st != SVX_OK) return st;
    if (path == nullptr) return ci::null_arg(ctx, fn, "path");
    if (stats != nullptr && stats->struct_size < sizeof(svx_mesh_stats)) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": stats->struct_size too small");
    }
    if (ci::enum_value(d.method) < SVX_MESH_GREEDY || ci::enum_value(d.method) > SVX_MESH_MARCHING_CUBES_CPU) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": desc->method " + std::to_string(ci::enum_value(d.method)) + " is not an svx_mesh_method (0..3)");
    }
    if (d.skin_only > 1) return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": desc->skin_only must be 0 or 1");
    if (d.label_count > 0 && d.labels == nullptr) return ci::null_arg(ctx, fn, "desc->labels (label_count > 0)");
    LayerSelection sel = d.skin_only ? LayerSelection::skin_only() : LayerSelection::all_labels();
    if (!d.skin_only) sel.labels.assign(d.labels, d.labels + d.label_count);
    Result<MeshSet> mesh = Error{};
    switch (d.method) {
      case SVX_MESH_GREEDY: mesh = mesh_voxels(body->volume, {.method = VoxelMethod::Greedy, .selection = sel}); break;
      case SVX_MESH_CUBES: mesh = mesh_voxels(body->volume, {.method = VoxelMethod::Cubes, .selection = sel}); break;
      case SVX_MESH_MARCHING_CUBES: mesh = marching_cubes_gpu(*ctx->gpu, body->volume, {.selection = sel}); break;
      default: mesh = marching_cubes_cpu(body->volume, {.selection = sel}); break;
    }
    if (!mesh) return ci::set_error(ctx, ci::to_status(mesh.error().code), std::string(fn) + ": " + mesh.error().message);
    name_layers(*mesh, body->volume.tissues());
    if (Status st = write_mesh(*mesh, path); !st) {
      return ci::set_error(ctx, ci::to_status(st.error().code), std::string(fn) + ": " + st.error().message);
    }
    if (stats != nullptr) {
      svx_mesh_stats s{};
      s.struct_size = sizeof s;
      s.layers = uint32_t(mesh->layers.size());
      s.triangles = mesh->triangle_count();
      s.vertices = mesh->vertex_count();
      return ci::write_out(ctx, fn, "stats", stats, s);
    }
    return SVX_OK;
  });
}

}  // extern "C"
