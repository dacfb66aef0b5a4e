// The MPI mode's message encoding (sweep/wire.hpp): results survive a round trip bit for bit, and
// truncated or malformed messages are refused instead of read past their end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "sweep/wire.hpp"

using namespace pipeflow;

namespace {
db::RunResults sample_results() {
  db::RunResults r;
  r.scalars = {{"mass_flux_mean", 0.1 + 0.2}, {"neg_zero", -0.0}, {"nan", std::numeric_limits<double>::quiet_NaN()},
               {"tiny", std::numeric_limits<double>::denorm_min()}};
  r.series = {{"time", {0, 1e-3, 2e-3}}, {"mass_flux", {1.5, -2.25, 1e300}}};
  db::SpaceTimeMap m;
  m.name = "density_s0";
  m.rows = 2;
  m.cols = 3;
  m.t0 = 0.001;
  m.dt = 0.002;
  m.z0 = 0.5e-3;
  m.dz = 1e-3;
  m.data = {1.f, 2.f, 3.5f, -0.f, 1e-30f, 7.f};
  r.maps = {m};
  r.stop_reason = "converged";
  r.wall_seconds = 12.5;
  r.engine_version = "pipeflow 0.2.0";
  return r;
}
std::uint64_t bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, 8);
  return u;
}
}  // namespace

TEST(Wire, ResultsRoundTripBitForBit) {
  const db::RunResults a = sample_results();
  wire::Writer w;
  w.str("run-1").i64(-42).results(a).bytes({0, 255, 7});
  const wire::Bytes msg = w.take();
  wire::Reader rd(msg, "test");
  EXPECT_EQ(rd.str(), "run-1");
  EXPECT_EQ(rd.i64(), -42);
  const db::RunResults b = rd.results();
  EXPECT_EQ(rd.bytes(), (wire::Bytes{0, 255, 7}));
  EXPECT_TRUE(rd.at_end());
  ASSERT_EQ(a.scalars.size(), b.scalars.size());
  for (const auto& [k, v] : a.scalars) EXPECT_EQ(bits(v), bits(b.scalars.at(k))) << k;
  ASSERT_EQ(b.series.size(), 2u);
  EXPECT_EQ(b.series[1].name, "mass_flux");
  EXPECT_EQ(b.series[1].values, a.series[1].values);
  ASSERT_EQ(b.maps.size(), 1u);
  EXPECT_EQ(0, std::memcmp(a.maps[0].data.data(), b.maps[0].data.data(), 6 * sizeof(float)));
  EXPECT_EQ(b.maps[0].rows, 2);
  EXPECT_EQ(b.maps[0].dz, 1e-3);
  EXPECT_EQ(b.stop_reason, "converged");
  EXPECT_EQ(b.wall_seconds, 12.5);
  EXPECT_EQ(b.engine_version, "pipeflow 0.2.0");
}

TEST(Wire, TruncatedMessagesAreRefused) {
  wire::Writer w;
  w.results(sample_results());
  const wire::Bytes full = w.take();
  for (std::size_t n : {std::size_t{0}, std::size_t{7}, full.size() / 2, full.size() - 1}) {
    const wire::Bytes part(full.begin(), full.begin() + static_cast<long>(n));
    wire::Reader rd(part, "results");
    EXPECT_THROW(rd.results(), std::runtime_error) << n << " bytes";
  }
}

TEST(Wire, BadLengthsAndLeftoversAreRefused) {
  wire::Writer w;
  w.i64(1'000'000);  // a string "of a million bytes" with none following
  const wire::Bytes msg = w.take();
  wire::Reader rd(msg, "run");
  EXPECT_THROW(rd.str(), std::runtime_error);
  wire::Writer w2;
  w2.i64(-1);
  const wire::Bytes neg = w2.take();
  wire::Reader rd2(neg, "run");
  EXPECT_THROW(rd2.bytes(), std::runtime_error);
  wire::Writer w3;
  w3.str("a").i64(5);
  const wire::Bytes extra = w3.take();
  wire::Reader rd3(extra, "run");
  EXPECT_EQ(rd3.str(), "a");
  EXPECT_THROW(rd3.expect_end(), std::runtime_error);
}
