#include <pntfuse/runtime/decimal.hpp>

#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace pntfuse::runtime {
namespace {

static_assert(FLT_EVAL_METHOD == 0, "format_general relies on one rounding to double per operation");
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "digit_bytes puts the first digit in the lowest byte");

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
                                       1000000000000000ull,
                                       10000000000000000ull};

// x < 10^8 as 8 digit values (0..9, not yet ASCII), one per byte, the first digit in the lowest
// byte (memory order on little-endian): x = 10^4 h + l, then per lane (SWAR) /100 and /10 as
// multiply-shifts, exact for lanes < 10^4 and < 100.
std::uint64_t digit_bytes(std::uint32_t x) {
  std::uint64_t v = (x / 10000) | (static_cast<std::uint64_t>(x % 10000) << 32);  // 2 lanes of 32 bits
  const std::uint64_t hundreds = ((v * 10486) >> 20) & 0x0000007f0000007full;
  v = hundreds | ((v - hundreds * 100) << 16);  // 4 lanes of 16 bits, each < 100
  const std::uint64_t tens = ((v * 103) >> 10) & 0x000f000f000f000full;
  return tens | ((v - tens * 10) << 8);  // 8 lanes of 8 bits, each < 10
}

constexpr std::uint64_t kAsciiZeros = 0x3030303030303030ull;  // "00000000"

void store_16(char* out, std::uint64_t first, std::uint64_t second) {
  std::memcpy(out, &first, 8);
  std::memcpy(out + 8, &second, 8);
}

// The 16 chars first:second shifted towards the start by `bytes` (1..14), zeros shifted in.
void store_16_from(char* out, std::uint64_t first, std::uint64_t second, int bytes) {
  const int bits = 8 * bytes;
  if (bits < 64) store_16(out, (first >> bits) | (second << (64 - bits)), second >> bits);
  else store_16(out, second >> (bits - 64), 0);
}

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
// to an integer. m is one correctly rounded operation on exact operands, and rounding is
// monotonic: as 10^(p−1), 10^p and the half-integers below 2^52 are doubles, m is on the same
// side of each as the exact product, or on it. So only an m that is exactly a half-integer is
// undecided; those, subnormals, and every case outside p <= 15 or the exact powers of ten go to
// std::to_chars. The digits are built in two 64-bit words and stored in fixed-size blocks (no
// byte loops): every branch writes within buf[0..31].
char* format_general(double value, int precision, char* buf) {
  const int p = precision;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  const bool negative = (bits >> 63) != 0;
  if ((bits << 1) == 0) {  // ±0
    buf[0] = '-';
    buf[negative] = '0';
    return buf + negative + 1;
  }
  const int biased_exponent = static_cast<int>((bits >> 52) & 0x7ff);
  if (p < 1 || p > 15 || biased_exponent == 0 || biased_exponent == 0x7ff) return fallback(value, p, buf);  // subnormal, inf, NaN
  const double a = std::abs(value);
  // The bits of a are a piecewise-linear log2 a, low by at most 0.0861: e = ⌊log10 a⌋ or, for
  // a within 6.2% above a power of ten, one less (log10 2 as 1292913986 / 2^32).
  const std::int64_t log2_a_q20 = (static_cast<std::int64_t>(bits << 1 >> 1) - (1023ll << 52)) >> 32;
  int e = static_cast<int>((log2_a_q20 * 1292913986) >> 52);
  if (p - 1 - e == 23) ++e;  // the scaling 10^23 is inexact; if e was right, m falls out of range below
  double m = 0.0;
  if (!scaled(a, p - 1 - e, m)) return fallback(value, p, buf);
  if (m >= kPow10[p]) {
    ++e;
    if (!scaled(a, p - 1 - e, m)) return fallback(value, p, buf);
  }
  if (m < kPow10[p - 1] || m >= kPow10[p]) return fallback(value, p, buf);
  // m + 2^52 holds the integer nearest m in its low mantissa bits (m < 2^50; in a directed
  // rounding mode an integer within 1 of m, which the check below also catches).
  const double m_shifted = m + 0x1p52;
  if (std::abs(m - (m_shifted - 0x1p52)) >= 0.5) return fallback(value, p, buf);
  std::uint64_t digits = 0;
  std::memcpy(&digits, &m_shifted, sizeof digits);
  digits &= (1ull << 52) - 1;
  if (digits == kPow10Int[p]) {
    digits = kPow10Int[p - 1];
    ++e;
  }
  // The digits left-aligned in 16 chars: first = chars 0..7, second = 8..15, as values 0..9.
  std::uint64_t first_values = 0, second_values = 0;
  if (p <= 9) {
    const auto nine = static_cast<std::uint32_t>(digits * kPow10Int[9 - p]);
    first_values = digit_bytes(nine / 10);
    second_values = nine % 10;
  } else {
    digits *= kPow10Int[16 - p];
    first_values = digit_bytes(static_cast<std::uint32_t>(digits / 100000000));
    second_values = digit_bytes(static_cast<std::uint32_t>(digits % 100000000));
  }
  // Significant digits once trailing zeros are dropped (a zero digit is a zero byte; the first
  // digit is not zero).
  const int n = second_values ? 16 - __builtin_clzll(second_values) / 8 : 8 - __builtin_clzll(first_values) / 8;
  const std::uint64_t first = first_values + kAsciiZeros, second = second_values + kAsciiZeros;

  char* out = buf;
  *out = '-';
  out += negative;
  if (e < -4 || e >= p) {  // d.ddde±XX
    out[0] = static_cast<char>(first);
    out[1] = '.';
    store_16_from(out + 2, first, second, 1);
    out += n > 1 ? n + 1 : 1;
    out[0] = 'e';
    out[1] = e < 0 ? '-' : '+';
    std::uint32_t x = static_cast<std::uint32_t>(e < 0 ? -e : e);
    if (x >= 100) {
      out[2] = static_cast<char>('0' + x / 100);
      x %= 100;
      ++out;
    }
    out[2] = static_cast<char>('0' + x / 10);
    out[3] = static_cast<char>('0' + x % 10);
    return out + 4;
  }
  if (e >= 0) {  // e + 1 integer digits, then a fraction if n > e + 1 (so e <= 13)
    store_16(out, first, second);
    if (n <= e + 1) return out + e + 1;
    out[e + 1] = '.';
    store_16_from(out + e + 2, first, second, e + 1);
    return out + n + 1;
  }
  std::memcpy(out, "0.000000", 8);  // 0., −e−1 zeros, the digits
  store_16(out + 1 - e, first, second);
  return out + 1 - e + n;
}

}  // namespace pntfuse::runtime
