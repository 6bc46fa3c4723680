#include <gtest/gtest.h>

#include <boost/make_shared.hpp>
#include <boost/shared_ptr.hpp>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "uav_indoor_nav/common/zero_copy_ledger.h"

using uav_indoor_nav::ZeroCopyLedger;

namespace {

// Every thread waits until all have arrived (std::barrier is C++20).
class Barrier {
 public:
  explicit Barrier(int n) : n_(n) {}
  void arriveAndWait() {
    std::unique_lock<std::mutex> l(m_);
    const int gen = gen_;
    if (++arrived_ == n_) {
      arrived_ = 0;
      ++gen_;
      cv_.notify_all();
      return;
    }
    cv_.wait(l, [&] { return gen_ != gen; });
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  const int n_;
  int arrived_ = 0, gen_ = 0;
};

void noDelete(const int*) {}

}  // namespace

TEST(ZeroCopyLedger, SameObjectCountsCopyDoesNot) {
  auto& ledger = ZeroCopyLedger::instance();
  auto msg = boost::make_shared<std::vector<int>>(100, 7);
  ledger.notePublished("t", msg);
  ledger.noteReceived("t", "a", msg);
  const auto copy = boost::make_shared<std::vector<int>>(*msg);
  ledger.noteReceived("t", "b", copy);
  ledger.noteReceived("other", "a", msg);
  ledger.noteReceived("t", "null", boost::shared_ptr<const void>());
  const auto r = ledger.received();
  EXPECT_EQ(r.at({"t", "a"}).received, 1u);
  EXPECT_EQ(r.at({"t", "a"}).identical, 1u);
  EXPECT_EQ(r.at({"t", "b"}).identical, 0u);
  EXPECT_EQ(r.at({"other", "a"}).identical, 0u);
  EXPECT_EQ(r.at({"t", "null"}).received, 1u);
  EXPECT_EQ(r.at({"t", "null"}).identical, 0u);
  EXPECT_EQ(ledger.published("t"), 1u);
}

// The flaw of comparing raw addresses: a published message is freed and a copy is made at the
// same address (forced here with one buffer and no-op deleters, as an allocator may do it).
TEST(ZeroCopyLedger, CopyAtAReusedAddressIsNotTheSameObject) {
  auto& ledger = ZeroCopyLedger::instance();
  static int buffer = 42;
  boost::shared_ptr<const int> published(&buffer, &noDelete);
  ledger.notePublished("reused", published);
  published.reset();  // the publisher's message is gone
  boost::shared_ptr<const int> copy(&buffer, &noDelete);  // a different object, same address
  ASSERT_EQ(copy.get(), &buffer);
  ledger.noteReceived("reused", "r", copy);
  // Same control block but another object inside it (an aliasing pointer to a member): not it.
  auto whole = boost::make_shared<std::pair<int, int>>(1, 2);
  ledger.notePublished("aliased", whole);
  ledger.noteReceived("aliased", "r", boost::shared_ptr<const int>(whole, &whole->second));
  ledger.noteReceived("aliased", "r", whole);
  const auto r = ledger.received();
  EXPECT_EQ(r.at({"reused", "r"}).received, 1u);
  EXPECT_EQ(r.at({"reused", "r"}).identical, 0u);
  EXPECT_EQ(r.at({"aliased", "r"}).received, 2u);
  EXPECT_EQ(r.at({"aliased", "r"}).identical, 1u);
}

// Publishers, receivers and a reporter run at the same time (a barrier starts them together and
// holds them again half-way, so no thread finishes before every other has started).
TEST(ZeroCopyLedger, ThreadSafeAndBounded) {
  auto& ledger = ZeroCopyLedger::instance();
  constexpr int kThreads = 4, kOwn = 2000, kShared = 100;
  static_assert(kThreads * kShared < static_cast<int>(ZeroCopyLedger::kWindow), "shared topic fits the window");
  Barrier barrier(kThreads + 1);
  std::atomic<bool> done{false};
  std::atomic<long> reports{0};
  std::vector<std::thread> threads;
  for (int k = 0; k < kThreads; ++k) {
    threads.emplace_back([&, k] {
      const std::string own = "bounded" + std::to_string(k);
      std::vector<boost::shared_ptr<const int>> bufs;
      for (int i = 0; i < kOwn; ++i) bufs.push_back(boost::make_shared<int>(i));
      barrier.arriveAndWait();
      for (int i = 0; i < kShared; ++i) {  // published and received at once by every thread
        const auto m = boost::make_shared<int>(k * kShared + i);
        ledger.notePublished("shared", m);
        ledger.noteReceived("shared", "s", m);
        ledger.noteReceived("shared", "s", boost::make_shared<int>(*m));  // a copy
      }
      for (int i = 0; i < kOwn / 2; ++i) ledger.notePublished(own, bufs[i]);
      barrier.arriveAndWait();
      for (int i = kOwn / 2; i < kOwn; ++i) ledger.notePublished(own, bufs[i]);
      for (const auto& b : bufs) ledger.noteReceived(own, "s", b);
    });
  }
  threads.emplace_back([&] {
    barrier.arriveAndWait();
    barrier.arriveAndWait();
    // At least one pass (the workers may all be done before this thread is scheduled again):
    // by the second barrier every worker has published and received on "shared".
    do {
      for (const auto& kv : ledger.received()) reports += static_cast<long>(ledger.published(kv.first.first) > 0);
    } while (!done);
  });
  for (int k = 0; k < kThreads; ++k) threads[k].join();
  done = true;
  threads.back().join();
  const auto r = ledger.received();
  const auto s = r.at({"shared", "s"});
  EXPECT_EQ(s.received, 2u * kThreads * kShared);
  EXPECT_EQ(s.identical, 1u * kThreads * kShared);  // every original, no copy
  EXPECT_EQ(ledger.published("shared"), 1u * kThreads * kShared);
  for (int k = 0; k < kThreads; ++k) {
    const auto c = r.at({"bounded" + std::to_string(k), "s"});
    EXPECT_EQ(c.received, 1u * kOwn);
    EXPECT_EQ(c.identical, ZeroCopyLedger::kWindow);  // only the window is remembered
  }
  EXPECT_GT(reports.load(), 0);
}
