// The report's rules for a run's flux: its relative error and whether it had settled.
#include "analysis/convergence.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pipeflow::analysis {
namespace {

TEST(Convergence, RelativeErrorIsTheStandardErrorOverTheMagnitudeOfTheMean) {
  EXPECT_DOUBLE_EQ(relative_error(2.0, 0.1), 0.05);
  EXPECT_DOUBLE_EQ(relative_error(-2.0, 0.1), 0.05);  // a flux against the axis: |mean|
  EXPECT_TRUE(std::isnan(relative_error(0.0, 0.1)));
  EXPECT_TRUE(std::isnan(relative_error(NAN, 0.1)));
  EXPECT_TRUE(std::isnan(relative_error(2.0, NAN)));
  EXPECT_TRUE(std::isnan(relative_error(INFINITY, 0.1)));
}

TEST(Convergence, AFluxIsUnsettledInFreeFallOrBeyondTheTrendLimit) {
  EXPECT_FALSE(flux_unsettled(Regime::Steady, 0.0));
  EXPECT_FALSE(flux_unsettled(Regime::Steady, kFluxTrendLimit));  // the limit itself is settled
  EXPECT_TRUE(flux_unsettled(Regime::Steady, std::nextafter(kFluxTrendLimit, 1.0)));
  EXPECT_TRUE(flux_unsettled(Regime::DensityWaves, -0.2));  // a falling flux as well as a rising one
  EXPECT_TRUE(flux_unsettled(Regime::FreeFall, 0.0));       // still accelerating, whatever the trend
  EXPECT_FALSE(flux_unsettled(std::nullopt, NAN));          // no regime, no trend: no evidence
  EXPECT_FALSE(flux_unsettled(Regime::Jammed, NAN));
}

}  // namespace
}  // namespace pipeflow::analysis
