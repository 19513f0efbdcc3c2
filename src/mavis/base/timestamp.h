#pragma once

// Time in mavis is an int64 count of nanoseconds (the EuRoC convention): exact, ordered and
// free of the rounding that double seconds suffer at 1.4e9 s epochs. Subtract in int64, then
// convert the (small) difference to seconds.

#include <cmath>
#include <cstdint>
#include <string>

namespace mavis {

using Timestamp = std::int64_t;  // nanoseconds

inline constexpr Timestamp kNanosecondsPerSecond = 1'000'000'000;

constexpr double ToSeconds(Timestamp t_ns) { return static_cast<double>(t_ns) * 1e-9; }

// Rounds to the nearest nanosecond. Seconds at today's epochs carry ~0.2 us of double precision,
// so a TUM file written with 6 decimals comes back within 0.5 us of the original stamp.
inline Timestamp FromSeconds(double t_s) { return std::llround(t_s * 1e9); }

constexpr Timestamp FromMilliseconds(std::int64_t t_ms) { return t_ms * 1'000'000; }

// "1403715273.262142976": exact decimal seconds, for files and messages.
std::string FormatSeconds(Timestamp t_ns);

}  // namespace mavis
