#pragma once
// C++ view of shaders/us_shared.h with its std430 layout checks (see sonovox/gpu/shared.h for the rules).
#include "sonovox/gpu/shared.h"
#include "us_shared.h"

namespace sonovox::gpu::shader {

SVX_STD430(UsParams, 288, 16, speckle_axial_sigma_mm, 256, speckle_cut_scale, 284, beam, 16, tgc_db_hi, 96,
           probe_type, 112, pad1, 156, radius_mm, 160, image_v0_mm, 252);
SVX_STD430(UsTissue, 32, 4, speckle_sigma, 16);
SVX_STD430(UsSample, 32, 4, scatter_re, 16, label, 24);
SVX_STD430(UsPush, 16, 4);
static_assert(offsetof(UsPush, dispatch) == 0);
SVX_STD430(UsTranslatePush, 32, 16, offset_mm, 16);
static_assert(offsetof(UsTranslatePush, dispatch) == 0);

}  // namespace sonovox::gpu::shader
