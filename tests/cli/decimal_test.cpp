// format_general against std::to_chars(general, p) (which is printf's %.<p>g): byte-identical
// for every precision 1..17 on random magnitudes, random bit patterns (subnormals, the extremes),
// exact halfway cases, neighbours of powers of ten and of the values that round up to the next
// power, special values; in every rounding mode; and never writing past buf[31].
#include <pntfuse/runtime/decimal.hpp>

#include <gtest/gtest.h>

#include <cfenv>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr std::size_t kBufferSize = 32;  // what format_general may use

std::string fast(double v, int p) {
  char buf[kBufferSize];
  return std::string(buf, pntfuse::runtime::format_general(v, p, buf));
}
std::string reference(double v, int p) {
  char buf[40];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, p).ptr);
}

double from_bits(std::uint64_t bits) {
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// Counts (and reports the first few) values on which format_general and std::to_chars differ.
class Comparison {
 public:
  void check(double v, int p) {
    const std::string got = fast(v, p), want = reference(v, p);
    if (got == want) return;
    if (++mismatches_ <= 10) ADD_FAILURE() << "p = " << p << ", bits " << std::hexfloat << v << ": " << got << " vs " << want;
  }
  long mismatches() const { return mismatches_; }

 private:
  long mismatches_ = 0;
};

// Values of every kind the fast path must get right or hand to std::to_chars.
std::vector<double> hard_and_random_values(std::mt19937_64& rng, int p, long count) {
  std::uniform_real_distribution<double> exponent(-40.0, 40.0), unit(-1.0, 1.0), mantissa(1.0, 10.0);
  std::uniform_int_distribution<int> any_power(-323, 308);
  std::vector<double> values;
  for (long k = 0; k < count; ++k) {
    switch (k % 9) {
      case 0: values.push_back(unit(rng) * std::pow(10.0, exponent(rng))); break;
      case 1: values.push_back(std::round(unit(rng) * 1e6) / 1e3); break;  // short decimals
      case 2: values.push_back(static_cast<double>(static_cast<long>(unit(rng) * 1e12))); break;
      case 3: {  // neighbours of 10^k, and of 10^k (1 − ½ 10^−p), which rounds up to 10^k
        const double power = std::pow(10.0, any_power(rng));
        const double near = k % 2 ? power : power * (1.0 - 0.5 * std::pow(10.0, -p));
        values.push_back(std::nextafter(near, (k / 9) % 2 ? 0.0 : 1e308));
        values.push_back(near);
        break;
      }
      case 4: {  // ties: p digits then a 5, exact in binary (an integer, a binary fraction) or not
        values.push_back((std::round(unit(rng) * 1e5) + 0.5) * std::pow(10.0, static_cast<int>(exponent(rng) / 4)));
        values.push_back(std::ldexp(std::round(unit(rng) * 1e4) + 0.5, -static_cast<int>(k % 7)));
        std::string decimal = "0.";  // the double nearest 0.d1…dp5 · 10^x, just above or below the tie
        for (int i = 0; i < p; ++i) decimal += static_cast<char>('0' + (i == 0 ? 1 + rng() % 9 : rng() % 10));
        decimal += "5e" + std::to_string(any_power(rng));
        values.push_back(std::strtod(decimal.c_str(), nullptr));
        break;
      }
      case 5: values.push_back(from_bits(rng())); break;  // any bit pattern: subnormals, NaNs, the extremes
      case 6: values.push_back(from_bits(rng() >> 12)); break;  // subnormals
      case 7:  // up to 6% above a power of ten, where the exponent estimate is one low
        values.push_back(mantissa(rng) * 0.00618 * std::pow(10.0, any_power(rng)) + std::pow(10.0, any_power(rng)));
        break;
      default:  // around the smallest and largest magnitudes scaled by an exact power of ten
        values.push_back(mantissa(rng) * std::pow(10.0, (p - 1) - 23 + static_cast<int>(k % 3)));
        values.push_back(mantissa(rng) * std::pow(10.0, (p - 1) + 21 + static_cast<int>(k % 3)));
    }
  }
  return values;
}

TEST(FormatGeneral, EqualsToCharsForEveryPrecisionOnRandomAndHardValues) {
  std::mt19937_64 rng(5);
  Comparison comparison;
  for (int p = 1; p <= 17; ++p)
    for (double v : hard_and_random_values(rng, p, 60000)) {
      comparison.check(v, p);
      comparison.check(-v, p);
    }
  EXPECT_EQ(comparison.mismatches(), 0);
}

TEST(FormatGeneral, EqualsToCharsOnSpecialValues) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {0.0, -0.0, 1.0, -1.0, 0.5, 0.125, 1e-5, 1e-4, 9.9999999995e-5, 123456789.0, 999999999.5, 1e9, 1e15,
                   1e22, 1e23, 1e300, 4.9e-324, std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::denorm_min(), inf, -inf, std::numeric_limits<double>::quiet_NaN(),
                   -std::numeric_limits<double>::quiet_NaN()})
    for (int p = 1; p <= 17; ++p) EXPECT_EQ(fast(v, p), reference(v, p)) << v << " p = " << p;
  EXPECT_EQ(fast(0.000299988322, 9), "0.000299988322");
  EXPECT_EQ(fast(-1.45e-08, 9), "-1.45e-08");
  EXPECT_EQ(fast(-0.0, 9), "-0");
  EXPECT_EQ(fast(123456789012345.0, 15), "123456789012345");
  EXPECT_EQ(fast(0.125, 2), "0.12");  // a tie: to even
}

// The scaling and the rounding to an integer are floating-point operations; std::to_chars is
// exact, so a directed rounding mode must not change a digit.
TEST(FormatGeneral, EqualsToCharsInEveryRoundingMode) {
  std::mt19937_64 rng(11);
  const std::vector<double> values = hard_and_random_values(rng, 9, 30000);
  for (int p : {1, 6, 9, 15}) {
    std::vector<std::string> want;
    for (double v : values) want.push_back(reference(v, p));  // in the default mode
    for (int mode : {FE_UPWARD, FE_DOWNWARD, FE_TOWARDZERO}) {
      std::vector<std::string> got;
      ASSERT_EQ(std::fesetround(mode), 0);
      for (double v : values) got.push_back(fast(v, p));
      std::fesetround(FE_TONEAREST);
      long mismatches = 0;
      for (std::size_t i = 0; i < values.size(); ++i)
        if (got[i] != want[i] && ++mismatches <= 5)
          ADD_FAILURE() << "mode " << mode << ", p = " << p << ": " << got[i] << " vs " << want[i];
      EXPECT_EQ(mismatches, 0);
    }
  }
}

TEST(FormatGeneral, WritesWithinThirtyTwoChars) {
  std::mt19937_64 rng(3);
  long overruns = 0;
  for (int p = 1; p <= 17; ++p)
    for (double v : hard_and_random_values(rng, p, 9000)) {
      char buf[2 * kBufferSize];
      std::memset(buf, '#', sizeof buf);
      const char* end = pntfuse::runtime::format_general(v, p, buf);
      const bool untouched = std::string(buf + kBufferSize, kBufferSize) == std::string(kBufferSize, '#');
      if ((!untouched || end > buf + kBufferSize) && ++overruns <= 5) ADD_FAILURE() << "p = " << p << ": " << v;
    }
  EXPECT_EQ(overruns, 0);
}

}  // namespace
