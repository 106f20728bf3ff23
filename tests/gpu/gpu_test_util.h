#pragma once
// Shared fixture for Vulkan tests: a Context with validation forced on, created loudly, and the
// end-of-test check that the validation layer said nothing.
//
//   TEST_CASE("my kernel", "[vulkan]") {
//     auto ctx = sonovox::gpu::test::make_test_context();
//     ... work ...
//     SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx);
//   }
#include <algorithm>
#include <chrono>
#include <string>

#include <catch2/catch_test_macros.hpp>

#include "sonovox/gpu/gpu.h"

namespace sonovox::gpu::test {

// Validation on, app name "sonovox-tests", GPU waits of up to 10 minutes (ctest's per-test timeouts
// catch hangs; a loaded CI machine can stretch one lavapipe submission far beyond its usual seconds);
// FAILs the current test (with the reason) if creation fails.
inline Context make_test_context(ContextDesc desc = {}) {
  desc.validation = true;
  desc.submit_timeout = std::max(desc.submit_timeout, std::chrono::milliseconds(600'000));
  if (desc.app_name.empty() || desc.app_name == "sonovox") desc.app_name = "sonovox-tests";
  Result<Context> ctx = Context::create(desc);
  if (!ctx) FAIL("gpu::Context::create failed: " << ctx.error().message);
  return std::move(ctx).value();
}

// Unwraps a Result, FAILing the test with its message on error.
template <class T>
T require_ok(Result<T> r, const char* what) {
  if (!r) FAIL(what << " failed: " << r.error().message);
  return std::move(r).value();
}
inline void require_ok(const Status& s, const char* what) {
  if (!s) FAIL(what << " failed: " << s.error().message);
}

}  // namespace sonovox::gpu::test

// Every Vulkan test ends with this: a validation warning or error fails the test, and prints.
#define SVX_REQUIRE_NO_VALIDATION_MESSAGES(ctx)      \
  do {                                               \
    INFO((ctx).validation_report());                 \
    REQUIRE((ctx).validation_enabled());             \
    REQUIRE((ctx).validation_message_count() == 0);  \
  } while (0)

#define SVX_REQUIRE_OK(expr) ::sonovox::gpu::test::require_ok((expr), #expr)
