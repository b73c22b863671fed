// Unit: the chi-square band used for the NEES check.
#include <pntfuse/runtime/monte_carlo_mode.hpp>

#include <gtest/gtest.h>

namespace {

using pntfuse::runtime::chi_square_band95;

// Reference quantiles (e.g. scipy.stats.chi2.ppf) of χ²(k) at 0.025 and 0.975. The exact
// quantile matters most at 1–3 dof, where Wilson–Hilferty gave a lower bound of 0 at k = 1.
TEST(ChiSquareBand, MatchesTabulatedQuantiles) {
  struct Row {
    double k, lo, hi;
  };
  for (const Row& r : {Row{1, 0.000982069, 5.023886}, Row{2, 0.0506356, 7.377759}, Row{3, 0.2157953, 9.348404},
                       Row{10, 3.246973, 20.483177}, Row{15, 6.262138, 27.488393}, Row{100, 74.221927, 129.561197},
                       Row{1000, 914.257154, 1089.530913}, Row{6000, 5787.197242, 6216.591279}}) {
    const auto band = chi_square_band95(r.k);
    EXPECT_NEAR(band.first / r.lo, 1.0, 1e-6) << "k = " << r.k;
    EXPECT_NEAR(band.second / r.hi, 1.0, 1e-6) << "k = " << r.k;
  }
  // Fractional dof (a mean over epochs) lies between its neighbours.
  const auto half = chi_square_band95(2.5);
  EXPECT_GT(half.first, chi_square_band95(2).first);
  EXPECT_LT(half.second, chi_square_band95(3).second);
}

}  // namespace
