#pragma once
// Everything of engine/gpu in one include.
#include "sonovox/gpu/buffer.h"
#include "sonovox/gpu/command.h"
#include "sonovox/gpu/context.h"
#include "sonovox/gpu/descriptor.h"
#include "sonovox/gpu/dispatch.h"
#include "sonovox/gpu/fault.h"
#include "sonovox/gpu/image.h"
#include "sonovox/gpu/ownership.h"
#include "sonovox/gpu/pipeline.h"
#include "sonovox/gpu/shared.h"
#include "sonovox/gpu/timestamp.h"
#include "sonovox/gpu/transfer.h"
