#include "mavis/base/errors.h"

namespace mavis {

namespace {
std::string FormatLocation(const std::filesystem::path& path, std::int64_t line) {
  return line > 0 ? fmt::format("{}:{}", path.string(), line) : path.string();
}
}  // namespace

InputError::InputError(const std::filesystem::path& path, std::int64_t line,
                       const std::string& message)
    : UserError(fmt::format("{}: {}", FormatLocation(path, line), message)),
      path_(path),
      line_(line),
      message_(message) {}

namespace internal {

void ThrowCheckFailure(const char* file, int line, const char* condition,
                       const std::string& message) {
  throw std::logic_error(
      message.empty() ? fmt::format("{}:{}: check failed: {}", file, line, condition)
                      : fmt::format("{}:{}: check failed: {}: {}", file, line, condition, message));
}

void ThrowInvalidOption(const char* name, const std::string& value, const char* op,
                        const std::string& bound) {
  throw InvalidOptions(
      fmt::format("invalid option: {} = {}, must be {} {}", name, value, op, bound));
}

}  // namespace internal
}  // namespace mavis
