/* A C host of libsonovox (compiled as C99, -pedantic -Werror): the call sequence of docs/EMBEDDING.md
 * "plain C/C++ engine", end to end on the built-in phantom with sonovox's own device (validation on):
 * context -> body -> simulator -> scan the liver view into CPU buffers -> check the image is a real B-mode
 * fan with speckle -> same seed, same image; other seed, other speckle -> timings -> slice -> teardown. */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "capi_test.h"

enum { kLiver = 108 };

int main(void) {
  svx_context_desc cd;
  svx_context* ctx = NULL;
  svx_body* body = NULL;
  svx_simulator_desc sd;
  svx_simulator* sim = NULL;
  svx_probe_desc probe;
  svx_placement at;
  svx_scan_output out;
  svx_frame_info info;
  svx_context_info ci;
  uint8_t *image, *labels, *mask, *again, *other;
  float* envelope;
  size_t px, i, inside = 0, inside_lit = 0, outside_lit = 0, liver_n = 0, diff_same = 0, diff_other = 0;
  double liver_sum = 0.0, liver_sq = 0.0, mean, sd_gray;
  int distinct = 0, seen[256] = {0};
  uint32_t stages = 0, k;

  CHECK(SVX_VERSION_MAJOR(svx_version()) == SVX_VERSION_MAJOR(SVX_HEADER_VERSION));
  CHECK(strlen(svx_version_string()) >= 5);

  REQUIRE_OK(NULL, svx_context_desc_init(&cd));
  cd.flags = SVX_CONTEXT_VALIDATION;
  cd.app_name = "sonovox capi C host";
  REQUIRE_OK(NULL, svx_context_create(&cd, &ctx));
  REQUIRE_OK(ctx, svx_body_load(ctx, "phantom", &body));
  REQUIRE_OK(ctx, svx_simulator_desc_init(&sd));
  sd.body = body;
  REQUIRE_OK(ctx, svx_simulator_create(ctx, &sd, &sim));

  liver_view(&probe, &at);
  px = (size_t)probe.image_width * probe.image_height;
  image = (uint8_t*)malloc(px);
  labels = (uint8_t*)malloc(px);
  mask = (uint8_t*)malloc(px);
  again = (uint8_t*)malloc(px);
  other = (uint8_t*)malloc(px);
  envelope = (float*)malloc(sizeof(float) * probe.lines * probe.samples);
  REQUIRE_OK(ctx, svx_scan_output_init(&out));
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  out.image = image; out.image_size = px;
  out.labels = labels; out.labels_size = px;
  out.mask = mask; out.mask_size = px;
  out.envelope = envelope; out.envelope_size = (size_t)probe.lines * probe.samples;
  out.info = &info;
  REQUIRE_OK(ctx, svx_simulator_scan(sim, &probe, &at, &out));

  /* The frame: sizes, the probe snapped onto the skin (moved from x = 250 toward the body), a unit beam. */
  CHECK(info.width == probe.image_width && info.height == probe.image_height);
  CHECK(info.lines == probe.lines && info.samples == probe.samples);
  CHECK(info.position_mm[0] < 249.0 && info.position_mm[0] > 50.0);
  CHECK(fabs(info.beam[0] + 1.0) < 1e-9);
  CHECK(info.gpu_ms_total > 0.0);

  /* The fan: a sizeable masked region, black outside it, lit inside it, labels only inside. */
  for (i = 0; i < px; ++i) {
    if (mask[i]) {
      ++inside;
      if (image[i]) ++inside_lit;
    } else {
      if (image[i] || labels[i]) ++outside_lit;
    }
    if (mask[i] && labels[i] == kLiver) {
      ++liver_n;
      liver_sum += image[i];
      liver_sq += (double)image[i] * image[i];
      if (!seen[image[i]]) { seen[image[i]] = 1; ++distinct; }
    }
  }
  CHECK(inside > px / 5 && inside < px * 9 / 10);
  CHECK(outside_lit == 0);
  CHECK(inside_lit > inside / 2);
  /* Speckle in the liver: many pixels, mid-gray, a spread of several gray levels, many distinct values
   * (a flat fill or noise-free image fails; so does an all-saturated one). */
  CHECK(liver_n > 5000);
  mean = liver_sum / (double)(liver_n ? liver_n : 1);
  sd_gray = sqrt(liver_sq / (double)(liver_n ? liver_n : 1) - mean * mean);
  fprintf(stderr, "liver pixels %lu, mean %.1f, sd %.1f, distinct %d\n", (unsigned long)liver_n, mean, sd_gray, distinct);
  CHECK(mean > 20.0 && mean < 235.0);
  CHECK(sd_gray > 6.0 && sd_gray < 80.0);
  CHECK(distinct > 40);
  /* The envelope is finite and non-negative, and not all zero. */
  {
    double env_sum = 0.0;
    for (i = 0; i < (size_t)probe.lines * probe.samples; ++i) {
      CHECK(envelope[i] >= 0.0f && envelope[i] == envelope[i]);
      env_sum += envelope[i];
      if (g_failures > 20) break;
    }
    CHECK(env_sum > 0.0);
  }

  /* Same seed: the same image bit for bit; another seed: other speckle, same anatomy. */
  out.image = again; out.labels = NULL; out.mask = NULL; out.envelope = NULL; out.info = NULL;
  REQUIRE_OK(ctx, svx_simulator_scan(sim, &probe, &at, &out));
  probe.seed = 8;
  out.image = other;
  REQUIRE_OK(ctx, svx_simulator_scan(sim, &probe, &at, &out));
  for (i = 0; i < px; ++i) {
    if (again[i] != image[i]) ++diff_same;
    if (mask[i] && labels[i] == kLiver && other[i] != image[i]) ++diff_other;
  }
  CHECK(diff_same == 0);
  CHECK(diff_other > liver_n / 2);

  /* A 0.1 host's probe struct (it ends before `bandwidth`) is read with the preset's bandwidth: the same
   * image as the full struct; a narrower bandwidth (a longer pulse) changes the speckle. */
  probe.seed = 7;
  {
    svx_probe_desc old = probe;
    size_t diff_old = 0, diff_bw = 0;
    old.struct_size = (uint32_t)offsetof(svx_probe_desc, bandwidth);
    old.bandwidth = 123.0; /* outside the struct it declares: must not be read */
    out.image = other;
    REQUIRE_OK(ctx, svx_simulator_scan(sim, &old, &at, &out));
    for (i = 0; i < px; ++i) diff_old += other[i] != image[i];
    CHECK(diff_old == 0);
    old = probe;
    old.bandwidth = 0.5 * probe.bandwidth;
    REQUIRE_OK(ctx, svx_simulator_scan(sim, &old, &at, &out));
    for (i = 0; i < px; ++i) diff_bw += mask[i] && labels[i] == kLiver && other[i] != image[i];
    CHECK(diff_bw > liver_n / 2);
    old.bandwidth = 0.0;
    CHECK(svx_simulator_scan(sim, &old, &at, &out) == SVX_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(svx_last_error(ctx), "bandwidth") != NULL);
  }

  /* Per-stage timings: the GPU stages and the host's wall time. */
  REQUIRE_OK(ctx, svx_simulator_stage_count(sim, &stages));
  CHECK(stages >= 7);
  {
    int have_sample = 0, have_host = 0;
    for (k = 0; k < stages; ++k) {
      const char* name = NULL;
      double ms = -1.0;
      REQUIRE_OK(ctx, svx_simulator_stage(sim, k, &name, &ms));
      CHECK(name != NULL && ms >= 0.0);
      if (name && !strcmp(name, "sample")) have_sample = ms > 0.0;
      if (name && !strcmp(name, "host_scan")) have_host = ms > 0.0;
    }
    CHECK(have_sample && have_host);
  }

  /* An axial slice through the liver shows liver; the skin is where snapping put the probe. */
  {
    svx_slice_desc sl;
    uint8_t* slice;
    size_t liver_px = 0;
    uint8_t lab = 0;
    double p[3];
    REQUIRE_OK(ctx, svx_slice_desc_init(&sl));
    sl.origin_mm[0] = 0; sl.origin_mm[1] = 0; sl.origin_mm[2] = 1150;
    sl.normal[0] = 0; sl.normal[1] = 0; sl.normal[2] = -1;
    sl.up[0] = 1; sl.up[1] = 0; sl.up[2] = 0;
    sl.width_px = 300; sl.height_px = 200; sl.pixel_mm = 2.0;
    slice = (uint8_t*)malloc(300 * 200);
    REQUIRE_OK(ctx, svx_simulator_slice(sim, &sl, slice, 300 * 200));
    for (i = 0; i < 300 * 200; ++i) liver_px += slice[i] == kLiver;
    CHECK(liver_px > 500);
    free(slice);
    p[0] = info.position_mm[0] - 1.0; p[1] = info.position_mm[1]; p[2] = info.position_mm[2];
    REQUIRE_OK(ctx, svx_body_label_at(body, p, &lab));
    CHECK(lab != 0);
    p[0] = info.position_mm[0] + 3.0;
    REQUIRE_OK(ctx, svx_body_label_at(body, p, &lab));
    CHECK(lab == 0);
  }

  memset(&ci, 0, sizeof ci);
  ci.struct_size = sizeof ci;
  REQUIRE_OK(ctx, svx_context_get_info(ctx, &ci));
  CHECK(ci.validation == 1);
  CHECK(ci.borrowed == 0);
  if (ci.validation_messages) fprintf(stderr, "%lu validation messages\n", (unsigned long)ci.validation_messages);
  CHECK(ci.validation_messages == 0);

  REQUIRE_OK(ctx, svx_simulator_destroy(sim));
  REQUIRE_OK(ctx, svx_body_destroy(body));
  REQUIRE_OK(NULL, svx_context_destroy(ctx));
  free(image); free(labels); free(mask); free(again); free(other); free(envelope);
  if (g_failures) fprintf(stderr, "%d check(s) failed\n", g_failures);
  return g_failures ? 1 : 0;
}
