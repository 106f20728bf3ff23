#pragma once
// Result<T>: a value or an error a person can act on (what was expected, what was found, where).
// Recoverable failures (bad files, missing device features) travel as Result; programmer errors are
// preconditions (SVX_CHECK) that throw std::logic_error with a message. Nothing here exits or aborts.
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace sonovox {

enum class ErrorCode {
  InvalidArgument,  // a parameter or file content is out of range / malformed
  NotFound,         // a file, device or label that should exist does not
  Io,               // the OS refused a read or a write
  Unsupported,      // the device or file asks for something we do not do
  OutOfMemory,      // an allocation (host or device) failed or would exceed a limit
  DeviceLost,       // the GPU went away
  Timeout,          // GPU work did not finish within the submit timeout (a setting; the work is waited for)
  Internal,         // a bug: should not happen
};

const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::Internal;
  std::string message;
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}           // NOLINT: implicit on purpose
  Result(Error error) : v_(std::move(error)) {}       // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { check(); return std::get<0>(v_); }
  const T& value() const& { check(); return std::get<0>(v_); }
  T&& value() && { check(); return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const Error& error() const {
    if (ok()) throw std::logic_error("Result::error() called on a success");
    return std::get<1>(v_);
  }

 private:
  void check() const {
    if (!ok()) throw std::logic_error("Result::value() called on an error: " + std::get<1>(v_).message);
  }
  std::variant<T, Error> v_;
};

// Status: a Result with no value.
struct Ok {};
using Status = Result<Ok>;
inline Status ok_status() { return Ok{}; }

// Builds an Error from stream-able parts: fail(ErrorCode::Io, "cannot open ", path).
template <class... Parts>
Error fail(ErrorCode code, const Parts&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  return Error{code, os.str()};
}

}  // namespace sonovox

// Propagation: returns a failed Status's (or Result's) error from the enclosing function, which returns a
// Status or any Result. SVX_TRY(upload(ctx, buf, data));
#define SVX_TRY(expr)                                                     \
  do {                                                                    \
    if (auto&& svx_try_result_ = (expr); !svx_try_result_) {              \
      return svx_try_result_.error();                                     \
    }                                                                     \
  } while (0)

// Precondition check for programmer errors: loud, with a reason, never an abort.
#define SVX_CHECK(cond, ...)                                                                  \
  do {                                                                                        \
    if (!(cond)) {                                                                            \
      throw std::logic_error(::sonovox::fail(::sonovox::ErrorCode::Internal, __FILE__, ":",  \
                                             __LINE__, ": precondition '", #cond,            \
                                             "' failed: ", __VA_ARGS__).message);             \
    }                                                                                         \
  } while (0)
