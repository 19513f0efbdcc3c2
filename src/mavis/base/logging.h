#pragma once

#include <string_view>

namespace mavis {

// Sets the level of the default spdlog logger ("trace", "debug", "info", "warn", "error",
// "off"); logs go to stderr so that stdout stays free for a command's own output.
void SetupLogging(std::string_view level);

}  // namespace mavis
