// Timestamps are int64 nanoseconds everywhere inside DC-SLAM. Text files use
// seconds with exactly 9 decimals, converted by integer arithmetic so that a
// write/read round trip is exact.
#pragma once

#include <cstdint>
#include <string>

namespace dcslam {

using timestamp_ns_t = int64_t;

constexpr int64_t kNanosPerSecond = 1000000000;

inline double NanosToSeconds(int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}
int64_t SecondsToNanos(double seconds);

// "1700000000.123456789" for 1700000000123456789; negative values keep sign.
std::string FormatSecondsExact(int64_t ns);
// Parses a decimal seconds string ("12", "12.5", "-0.25", "1.000000001")
// exactly into nanoseconds; more than 9 decimals are rounded. Returns false
// on malformed input.
bool ParseSecondsExact(const std::string& s, int64_t* ns);

}  // namespace dcslam
