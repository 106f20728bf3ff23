// C ABI: version, status strings, last-error slots, contexts (own or borrowed Vulkan device).
#include <cstdio>

#include "capi_internal.h"

namespace ci = sonovox::capi_internal;
namespace sg = sonovox::gpu;
using sonovox::ErrorCode;

namespace sonovox::capi_internal {
namespace {
thread_local std::string t_last_error;
}

svx_status to_status(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return SVX_ERROR_INVALID_ARGUMENT;
    case ErrorCode::NotFound: return SVX_ERROR_NOT_FOUND;
    case ErrorCode::Io: return SVX_ERROR_IO;
    case ErrorCode::Unsupported: return SVX_ERROR_UNSUPPORTED;
    case ErrorCode::OutOfMemory: return SVX_ERROR_OUT_OF_MEMORY;
    case ErrorCode::DeviceLost: return SVX_ERROR_DEVICE_LOST;
    case ErrorCode::Timeout: return SVX_ERROR_TIMEOUT;
    case ErrorCode::Internal: return SVX_ERROR_INTERNAL;
  }
  return SVX_ERROR_INTERNAL;
}

svx_status set_error(svx_context* ctx, svx_status code, const std::string& message) {
  t_last_error = message;
  if (ctx != nullptr) ctx->last_error = message;
  return code;
}

svx_status set_error(svx_context* ctx, const Error& error) { return set_error(ctx, to_status(error.code), error.message); }

const char* thread_last_error() { return t_last_error.c_str(); }

}  // namespace sonovox::capi_internal

extern "C" {

SVX_API uint32_t svx_version(void) {
  return SVX_MAKE_VERSION(SONOVOX_VERSION_MAJOR, SONOVOX_VERSION_MINOR, SONOVOX_VERSION_PATCH);
}

SVX_API const char* svx_version_string(void) { return SONOVOX_VERSION_STRING; }

SVX_API const char* svx_status_string(svx_status status) {
  // Any int may arrive from a C or ctypes caller: read it as an int (loading an out-of-range value as the
  // enum type is undefined behaviour in C++; fuzz_capi found it, docs/RELIABILITY.md finding 9).
  switch (sonovox::capi_internal::enum_value(status)) {
    case SVX_OK: return "SVX_OK";
    case SVX_ERROR_INVALID_ARGUMENT: return "SVX_ERROR_INVALID_ARGUMENT";
    case SVX_ERROR_NOT_FOUND: return "SVX_ERROR_NOT_FOUND";
    case SVX_ERROR_IO: return "SVX_ERROR_IO";
    case SVX_ERROR_UNSUPPORTED: return "SVX_ERROR_UNSUPPORTED";
    case SVX_ERROR_OUT_OF_MEMORY: return "SVX_ERROR_OUT_OF_MEMORY";
    case SVX_ERROR_DEVICE_LOST: return "SVX_ERROR_DEVICE_LOST";
    case SVX_ERROR_TIMEOUT: return "SVX_ERROR_TIMEOUT";
    case SVX_ERROR_BUFFER_TOO_SMALL: return "SVX_ERROR_BUFFER_TOO_SMALL";
    case SVX_ERROR_INTERNAL: return "SVX_ERROR_INTERNAL";
    default: return "unknown status";
  }
}

SVX_API const char* svx_last_error(const svx_context* ctx) {
  return ctx != nullptr ? ctx->last_error.c_str() : ci::thread_last_error();
}

SVX_API svx_status svx_context_desc_init(svx_context_desc* desc) {
  if (desc == nullptr) return ci::null_arg(nullptr, "svx_context_desc_init", "desc");
  *desc = svx_context_desc{};
  desc->struct_size = sizeof(svx_context_desc);
  desc->flags = SVX_CONTEXT_VALIDATION_ENV;
  return SVX_OK;
}

SVX_API svx_status svx_vulkan_device_init(svx_vulkan_device* dev) {
  if (dev == nullptr) return ci::null_arg(nullptr, "svx_vulkan_device_init", "dev");
  *dev = svx_vulkan_device{};
  dev->struct_size = sizeof(svx_vulkan_device);
  return SVX_OK;
}

SVX_API svx_status svx_context_create(const svx_context_desc* desc_in, svx_context** out_ctx) {
  constexpr const char* fn = "svx_context_create";
  return ci::guard(nullptr, fn, [&]() -> svx_status {
    if (out_ctx == nullptr) return ci::null_arg(nullptr, fn, "out_ctx");
    *out_ctx = nullptr;
    svx_context_desc defaults{};
    svx_context_desc_init(&defaults);
    svx_context_desc desc{};
    if (svx_status st = ci::read_desc(nullptr, fn, "desc", desc_in, defaults, desc); st != SVX_OK) return st;
    if ((desc.flags & ~(SVX_CONTEXT_VALIDATION | SVX_CONTEXT_VALIDATION_ENV)) != 0) {
      return ci::set_error(nullptr, SVX_ERROR_INVALID_ARGUMENT,
                           std::string(fn) + ": desc->flags has unknown bits 0x" + std::to_string(desc.flags));
    }
    sg::ContextDesc cd;
    cd.validation = (desc.flags & SVX_CONTEXT_VALIDATION) != 0 ||
                    ((desc.flags & SVX_CONTEXT_VALIDATION_ENV) != 0 && sg::validation_requested_by_env());
    if (desc.app_name != nullptr) cd.app_name = desc.app_name;
    if (desc.device_filter != nullptr) cd.device_filter = desc.device_filter;
    if (desc.vulkan != nullptr) {
      svx_vulkan_device vdef{};
      svx_vulkan_device_init(&vdef);
      svx_vulkan_device v{};
      if (svx_status st = ci::read_desc(nullptr, fn, "desc->vulkan", desc.vulkan, vdef, v); st != SVX_OK) return st;
      if (!v.instance || !v.physical_device || !v.device || !v.queue) {
        return ci::set_error(nullptr, SVX_ERROR_INVALID_ARGUMENT,
                             std::string(fn) + ": desc->vulkan needs instance, physical_device, device and queue "
                                               "(one of them is NULL)");
      }
      if (v.features & ~0xFu) {
        return ci::set_error(nullptr, SVX_ERROR_INVALID_ARGUMENT, std::string(fn) + ": desc->vulkan->features has unknown bits");
      }
      sg::BorrowedDevice b;
      b.instance = static_cast<VkInstance>(v.instance);
      b.physical = static_cast<VkPhysicalDevice>(v.physical_device);
      b.device = static_cast<VkDevice>(v.device);
      b.queue = static_cast<VkQueue>(v.queue);
      b.queue_family = v.queue_family;
      b.enabled.buffer_device_address = (v.features & SVX_FEATURE_BUFFER_DEVICE_ADDRESS) != 0;
      b.enabled.shader_int16 = (v.features & SVX_FEATURE_SHADER_INT16) != 0;
      b.enabled.shader_int64 = (v.features & SVX_FEATURE_SHADER_INT64) != 0;
      b.enabled.storage_buffer_16bit_access = (v.features & SVX_FEATURE_STORAGE_BUFFER_16BIT) != 0;
      b.debug_utils = v.debug_utils != 0;
      cd.borrowed = b;
    }
    auto gpu = sg::Context::create(cd);
    if (!gpu) return ci::set_error(nullptr, ci::to_status(gpu.error().code), std::string(fn) + ": " + gpu.error().message);
    auto ctx = std::make_unique<svx_context>();
    ctx->gpu = std::make_unique<sg::Context>(std::move(gpu).value());
    *out_ctx = ctx.release();
    return SVX_OK;
  });
}

SVX_API svx_status svx_context_destroy(svx_context* ctx) {
  return ci::guard(nullptr, "svx_context_destroy", [&]() -> svx_status {
    if (ctx == nullptr) return SVX_OK;
    if (int n = ctx->live_handles.load(); n > 0) {
      return ci::set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                           "svx_context_destroy: " + std::to_string(n) + " body/rig/simulator handle(s) made from this "
                           "context still live; destroy them first (nothing was destroyed)");
    }
    delete ctx;
    return SVX_OK;
  });
}

SVX_API svx_status svx_context_get_info(svx_context* ctx, svx_context_info* out) {
  constexpr const char* fn = "svx_context_get_info";
  return ci::guard(ctx, fn, [&]() -> svx_status {
    if (ctx == nullptr) return ci::null_arg(nullptr, fn, "ctx");
    svx_context_info info{};
    info.struct_size = sizeof info;
    info.borrowed = ctx->gpu->borrowed() ? 1 : 0;
    info.validation = ctx->gpu->validation_enabled() ? 1 : 0;
    info.queue_family = ctx->gpu->queue_family();
    info.validation_messages = ctx->gpu->validation_message_count();
    std::snprintf(info.device_name, sizeof info.device_name, "%s", ctx->gpu->info().name.c_str());
    return ci::write_out(ctx, fn, "out", out, info);
  });
}

}  // extern "C"
