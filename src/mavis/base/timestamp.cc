#include "mavis/base/timestamp.h"

#include <cstdlib>

#include <fmt/format.h>

namespace mavis {

std::string FormatSeconds(Timestamp t_ns) {
  const bool negative = t_ns < 0;
  const std::uint64_t magnitude =
      negative ? static_cast<std::uint64_t>(-(t_ns + 1)) + 1 : static_cast<std::uint64_t>(t_ns);
  return fmt::format("{}{}.{:09d}", negative ? "-" : "", magnitude / 1'000'000'000ULL,
                     magnitude % 1'000'000'000ULL);
}

}  // namespace mavis
