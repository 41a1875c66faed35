#include "colmap_ext/util/timestamp.h"

#include <cmath>
#include <cstdio>

#include "colmap_ext/util/string.h"

namespace dcslam {

int64_t SecondsToNanos(double seconds) {
  return static_cast<int64_t>(std::llround(seconds * 1e9));
}

std::string FormatSecondsExact(int64_t ns) {
  const bool negative = ns < 0;
  // Work with the magnitude as unsigned so INT64_MIN does not overflow.
  const uint64_t mag = negative ? uint64_t(0) - static_cast<uint64_t>(ns)
                                : static_cast<uint64_t>(ns);
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(mag / kNanosPerSecond),
                static_cast<unsigned long long>(mag % kNanosPerSecond));
  return buf;
}

bool ParseSecondsExact(const std::string& input, int64_t* ns) {
  std::string s = Trim(input);
  if (s.empty()) return false;
  bool negative = false;
  if (s[0] == '-' || s[0] == '+') {
    negative = s[0] == '-';
    s = s.substr(1);
  }
  const size_t dot = s.find('.');
  const std::string int_part = dot == std::string::npos ? s : s.substr(0, dot);
  std::string frac = dot == std::string::npos ? "" : s.substr(dot + 1);
  if (int_part.empty() && frac.empty()) return false;
  for (char c : int_part + frac) {
    if (c < '0' || c > '9') return false;
  }
  if (int_part.size() > 10) return false;  // Beyond year 2286: reject.
  int64_t whole = 0;
  for (char c : int_part) whole = whole * 10 + (c - '0');
  bool round_up = false;
  if (frac.size() > 9) {
    round_up = frac[9] >= '5';
    frac.resize(9);
  }
  while (frac.size() < 9) frac.push_back('0');
  int64_t nanos = 0;
  for (char c : frac) nanos = nanos * 10 + (c - '0');
  int64_t total = whole * kNanosPerSecond + nanos + (round_up ? 1 : 0);
  *ns = negative ? -total : total;
  return true;
}

}  // namespace dcslam
