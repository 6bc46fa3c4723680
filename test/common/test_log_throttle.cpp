#include "uav_indoor_nav/common/log_throttle.h"

#include <gtest/gtest.h>

using uav_indoor_nav::LogThrottle;

TEST(LogThrottle, OnePerKeyPerPeriodAndCountsTheRest) {
  double t = 0.0;  // a clock that stands still, as sim time does before the first /clock
  LogThrottle th(2.0, [&] { return t; });
  std::size_t n = 99;
  EXPECT_TRUE(th.allow("imu/data:stamp not increasing", &n));  // the first one always shows
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(th.allow("baro/pressure:non-finite"));           // another key: its own throttle
  EXPECT_FALSE(th.allow("imu/data:stamp not increasing"));
  EXPECT_FALSE(th.allow("imu/data:stamp not increasing"));
  t = 1.9;
  EXPECT_FALSE(th.allow("imu/data:stamp not increasing"));
  EXPECT_FALSE(th.allow("baro/pressure:non-finite"));
  t = 2.0;
  EXPECT_TRUE(th.allow("imu/data:stamp not increasing", &n));
  EXPECT_EQ(n, 3u);  // the three held back
}

TEST(LogThrottle, NonPositivePeriodLetsEverythingThrough) {
  LogThrottle th(0.0, [] { return 5.0; });
  EXPECT_TRUE(th.allow("a"));
  EXPECT_TRUE(th.allow("a"));
}

TEST(LogThrottle, AKeyMayHaveAPeriodOfItsOwn) {
  double t = 0.0;
  LogThrottle th(2.0, [&] { return t; });
  EXPECT_TRUE(th.allow("tf mounting", 10.0));
  EXPECT_TRUE(th.allow("order"));
  t = 5.0;
  EXPECT_FALSE(th.allow("tf mounting", 10.0));  // 5 s < its 10 s
  EXPECT_TRUE(th.allow("order"));               // 5 s >= the default 2 s
  t = 10.0;
  std::size_t n = 0;
  EXPECT_TRUE(th.allow("tf mounting", 10.0, &n));
  EXPECT_EQ(n, 1u);
}

TEST(LogThrottle, KindDropsTheNumbers) {
  EXPECT_EQ(LogThrottle::kind("3 of 40 points tracked (min 12)"), LogThrottle::kind("15 of 400 points tracked (min 12)"));
  EXPECT_NE(LogThrottle::kind("too few points"), LogThrottle::kind("homography degenerate"));
  EXPECT_EQ(LogThrottle::kind(std::string(200, 'a')).size(), 80u);
}
