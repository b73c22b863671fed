#include <pntfuse/runtime/decimal.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>

namespace pntfuse::runtime {
namespace {

constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
constexpr std::uint64_t kPow10Int[] = {1ull,
                                       10ull,
                                       100ull,
                                       1000ull,
                                       10000ull,
                                       100000ull,
                                       1000000ull,
                                       10000000ull,
                                       100000000ull,
                                       1000000000ull,
                                       10000000000ull,
                                       100000000000ull,
                                       1000000000000ull,
                                       10000000000000ull,
                                       100000000000000ull,
                                       1000000000000000ull};

char* fallback(double value, int precision, char* buf) {
  return std::to_chars(buf, buf + 32, value, std::chars_format::general, precision).ptr;
}

// |v| · 10^s, exact powers only (|s| <= 22): one correctly rounded multiplication or division.
bool scaled(double v, int s, double& out) {
  if (s > 22 || s < -22) return false;
  out = s >= 0 ? v * kPow10[s] : v / kPow10[-s];
  return true;
}

}  // namespace

// With e = ⌊log10 |v|⌋ and m = |v| · 10^(p−1−e) in [10^(p−1), 10^p), the digits are m rounded
// to an integer. m carries one rounding (≤ ½ ulp), so the rounding direction is exact unless m
// lies within a few ulp of a half-integer: those rare values, and every case outside p <= 15 or
// the exact powers of ten, go to std::to_chars.
char* format_general(double value, int precision, char* buf) {
  const int p = precision;
  if (p < 1 || p > 15 || !std::isfinite(value) || value == 0.0) return fallback(value, p, buf);
  const double a = std::abs(value);
  int e2 = 0;
  std::frexp(a, &e2);  // a in [2^(e2−1), 2^e2)
  // ⌊(e2 − 1) log10 2⌋ (78913 / 2^18 ≈ log10 2): e or e − 1, fixed below.
  int e = ((e2 - 1) * 78913) >> 18;
  double m = 0.0;
  if (!scaled(a, p - 1 - e, m)) return fallback(value, p, buf);
  if (m < kPow10[p - 1]) {
    --e;
    if (!scaled(a, p - 1 - e, m)) return fallback(value, p, buf);
  } else if (m >= kPow10[p]) {
    ++e;
    if (!scaled(a, p - 1 - e, m)) return fallback(value, p, buf);
  }
  if (m < kPow10[p - 1] || m >= kPow10[p]) return fallback(value, p, buf);
  const double whole = std::floor(m);
  const double frac = m - whole;
  if (std::abs(frac - 0.5) <= 4.0 * m * 0x1p-52) return fallback(value, p, buf);
  std::uint64_t digits = static_cast<std::uint64_t>(whole) + (frac > 0.5 ? 1 : 0);
  if (digits == kPow10Int[p]) {
    digits = kPow10Int[p - 1];
    ++e;
  }
  char d[16];  // the p significant digits
  for (int i = p - 1; i >= 0; --i) {
    d[i] = static_cast<char>('0' + digits % 10);
    digits /= 10;
  }
  int last = p - 1;  // the last significant digit kept (trailing zeros dropped)
  while (last > 0 && d[last] == '0') --last;

  char* out = buf;
  if (value < 0) *out++ = '-';
  if (e < -4 || e >= p) {
    *out++ = d[0];
    if (last > 0) {
      *out++ = '.';
      for (int i = 1; i <= last; ++i) *out++ = d[i];
    }
    *out++ = 'e';
    *out++ = e < 0 ? '-' : '+';
    const int x = std::abs(e);
    if (x >= 100) *out++ = static_cast<char>('0' + x / 100);
    *out++ = static_cast<char>('0' + (x / 10) % 10);
    *out++ = static_cast<char>('0' + x % 10);
  } else if (e >= 0) {
    for (int i = 0; i <= e; ++i) *out++ = d[i];
    if (last > e) {
      *out++ = '.';
      for (int i = e + 1; i <= last; ++i) *out++ = d[i];
    }
  } else {
    *out++ = '0';
    *out++ = '.';
    for (int i = 0; i < -e - 1; ++i) *out++ = '0';
    for (int i = 0; i <= last; ++i) *out++ = d[i];
  }
  return out;
}

}  // namespace pntfuse::runtime
