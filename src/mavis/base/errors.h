#pragma once

// The three error channels of mavis (STYLE.md section 5):
//  - bad input from a user (files, calibration, options): InputError / InvalidOptions, both
//    UserError, which the CLI reports as one line and exit code 2;
//  - expected outcomes (tracking lost, no consensus): a state in a result struct, never thrown;
//  - bugs (broken invariants): MAVIS_CHECK throws std::logic_error with file:line, in release too.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

namespace mavis {

// Base of every error caused by what a user gave us rather than by a bug.
class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad content in a file or stream. what() reads "path:line: message" (line 0 = whole file),
// the form editors and compilers use, so a user can jump to it.
class InputError : public UserError {
 public:
  InputError(const std::filesystem::path& path, std::int64_t line, const std::string& message);

  const std::filesystem::path& path() const { return path_; }
  std::int64_t line() const { return line_; }
  const std::string& message() const { return message_; }

 private:
  std::filesystem::path path_;
  std::int64_t line_ = 0;
  std::string message_;
};

// An options struct with a value outside its valid range; what() names the field.
class InvalidOptions : public UserError {
 public:
  using UserError::UserError;
};

namespace internal {
[[noreturn]] void ThrowCheckFailure(const char* file, int line, const char* condition,
                                    const std::string& message);
inline std::string CheckMessage() { return {}; }
template <typename... Args>
std::string CheckMessage(fmt::format_string<Args...> format, Args&&... args) {
  return fmt::format(format, std::forward<Args>(args)...);
}
[[noreturn]] void ThrowInvalidOption(const char* name, const std::string& value, const char* op,
                                     const std::string& bound);
}  // namespace internal

}  // namespace mavis

// MAVIS_CHECK(cond) or MAVIS_CHECK(cond, "fmt {}", args...): a broken invariant is a bug.
#define MAVIS_CHECK(condition, ...)                                                       \
  do {                                                                                    \
    if (!(condition)) [[unlikely]] {                                                      \
      ::mavis::internal::ThrowCheckFailure(__FILE__, __LINE__, #condition,                \
                                           ::mavis::internal::CheckMessage(__VA_ARGS__)); \
    }                                                                                     \
  } while (false)

#define MAVIS_INTERNAL_CHECK_OPTION(field, op, bound)                                \
  do {                                                                               \
    if (!((field)op(bound))) {                                                       \
      ::mavis::internal::ThrowInvalidOption(#field, ::fmt::format("{}", field), #op, \
                                            ::fmt::format("{}", bound));             \
    }                                                                                \
  } while (false)

// Options checks: "invalid option: max_features = 0, must be > 0".
#define MAVIS_CHECK_OPTION_GT(field, bound) MAVIS_INTERNAL_CHECK_OPTION(field, >, bound)
#define MAVIS_CHECK_OPTION_GE(field, bound) MAVIS_INTERNAL_CHECK_OPTION(field, >=, bound)
#define MAVIS_CHECK_OPTION_LT(field, bound) MAVIS_INTERNAL_CHECK_OPTION(field, <, bound)
#define MAVIS_CHECK_OPTION_LE(field, bound) MAVIS_INTERNAL_CHECK_OPTION(field, <=, bound)
