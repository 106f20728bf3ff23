/* A C host of libsonovox with a rig (C99, -pedantic -Werror, validation on): the phantom's built-in rig,
 * a shipped pose by name and breathing change the anatomy under the probe; the rest pose comes back bit for
 * bit; destroying in the wrong order (the context or the body while a simulator lives) is refused with a
 * message and destroys nothing; then the right order tears down cleanly (no leak under ASan). */
#include <string.h>

#include "capi_test.h"

static size_t differing(const uint8_t* a, const uint8_t* b, size_t n) {
  size_t i, d = 0;
  for (i = 0; i < n; ++i) d += a[i] != b[i];
  return d;
}

int main(void) {
  svx_context_desc cd;
  svx_context* ctx = NULL;
  svx_body* body = NULL;
  svx_rig* rig = NULL;
  svx_simulator_desc sd;
  svx_simulator* sim = NULL;
  svx_probe_desc probe;
  svx_placement at;
  svx_scan_output out;
  uint8_t *image, *rest, *posed, *back;
  size_t px;
  svx_status st;

  REQUIRE_OK(NULL, svx_context_desc_init(&cd));
  cd.flags = SVX_CONTEXT_VALIDATION;
  REQUIRE_OK(NULL, svx_context_create(&cd, &ctx));
  REQUIRE_OK(ctx, svx_body_load(ctx, "phantom:4", &body));
  REQUIRE_OK(ctx, svx_rig_load(ctx, "phantom", &rig));
  REQUIRE_OK(ctx, svx_simulator_desc_init(&sd));
  sd.body = body;
  sd.rig = rig;
  sd.mapping = SVX_MAPPING_INVERSE;
  REQUIRE_OK(ctx, svx_simulator_create(ctx, &sd, &sim));

  liver_view(&probe, &at);
  probe.lines = 64;
  probe.samples = 256;
  probe.image_width = 128;
  probe.image_height = 128;
  px = (size_t)probe.image_width * probe.image_height;
  image = (uint8_t*)malloc(px);
  rest = (uint8_t*)malloc(px);
  posed = (uint8_t*)malloc(px);
  back = (uint8_t*)malloc(px);
  REQUIRE_OK(ctx, svx_scan_output_init(&out));
  out.image = image; out.image_size = px;
  out.labels = rest; out.labels_size = px;
  REQUIRE_OK(ctx, svx_simulator_scan(sim, &probe, &at, &out));

  REQUIRE_OK(ctx, svx_simulator_set_pose_file(sim, "torso_twist_30"));  /* a shipped pose, by name */
  REQUIRE_OK(ctx, svx_simulator_set_breath(sim, 0.5, SVX_BREATH_ORGAN_MOTION));
  out.labels = posed;
  REQUIRE_OK(ctx, svx_simulator_scan(sim, &probe, &at, &out));
  CHECK(differing(rest, posed, px) > px / 50); /* the twist and the breath move the organs under the probe */

  REQUIRE_OK(ctx, svx_simulator_set_pose_json(sim, NULL));
  REQUIRE_OK(ctx, svx_simulator_set_breath(sim, 0.0, SVX_BREATH_ORGAN_MOTION));
  out.labels = back;
  REQUIRE_OK(ctx, svx_simulator_scan(sim, &probe, &at, &out));
  CHECK(differing(rest, back, px) == 0); /* rest again: identity mapping, same labels */

  /* A pose that names no joint of the rig is refused, naming it; the simulator stays usable. */
  st = svx_simulator_set_pose_json(sim, "{\"joints\": {\"no_such_joint\": {\"euler_deg\": [10, 0, 0]}}}");
  CHECK(st == SVX_ERROR_INVALID_ARGUMENT || st == SVX_ERROR_NOT_FOUND);
  CHECK(strstr(svx_last_error(ctx), "no_such_joint") != NULL);
  REQUIRE_OK(ctx, svx_simulator_scan(sim, &probe, &at, &out));

  /* The wrong order is refused and destroys nothing. */
  CHECK(svx_context_destroy(ctx) == SVX_ERROR_INVALID_ARGUMENT);
  CHECK(strstr(svx_last_error(ctx), "destroy them first") != NULL);
  CHECK(svx_body_destroy(body) == SVX_ERROR_INVALID_ARGUMENT);
  CHECK(svx_rig_destroy(rig) == SVX_ERROR_INVALID_ARGUMENT);
  CHECK(strstr(svx_last_error(ctx), "svx_simulator_destroy") != NULL);
  REQUIRE_OK(ctx, svx_simulator_scan(sim, &probe, &at, &out)); /* everything still works */

  REQUIRE_OK(ctx, svx_simulator_destroy(sim));
  REQUIRE_OK(ctx, svx_rig_destroy(rig));
  REQUIRE_OK(ctx, svx_body_destroy(body));
  {
    svx_context_info ci;
    memset(&ci, 0, sizeof ci);
    ci.struct_size = sizeof ci;
    REQUIRE_OK(ctx, svx_context_get_info(ctx, &ci));
    CHECK(ci.validation == 1 && ci.validation_messages == 0);
  }
  REQUIRE_OK(NULL, svx_context_destroy(ctx));
  free(image); free(rest); free(posed); free(back);
  if (g_failures) fprintf(stderr, "%d check(s) failed\n", g_failures);
  return g_failures ? 1 : 0;
}
