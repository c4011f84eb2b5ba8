#include <synergy/search/random.hpp>

#include <cmath>
#include <set>

#include <gtest/gtest.h>

namespace synergy::search {
namespace {

TEST(Random, Splitmix64MatchesTheReferenceImplementation) {
  // First outputs of Vigna's splitmix64.c seeded with 0 (state += γ before mixing).
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
  Rng rng(0);
  EXPECT_EQ(rng.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(rng.next(), 0x6E789E6AA1B965F4ull);
}

TEST(Random, StreamsDifferPerIndexAndRepeatPerKey) {
  std::set<std::uint64_t> keys;
  for (std::uint64_t c = 0; c < 4; ++c)
    for (std::uint64_t m = 0; m < 8; ++m)
      for (std::uint64_t g = 0; g < 8; ++g) keys.insert(stream_key(7, c, m, g));
  EXPECT_EQ(keys.size(), 4u * 8u * 8u);
  EXPECT_NE(stream_key(1, 0, 1, 0), stream_key(1, 1, 0, 0));
  Rng a(stream_key(3, 1, 2, 5)), b(stream_key(3, 1, 2, 5));
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.normal(), b.normal());
}

TEST(Random, UniformAndNormalHaveTheRightMoments) {
  Rng rng(stream_key(11, 0, 0, 0));
  const int n = 200000;
  double su = 0, su2 = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    su2 += u * u;
    const double z = rng.normal();
    ASSERT_TRUE(std::isfinite(z));
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(su2 / n - 0.25, 1.0 / 12.0, 0.003);
  EXPECT_NEAR(sn / n, 0.0, 0.01);
  EXPECT_NEAR(sn2 / n, 1.0, 0.015);
  const double lo = -2.0, hi = 3.0;
  for (int i = 0; i < 1000; ++i) {
    const double x = rng.uniform(lo, hi);
    ASSERT_GE(x, lo);
    ASSERT_LT(x, hi);
  }
}

}  // namespace
}  // namespace synergy::search
