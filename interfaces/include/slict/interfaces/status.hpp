#pragma once
// Errors as values (ARCHITECTURE.md: libraries never exit()). `Result<T>` holds a T or an Error;
// `Status` is Result<void>. Tools turn an Error into a message and a non-zero exit status.
#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace slict {

enum class ErrorCode {
  kInvalidArgument,  // a wrong option value, a bad call
  kNotFound,         // a file, topic, key or field that is not there
  kCorrupt,          // data that breaks its format's rules
  kTruncated,        // data that ends before its format says it should
  kUnsupported,      // valid data slict does not handle (names what it found)
  kIo,               // the operating system refused (open, read, write)
  kFailed,           // an algorithm could not produce a result (did not converge, degenerate)
};

const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kFailed;
  std::string message;

  /// "corrupt: <message>"
  std::string to_string() const;
  /// Prefixes context: Error{kCorrupt,"bad op"}.wrap("chunk at offset 4096") -> "chunk at offset 4096: bad op".
  Error wrap(const std::string& context) const { return Error{code, context + ": " + message}; }
};

inline Error make_error(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design, like std::expected
  Result(Error error) : v_(std::move(error)) {}  // NOLINT

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { assert(ok()); return std::get<0>(v_); }
  const T& value() const& { assert(ok()); return std::get<0>(v_); }
  T&& value() && { assert(ok()); return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const { assert(!ok()); return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : e_(std::move(error)) {}  // NOLINT

  bool ok() const { return !e_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { assert(!ok()); return *e_; }

 private:
  std::optional<Error> e_;
};

using Status = Result<void>;
inline Status ok_status() { return Status(); }

}  // namespace slict

/// Returns the error of a Result/Status expression from the enclosing function.
#define SLICT_RETURN_IF_ERROR(expr)                       \
  do {                                                    \
    auto slict_status_ = (expr);                          \
    if (!slict_status_.ok()) return slict_status_.error(); \
  } while (false)

#define SLICT_CONCAT_INNER_(a, b) a##b
#define SLICT_CONCAT_(a, b) SLICT_CONCAT_INNER_(a, b)
/// `SLICT_ASSIGN_OR_RETURN(auto x, f());` declares x from a Result or returns its error.
#define SLICT_ASSIGN_OR_RETURN(decl, expr) \
  SLICT_ASSIGN_OR_RETURN_IMPL_(SLICT_CONCAT_(slict_result_, __LINE__), decl, expr)
#define SLICT_ASSIGN_OR_RETURN_IMPL_(tmp, decl, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return tmp.error();                  \
  decl = std::move(tmp).value()
