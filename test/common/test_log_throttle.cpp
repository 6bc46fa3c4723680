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
