#include "mavis/base/logging.h"

#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "mavis/base/errors.h"

namespace mavis {

void SetupLogging(std::string_view level) {
  const spdlog::level::level_enum parsed = spdlog::level::from_str(std::string(level));
  if (parsed == spdlog::level::off && level != "off") {
    throw InvalidOptions(
        fmt::format("invalid option: log level '{}', must be one of trace, debug, "
                    "info, warn, error, off",
                    level));
  }
  // Dropping first makes a second call (tests, repeated CLI runs in one process) safe.
  spdlog::drop("mavis");
  auto logger = spdlog::stderr_color_mt("mavis");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  spdlog::set_level(parsed);
}

}  // namespace mavis
