// ThreadPool: a fixed set of worker threads for data-parallel loops over particles.
//
// ParallelFor splits [0, n) into one contiguous chunk per thread (the caller's thread takes the
// first), so a given thread count always yields the same chunks; loop bodies that write only
// their own elements therefore give results independent of scheduling. Calls block until every
// chunk is done. One ParallelFor at a time (not re-entrant); the pool itself is not shared
// across threads.
#ifndef SMOKE_SERVER_SIM_THREAD_POOL_H_
#define SMOKE_SERVER_SIM_THREAD_POOL_H_

#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"

namespace smoke::sim {

class ThreadPool {
 public:
  // `threads` >= 1 workers in all, the caller included; 0 picks hardware concurrency.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return threads_; }

  // Runs body(chunk, begin, end) over `threads()` chunks of [0, n) (empty chunks are skipped).
  void ParallelFor(int64_t n, const std::function<void(int chunk, int64_t begin, int64_t end)>& body);

 private:
  void WorkerLoop(int chunk);

  const int threads_;
  std::vector<std::thread> workers_;
  absl::Mutex mu_;
  uint64_t generation_ ABSL_GUARDED_BY(mu_) = 0;
  int pending_ ABSL_GUARDED_BY(mu_) = 0;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  int64_t n_ ABSL_GUARDED_BY(mu_) = 0;
  const std::function<void(int, int64_t, int64_t)>* body_ ABSL_GUARDED_BY(mu_) = nullptr;
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_THREAD_POOL_H_
