// tsan_absl_annotations.cc under TSan (ctest label `tsan`, built only when SMOKE_SANITIZE has
// thread). Each test hands data from one thread to another through one absl primitive; without
// the annotations TSan cannot see the primitive and reports a race (halt_on_error=1 fails the
// test). The last test checks that a race without any synchronisation is still reported.
#include <atomic>
#include <thread>

#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"
#include "gtest/gtest.h"

namespace {

TEST(TsanAbslAnnotationsTest, MutexLockGuardsACounterOnTwoThreads) {
  absl::Mutex mu;
  int counter = 0;
  auto work = [&] {
    for (int i = 0; i < 10000; ++i) {
      absl::MutexLock lock(&mu);
      ++counter;
    }
  };
  std::thread a(work);
  std::thread b(work);
  a.join();
  b.join();
  EXPECT_EQ(counter, 20000);
}

TEST(TsanAbslAnnotationsTest, ReaderLockAndTryLockSeeTheWritersData) {
  absl::Mutex mu;
  int value = 0;
  std::thread writer([&] {
    absl::WriterMutexLock lock(&mu);
    value = 7;
  });
  writer.join();
  int read = 0;
  std::thread reader([&] {
    absl::ReaderMutexLock lock(&mu);
    read = value;
  });
  reader.join();
  std::thread try_locker([&] {
    while (!mu.TryLock()) {
    }
    value = 8;
    mu.Unlock();
  });
  try_locker.join();
  EXPECT_EQ(read, 7);
  EXPECT_EQ(value, 8);
}

TEST(TsanAbslAnnotationsTest, AwaitAndLockWhenHandOff) {
  absl::Mutex mu;
  bool ready = false;
  int payload = 0;
  std::thread producer([&] {
    absl::SleepFor(absl::Milliseconds(20));
    absl::MutexLock lock(&mu);
    payload = 42;
    ready = true;
  });
  {
    absl::MutexLock lock(&mu);
    mu.Await(absl::Condition(&ready));
    EXPECT_EQ(payload, 42);
    payload = 43;
    ready = false;
  }
  producer.join();
  std::thread second([&] {
    absl::MutexLock lock(&mu);
    payload = 44;
    ready = true;
  });
  ASSERT_TRUE(mu.LockWhenWithTimeout(absl::Condition(&ready), absl::Seconds(30)));
  EXPECT_EQ(payload, 44);
  mu.Unlock();
  second.join();
  absl::MutexLock lock(&mu);
  EXPECT_TRUE(mu.AwaitWithTimeout(absl::Condition(&ready), absl::Seconds(1)));
}

TEST(TsanAbslAnnotationsTest, CondVarWaitHandsOff) {
  absl::Mutex mu;
  absl::CondVar cv;
  bool ready = false;
  int payload = 0;
  std::thread producer([&] {
    absl::SleepFor(absl::Milliseconds(20));
    absl::MutexLock lock(&mu);
    payload = 42;
    ready = true;
    cv.Signal();
  });
  absl::MutexLock lock(&mu);
  while (!ready) cv.WaitWithTimeout(&mu, absl::Seconds(30));
  EXPECT_EQ(payload, 42);
  payload = 0;
  producer.join();
}

TEST(TsanAbslAnnotationsTest, NotificationPublishesThroughItsFastPaths) {
  int payload = 0;
  absl::Notification done;
  std::thread producer([&] {
    payload = 42;
    done.Notify();
  });
  producer.join();  // notified before anyone waits: WaitForNotification takes no lock
  done.WaitForNotification();
  EXPECT_EQ(payload, 42);

  int second_payload = 0;
  absl::Notification second;
  std::thread spinner([&] {
    while (!second.HasBeenNotified()) {
    }
    second_payload += 1;  // the inline acquire load of HasBeenNotified() pairs with Notify()
  });
  second_payload = 41;
  second.Notify();
  spinner.join();
  EXPECT_EQ(second_payload, 42);
}

TEST(TsanAbslAnnotationsDeathTest, ARaceWithoutSynchronisationIsStillReported) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        int shared = 0;
        std::atomic<bool> written{false};  // relaxed: no happens-before for TSan
        std::thread writer([&] {
          shared = 1;
          written.store(true, std::memory_order_relaxed);
        });
        while (!written.load(std::memory_order_relaxed)) {
        }
        shared = 2;
        writer.join();
      },
      "ThreadSanitizer: data race");
}

}  // namespace
