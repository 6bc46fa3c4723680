#include <gtest/gtest.h>

#include <memory>
#include <thread>
#include <vector>

#include "uav_indoor_nav/common/zero_copy_ledger.h"

using uav_indoor_nav::ZeroCopyLedger;

TEST(ZeroCopyLedger, SameBufferCountsCopyDoesNot) {
  auto& ledger = ZeroCopyLedger::instance();
  auto msg = std::make_shared<std::vector<int>>(100, 7);
  ledger.notePublished("t", msg.get());
  ledger.noteReceived("t", "a", msg.get());
  const auto copy = std::make_shared<std::vector<int>>(*msg);
  ledger.noteReceived("t", "b", copy.get());
  ledger.noteReceived("other", "a", msg.get());
  const auto r = ledger.received();
  EXPECT_EQ(r.at({"t", "a"}).received, 1u);
  EXPECT_EQ(r.at({"t", "a"}).identical, 1u);
  EXPECT_EQ(r.at({"t", "b"}).identical, 0u);
  EXPECT_EQ(r.at({"other", "a"}).identical, 0u);
  EXPECT_EQ(ledger.published("t"), 1u);
}

TEST(ZeroCopyLedger, ThreadSafeAndBounded) {
  auto& ledger = ZeroCopyLedger::instance();
  std::vector<std::unique_ptr<int>> bufs;
  for (int i = 0; i < 2000; ++i) bufs.emplace_back(new int(i));
  std::thread pub([&] {
    for (auto& b : bufs) ledger.notePublished("bounded", b.get());
  });
  pub.join();
  std::thread sub([&] {
    for (auto& b : bufs) ledger.noteReceived("bounded", "s", b.get());
  });
  sub.join();
  const auto c = ledger.received().at({"bounded", "s"});
  EXPECT_EQ(c.received, 2000u);
  EXPECT_EQ(c.identical, ZeroCopyLedger::kWindow);  // only the window is remembered
}
