/* Bad arguments to the C ABI return the right status, leave a message naming the problem in the right
 * last-error slot, and change nothing (compiled as C99). */
#include <math.h>
#include <string.h>

#include "capi_test.h"

/* The call returns `want` and the slot's text contains `needle`. */
#define EXPECT_ERR(slot, want, needle, call)                                                           \
  do {                                                                                                 \
    svx_status got_ = (call);                                                                          \
    const char* text_ = svx_last_error(slot);                                                          \
    if (got_ != (want) || strstr(text_, needle) == NULL) {                                             \
      fprintf(stderr, "%s:%d: %s -> %s (want %s), last error '%s' (want it to contain '%s')\n", __FILE__, \
              __LINE__, #call, svx_status_string(got_), svx_status_string(want), text_, needle);      \
      ++g_failures;                                                                                    \
    }                                                                                                  \
  } while (0)

int main(void) {
  svx_context_desc cd;
  svx_context* ctx = NULL;
  svx_body* body = NULL;
  svx_simulator* sim = NULL;
  svx_simulator_desc sd;
  svx_probe_desc probe;
  svx_placement at;
  svx_scan_output out;
  uint8_t image[16];
  uint32_t n = 0;
  const char* name = NULL;
  double nan_value = nan("");

  /* No context at all: errors land in this thread's slot. */
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "out_ctx", svx_context_create(NULL, NULL));
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "desc is NULL", svx_context_create(NULL, &ctx));
  CHECK(ctx == NULL);
  REQUIRE_OK(NULL, svx_context_desc_init(&cd));
  cd.struct_size = 4;
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "struct_size", svx_context_create(&cd, &ctx));
  svx_context_desc_init(&cd);
  cd.flags = 0x80;
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "flags", svx_context_create(&cd, &ctx));
  svx_context_desc_init(&cd);
  cd.device_filter = "no such device anywhere";
  EXPECT_ERR(NULL, SVX_ERROR_NOT_FOUND, "no such device anywhere", svx_context_create(&cd, &ctx));
  CHECK(ctx == NULL);
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "body", svx_body_get_info(NULL, NULL));
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "sim", svx_simulator_scan(NULL, NULL, NULL, NULL));
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "sim", svx_simulator_set_breath(NULL, 0.5, SVX_BREATH_ORGAN_MOTION));
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "rig", svx_rig_joint_count(NULL, &n));
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "is not an svx_probe_type",
             svx_probe_preset((svx_probe_type)7, &probe));
  probe.struct_size = 8;
  EXPECT_ERR(NULL, SVX_ERROR_INVALID_ARGUMENT, "struct_size", svx_probe_preset(SVX_PROBE_LINEAR, &probe));
  CHECK(svx_context_destroy(NULL) == SVX_OK && svx_body_destroy(NULL) == SVX_OK);
  CHECK(svx_simulator_destroy(NULL) == SVX_OK && svx_rig_destroy(NULL) == SVX_OK);
  CHECK(strcmp(svx_status_string(SVX_ERROR_BUFFER_TOO_SMALL), "SVX_ERROR_BUFFER_TOO_SMALL") == 0);
  CHECK(strcmp(svx_status_string((svx_status)12345), "unknown status") == 0);
  CHECK(strcmp(svx_status_string((svx_status)-1), "unknown status") == 0); /* fuzz_capi, finding 9 */

  svx_context_desc_init(&cd);
  cd.flags = SVX_CONTEXT_VALIDATION;
  REQUIRE_OK(NULL, svx_context_create(&cd, &ctx));
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "spec", svx_body_load(ctx, NULL, &body));
  EXPECT_ERR(ctx, SVX_ERROR_NOT_FOUND, "/no/such/body", svx_body_load(ctx, "/no/such/body", &body));
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "voxel size", svx_body_load(ctx, "phantom:abc", &body));
  CHECK(body == NULL);
  { /* NOT_FOUND with the rig built in, UNSUPPORTED (naming the missing engine piece) without it */
    svx_rig* rig = NULL;
    svx_status st = svx_rig_load(ctx, "/no/such/rig.gltf", &rig);
    CHECK(st == SVX_ERROR_NOT_FOUND || st == SVX_ERROR_UNSUPPORTED);
    CHECK(strstr(svx_last_error(ctx), "/no/such/rig.gltf") != NULL);
    CHECK(rig == NULL);
  }
  REQUIRE_OK(ctx, svx_body_load(ctx, "phantom:4", &body));

  svx_simulator_desc_init(&sd);
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "desc->body", svx_simulator_create(ctx, &sd, &sim));
  sd.body = body;
  sd.mapping = (svx_mapping_mode)9;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "svx_mapping_mode", svx_simulator_create(ctx, &sd, &sim));
  sd.mapping = SVX_MAPPING_INVERSE;
  sd.struct_size = 2;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "struct_size", svx_simulator_create(ctx, &sd, &sim));
  CHECK(sim == NULL);
  svx_simulator_desc_init(&sd);
  sd.body = body;
  REQUIRE_OK(ctx, svx_simulator_create(ctx, &sd, &sim));

  /* Rig calls without a rig: argument checks first, then "no rig". */
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "NaN", svx_simulator_set_breath(sim, nan_value, SVX_BREATH_ORGAN_MOTION));
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "svx_breath_model", svx_simulator_set_breath(sim, 0.2, (svx_breath_model)-3));
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "no rig", svx_simulator_set_breath(sim, 0.2, SVX_BREATH_ORGAN_MOTION));
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "no rig", svx_simulator_set_pose_json(sim, "{}"));
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "svx_mapping_mode", svx_simulator_set_mapping(sim, (svx_mapping_mode)4));

  liver_view(&probe, &at);
  svx_scan_output_init(&out);
  out.image = image;
  out.image_size = sizeof image;
  EXPECT_ERR(ctx, SVX_ERROR_BUFFER_TOO_SMALL, "image_size", svx_simulator_scan(sim, &probe, &at, &out));
  out.image = NULL;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "probe is NULL", svx_simulator_scan(sim, NULL, &at, &out));
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "placement is NULL", svx_simulator_scan(sim, &probe, NULL, &out));
  at.position_mm[1] = nan_value;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "NaN", svx_simulator_scan(sim, &probe, &at, &out));
  liver_view(&probe, &at);
  at.beam[0] = 0.0;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "beam axis must not be zero", svx_simulator_scan(sim, &probe, &at, &out));
  liver_view(&probe, &at);
  at.lateral[0] = -1.0; at.lateral[2] = 0.0;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "parallel", svx_simulator_scan(sim, &probe, &at, &out));
  liver_view(&probe, &at);
  at.flags = 0x10;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "flags", svx_simulator_scan(sim, &probe, &at, &out));
  liver_view(&probe, &at);
  at.struct_size = 12;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "placement->struct_size", svx_simulator_scan(sim, &probe, &at, &out));
  liver_view(&probe, &at);
  probe.type = (svx_probe_type)3;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "svx_probe_type", svx_simulator_scan(sim, &probe, &at, &out));
  liver_view(&probe, &at);
  probe.lines = 0;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "lines", svx_simulator_scan(sim, &probe, &at, &out));
  liver_view(&probe, &at);
  probe.depth_mm = nan_value;
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "depth_mm", svx_simulator_scan(sim, &probe, &at, &out));
  liver_view(&probe, &at);
  at.position_mm[0] = 2000.0; at.beam[0] = 1.0;  /* pointing away from the body: no skin to snap to */
  EXPECT_ERR(ctx, SVX_ERROR_NOT_FOUND, "no skin", svx_simulator_scan(sim, &probe, &at, &out));

  /* A VkImage target on a context that owns its device cannot be valid. */
  {
    svx_vulkan_image_target t;
    liver_view(&probe, &at);
    svx_vulkan_image_target_init(&t);
    t.image = 1;
    t.width = probe.image_width;
    t.height = probe.image_height;
    EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "owns its device", svx_simulator_scan_to_vulkan_image(sim, &probe, &at, &t, NULL));
    EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "target is NULL", svx_simulator_scan_to_vulkan_image(sim, &probe, &at, NULL, NULL));
  }

  /* Slices and stages. */
  {
    svx_slice_desc sl;
    uint8_t small[4];
    svx_slice_desc_init(&sl);
    EXPECT_ERR(ctx, SVX_ERROR_BUFFER_TOO_SMALL, "labels_size", svx_simulator_slice(sim, &sl, small, sizeof small));
    sl.normal[0] = 0.0;
    EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "normal", svx_simulator_slice(sim, &sl, small, sizeof small));
    svx_slice_desc_init(&sl);
    sl.pixel_mm = -1.0;
    EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "pixel", svx_simulator_slice(sim, &sl, small, sizeof small));
    EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "labels is NULL", svx_simulator_slice(sim, &sl, NULL, 0));
  }
  REQUIRE_OK(ctx, svx_simulator_stage_count(sim, &n));
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "out of range", svx_simulator_stage(sim, n + 5, &name, NULL));
  {
    svx_mesh_desc md;
    svx_mesh_desc_init(&md);
    md.method = (svx_mesh_method)17;
    EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "svx_mesh_method", svx_body_export_mesh(body, &md, "/tmp/x.glb", NULL));
    svx_mesh_desc_init(&md);
    EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, ".obj", svx_body_export_mesh(body, &md, "/tmp/sonovox_capi_mesh.obj", NULL));
  }
  /* Per-context slot: an error on ctx is not the thread slot's only copy, and the context slot survives
   * later thread-slot errors. */
  EXPECT_ERR(ctx, SVX_ERROR_INVALID_ARGUMENT, "svx_mapping_mode", svx_simulator_set_mapping(sim, (svx_mapping_mode)99));
  svx_probe_preset((svx_probe_type)99, &probe);
  CHECK(strstr(svx_last_error(ctx), "svx_mapping_mode") != NULL);
  CHECK(strstr(svx_last_error(NULL), "svx_probe_type") != NULL);

  {
    svx_context_info info;
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    REQUIRE_OK(ctx, svx_context_get_info(ctx, &info));
    CHECK(info.validation_messages == 0);
  }
  REQUIRE_OK(ctx, svx_simulator_destroy(sim));
  REQUIRE_OK(ctx, svx_body_destroy(body));
  REQUIRE_OK(NULL, svx_context_destroy(ctx));
  if (g_failures) fprintf(stderr, "%d check(s) failed\n", g_failures);
  return g_failures ? 1 : 0;
}
