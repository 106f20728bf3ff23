/* An installed-tree host of libsonovox (C99): context -> the built-in phantom -> one scan of the liver view
 * (tests/capi/capi_test.h) -> the image must be a B-mode fan: black outside the mask, lit and speckled
 * inside it, liver among the labels. Validation follows SONOVOX_VALIDATION (the tests set it) and must report
 * nothing. SONOVOX_EXPECTED_VERSION is the version the package metadata (CMake config or pkg-config) gave. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sonovox/sonovox.h>

#ifndef SONOVOX_EXPECTED_VERSION
#  error "build with -DSONOVOX_EXPECTED_VERSION=\"<the package's version>\""
#endif

enum { kLiver = 108 };

static int failures = 0;
#define EXPECT(cond)                                                     \
  do {                                                                   \
    if (!(cond)) {                                                       \
      fprintf(stderr, "consumer: check failed: %s (line %d)\n", #cond, __LINE__); \
      ++failures;                                                        \
    }                                                                    \
  } while (0)
#define CALL(ctx, call)                                                                       \
  do {                                                                                        \
    svx_status st_ = (call);                                                                  \
    if (st_ != SVX_OK) {                                                                      \
      fprintf(stderr, "consumer: %s -> %s: %s\n", #call, svx_status_string(st_), svx_last_error(ctx)); \
      return 1;                                                                               \
    }                                                                                         \
  } while (0)

int main(void) {
  svx_context_desc cd;
  svx_context* ctx = NULL;
  svx_body* body = NULL;
  svx_simulator_desc sd;
  svx_simulator* sim = NULL;
  svx_probe_desc probe;
  svx_placement at;
  svx_scan_output out;
  svx_context_info ci;
  uint8_t *image, *labels, *mask;
  size_t px, i, inside = 0, lit = 0, stray = 0, liver = 0;
  int seen[256] = {0}, distinct = 0;

  /* Header and library agree, and both are the version the package metadata announced. */
  EXPECT(SVX_VERSION_MAJOR(svx_version()) == SVX_VERSION_MAJOR(SVX_HEADER_VERSION));
  EXPECT(strcmp(svx_version_string(), SONOVOX_EXPECTED_VERSION) == 0);

  CALL(NULL, svx_context_desc_init(&cd));  /* default flags: validation when SONOVOX_VALIDATION=1 */
  cd.app_name = "sonovox install test";
  CALL(NULL, svx_context_create(&cd, &ctx));
  CALL(ctx, svx_body_load(ctx, "phantom", &body));
  CALL(ctx, svx_simulator_desc_init(&sd));
  sd.body = body;
  CALL(ctx, svx_simulator_create(ctx, &sd, &sim));

  probe.struct_size = sizeof probe;
  CALL(NULL, svx_probe_preset(SVX_PROBE_CONVEX, &probe));
  probe.depth_mm = 180.0;
  probe.seed = 7;
  CALL(NULL, svx_placement_init(&at));
  at.flags = SVX_PLACEMENT_SNAP_TO_SKIN;
  at.position_mm[0] = 250.0; at.position_mm[1] = -70.0; at.position_mm[2] = 1150.0;
  at.beam[0] = -1.0; at.beam[1] = 0.0; at.beam[2] = 0.0;
  at.lateral[0] = 0.0; at.lateral[1] = 0.0; at.lateral[2] = 1.0;

  px = (size_t)probe.image_width * probe.image_height;
  image = (uint8_t*)malloc(px);
  labels = (uint8_t*)malloc(px);
  mask = (uint8_t*)malloc(px);
  if (!image || !labels || !mask) return 1;
  CALL(ctx, svx_scan_output_init(&out));
  out.image = image; out.image_size = px;
  out.labels = labels; out.labels_size = px;
  out.mask = mask; out.mask_size = px;
  CALL(ctx, svx_simulator_scan(sim, &probe, &at, &out));

  for (i = 0; i < px; ++i) {
    if (mask[i]) {
      ++inside;
      if (image[i]) ++lit;
      if (labels[i] == kLiver) {
        ++liver;
        if (!seen[image[i]]) { seen[image[i]] = 1; ++distinct; }
      }
    } else if (image[i] || labels[i]) {
      ++stray;
    }
  }
  fprintf(stderr, "consumer: %lux%lu image, fan %lu px (%lu lit), liver %lu px, %d gray levels in the liver\n",
          (unsigned long)probe.image_width, (unsigned long)probe.image_height, (unsigned long)inside,
          (unsigned long)lit, (unsigned long)liver, distinct);
  EXPECT(inside > px / 5 && inside < px * 9 / 10);
  EXPECT(stray == 0);
  EXPECT(lit > inside / 2);
  EXPECT(liver > 5000);
  EXPECT(distinct > 40);

  memset(&ci, 0, sizeof ci);
  ci.struct_size = sizeof ci;
  CALL(ctx, svx_context_get_info(ctx, &ci));
  if (getenv("SONOVOX_VALIDATION") && strcmp(getenv("SONOVOX_VALIDATION"), "1") == 0) EXPECT(ci.validation == 1);
  EXPECT(ci.validation_messages == 0);

  CALL(ctx, svx_simulator_destroy(sim));
  CALL(ctx, svx_body_destroy(body));
  CALL(NULL, svx_context_destroy(ctx));
  free(image); free(labels); free(mask);
  if (failures) fprintf(stderr, "consumer: %d check(s) failed\n", failures);
  return failures ? 1 : 0;
}
