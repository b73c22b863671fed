// format_general against std::to_chars(general, p) (which is printf's %.<p>g): byte-identical
// on random magnitudes, exact halfway cases, neighbours of powers of ten and special values.
#include <pntfuse/runtime/decimal.hpp>

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace {

std::string fast(double v, int p) {
  char buf[40];
  return std::string(buf, pntfuse::runtime::format_general(v, p, buf));
}
std::string reference(double v, int p) {
  char buf[40];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, p).ptr);
}

TEST(FormatGeneral, EqualsToCharsOnRandomAndHardValues) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> exponent(-40.0, 40.0), unit(-1.0, 1.0);
  long mismatches = 0;
  for (int p : {1, 2, 6, 9, 12, 15, 17}) {
    for (long k = 0; k < 200000; ++k) {
      double v = 0.0;
      switch (k % 5) {
        case 0: v = unit(rng) * std::pow(10.0, exponent(rng)); break;
        case 1: v = std::round(unit(rng) * 1e6) / 1e3; break;            // short decimals
        case 2: v = static_cast<double>(static_cast<long>(unit(rng) * 1e12)); break;
        case 3: v = std::nextafter(std::pow(10.0, static_cast<int>(exponent(rng))), k % 2 ? 0.0 : 1e300); break;
        default: v = (std::round(unit(rng) * 1e5) + 0.5) * std::pow(10.0, static_cast<int>(exponent(rng) / 4));  // ties
      }
      if (fast(v, p) != reference(v, p) && ++mismatches < 10)
        ADD_FAILURE() << "p = " << p << ": " << fast(v, p) << " vs " << reference(v, p);
    }
  }
  EXPECT_EQ(mismatches, 0);
  for (double v : {0.0, -0.0, 1.0, -1.0, 0.5, 1e-5, 1e-4, 9.9999999995e-5, 123456789.0, 999999999.5, 1e9, 1e15,
                   1e22, 1e23, 1e300, 4.9e-324, std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::quiet_NaN()})
    for (int p : {1, 9, 15, 17}) EXPECT_EQ(fast(v, p), reference(v, p)) << v << " p = " << p;
  EXPECT_EQ(fast(0.000299988322, 9), "0.000299988322");
  EXPECT_EQ(fast(-1.45e-08, 9), "-1.45e-08");
}

}  // namespace
