#pragma once
// C++ view of shaders/us_shared.h with its std430 layout checks (see sonovox/gpu/shared.h for the rules).
#include "sonovox/gpu/shared.h"
#include "us_shared.h"

namespace sonovox::gpu::shader {

SVX_STD430_STRUCT(UsParams, 288, 16);
SVX_STD430_MEMBER(UsParams, speckle_axial_sigma_mm, 256);
SVX_STD430_MEMBER(UsParams, speckle_cut_scale, 284);
SVX_STD430_MEMBER(UsParams, beam, 16);
SVX_STD430_MEMBER(UsParams, tgc_db_hi, 96);
SVX_STD430_MEMBER(UsParams, probe_type, 112);
SVX_STD430_MEMBER(UsParams, pad1, 156);
SVX_STD430_MEMBER(UsParams, radius_mm, 160);
SVX_STD430_MEMBER(UsParams, image_v0_mm, 252);
SVX_STD430_STRUCT(UsTissue, 32, 4);
SVX_STD430_MEMBER(UsTissue, speckle_sigma, 16);
SVX_STD430_STRUCT(UsSample, 32, 4);
SVX_STD430_MEMBER(UsSample, scatter_re, 16);
SVX_STD430_MEMBER(UsSample, label, 24);
SVX_STD430_STRUCT(UsPush, 16, 4);
static_assert(offsetof(UsPush, dispatch) == 0);
SVX_STD430_STRUCT(UsTranslatePush, 32, 16);
SVX_STD430_MEMBER(UsTranslatePush, offset_mm, 16);
static_assert(offsetof(UsTranslatePush, dispatch) == 0);

}  // namespace sonovox::gpu::shader
