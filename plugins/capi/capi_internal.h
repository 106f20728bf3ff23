#pragma once
// Internals of the C ABI: what the opaque handles hold, the exception/status boundary and the
// struct_size-aware descriptor readers. Only plugins/capi/*.cpp include this.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <atomic>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sonovox/gpu/gpu.h"
#include "sonovox/result.h"
#include "sonovox/rig/pose.h"
#include "sonovox/rig/skeleton.h"
#include "sonovox/sonovox.h"
#include "sonovox/ultrasound/probe.h"
#include "sonovox/session/scan_session.h"
#include "sonovox/ultrasound/scanner.h"
#include "sonovox/volume/slice.h"
#include "sonovox/volume/label_volume.h"

// Handles count who still uses them: svx_context_destroy refuses while a body, rig or simulator made from
// the context lives, and svx_body_destroy / svx_rig_destroy while a simulator uses them (an error naming
// what to destroy first, instead of freeing memory and GPU objects something still points to).
struct svx_context {
  std::unique_ptr<sonovox::gpu::Context> gpu;  // on the heap: scanners keep a pointer to it
  std::string last_error;
  std::atomic<int> live_handles{0};  // bodies, rigs and simulators made from it, not yet destroyed
};

struct svx_body {
  svx_context* ctx = nullptr;
  sonovox::LabelVolume volume;
  std::atomic<int> users{0};  // simulators made with it
};

struct svx_rig {
  svx_context* ctx = nullptr;
  sonovox::Rig rig;
  std::atomic<int> users{0};  // simulators made with it
};

struct svx_simulator {
  svx_context* ctx = nullptr;
  svx_body* body = nullptr;
  svx_rig* rig = nullptr;
  std::optional<sonovox::ScanSession> session;  // the scanner, and the posed body once one is asked for
  // Body state: the pose (rest when empty), the breathing phase and model, the posed -> rest mapping.
  sonovox::Pose pose;
  double breath_phase = 0.0;
  svx_breath_model breath_model = SVX_BREATH_ORGAN_MOTION;
  svx_mapping_mode mapping = SVX_MAPPING_IDENTITY;
  // The last scan's stage timings (GPU stages, then host stages).
  std::vector<std::pair<std::string, double>> stages;
  // Scans into a host VkImage: a staging buffer, one command buffer and its fence.
  sonovox::gpu::CommandPool copy_pool;
  VkCommandBuffer copy_cmd = VK_NULL_HANDLE;
  sonovox::gpu::Fence copy_fence;
  sonovox::gpu::Buffer copy_staging;
  bool copy_pending = false;
  bool rig_dirty = true;  // pose, breath or mapping changed since the session was last posed (capi_rig.cpp)  // pose, breath or mapping changed since the mapping was last built
  svx_simulator();
  ~svx_simulator();
};

namespace sonovox::capi_internal {

svx_status to_status(ErrorCode code);
// Records "function: message" in the context (when known) and in this thread's slot; returns `code`.
svx_status set_error(svx_context* ctx, svx_status code, const std::string& message);
svx_status set_error(svx_context* ctx, const Error& error);
const char* thread_last_error();

// Runs `body` (returning svx_status) and turns every escaping exception into a status + message.
template <class Body>
svx_status guard(svx_context* ctx, const char* function, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    try { return set_error(ctx, SVX_ERROR_OUT_OF_MEMORY, std::string(function) + ": out of host memory"); } catch (...) {}
    return SVX_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    try { return set_error(ctx, SVX_ERROR_INTERNAL, std::string(function) + ": internal error: " + e.what()); } catch (...) {}
    return SVX_ERROR_INTERNAL;
  } catch (...) {
    try { return set_error(ctx, SVX_ERROR_INTERNAL, std::string(function) + ": unknown internal error"); } catch (...) {}
    return SVX_ERROR_INTERNAL;
  }
}

// A caller descriptor read field by field up to its struct_size: fields past it keep `defaults`.
// InvalidArgument when the pointer is NULL or struct_size is below the first published size.
template <class T>
svx_status read_desc(svx_context* ctx, const char* function, const char* what, const T* in, const T& defaults,
                     T& out, size_t min_size = sizeof(T)) {
  if (in == nullptr) return set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(function) + ": " + what + " is NULL");
  if (in->struct_size < min_size) {
    return set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                     std::string(function) + ": " + what + "->struct_size is " + std::to_string(in->struct_size) +
                         ", expected at least " + std::to_string(min_size) + " (sizeof(" + what +
                         ") when this library was built; set it with sizeof or the *_init function)");
  }
  out = defaults;
  std::memcpy(static_cast<void*>(&out), static_cast<const void*>(in), std::min<size_t>(in->struct_size, sizeof(T)));
  out.struct_size = uint32_t(sizeof(T));
  return SVX_OK;
}

// Writes `value` into a caller output struct, at most its struct_size bytes (struct_size kept).
template <class T>
svx_status write_out(svx_context* ctx, const char* function, const char* what, T* out, const T& value,
                     size_t min_size = sizeof(T)) {
  if (out == nullptr) return set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(function) + ": " + what + " is NULL");
  if (out->struct_size < min_size) {
    return set_error(ctx, SVX_ERROR_INVALID_ARGUMENT,
                     std::string(function) + ": " + what + "->struct_size is " + std::to_string(out->struct_size) +
                         ", expected at least " + std::to_string(min_size));
  }
  const uint32_t size = out->struct_size;
  std::memcpy(static_cast<void*>(out), static_cast<const void*>(&value), std::min<size_t>(size, sizeof(T)));
  out->struct_size = size;
  return SVX_OK;
}

// The integer a C enum argument holds, read as bytes: a host may pass any int, and loading an out-of-range
// value through the C++ enum type is undefined behaviour (UBSan -fsanitize=enum).
template <class E>
inline int enum_value(const E& e) {
  static_assert(sizeof(E) == sizeof(int), "C enums are int-sized here");
  int v;
  std::memcpy(&v, &e, sizeof v);
  return v;
}

inline svx_status null_arg(svx_context* ctx, const char* function, const char* what) {
  return set_error(ctx, SVX_ERROR_INVALID_ARGUMENT, std::string(function) + ": " + what + " is NULL");
}

// svx_body_load / svx_rig_load: checks the arguments, loads `spec` (argument `spec_name`) with `load`, keeps
// the value in a new handle's `member` and counts the handle as live on ctx.
template <class H, class V, class Load>
svx_status load_handle(svx_context* ctx, const char* fn, const char* spec, const char* spec_name, H** out,
                       const char* out_name, V H::*member, Load&& load) {
  return guard(ctx, fn, [&]() -> svx_status {
    if (ctx == nullptr) return null_arg(nullptr, fn, "ctx");
    if (out == nullptr) return null_arg(ctx, fn, out_name);
    *out = nullptr;
    if (spec == nullptr) return null_arg(ctx, fn, spec_name);
    auto value = load(spec);
    if (!value) return set_error(ctx, to_status(value.error().code), std::string(fn) + ": " + value.error().message);
    auto h = std::make_unique<H>();
    h->ctx = ctx;
    (*h).*member = std::move(value).value();
    *out = h.release();
    ++ctx->live_handles;
    return SVX_OK;
  });
}

// svx_body_destroy / svx_rig_destroy: NULL is a no-op; refused (nothing destroyed) while a simulator made
// with the handle (`what`) lives.
template <class H>
svx_status destroy_shared_handle(H* h, const char* fn, const char* what) {
  return guard(h ? h->ctx : nullptr, fn, [&]() -> svx_status {
    if (h == nullptr) return SVX_OK;
    if (int n = h->users.load(); n > 0) {
      return set_error(h->ctx, SVX_ERROR_INVALID_ARGUMENT,
                       std::string(fn) + ": " + std::to_string(n) + " simulator(s) made with this " + what +
                           " still live; svx_simulator_destroy them first (nothing was destroyed)");
    }
    --h->ctx->live_handles;
    delete h;
    return SVX_OK;
  });
}

// Probe and placement conversions (validated by the engine's validate()).
svx_status to_probe(svx_context* ctx, const char* function, const svx_probe_desc* in, ProbeDesc& out);
svx_status to_placement(svx_context* ctx, const char* function, const svx_placement* in, ProbePlacement& out,
                        bool& snap);
svx_probe_desc from_probe(const ProbeDesc& p);

// Rig state -> the session's pose and mapping, and the slice's point map (capi_rig.cpp); the identity when
// the body is in its rest pose.
bool at_rest(const svx_simulator& sim);
Status apply_body_state(svx_simulator& sim);
Status slice_point_map(svx_simulator& sim, PointMapFn& map);
// snap_to_skin on the posed body (the rest volume's snap_to_skin when at rest).
Result<ProbePlacement> snap_posed(svx_simulator& sim, const ProbePlacement& at, double search_mm);

}  // namespace sonovox::capi_internal
