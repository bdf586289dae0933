#include "server/sim/thread_pool.h"

#include <algorithm>

namespace smoke::sim {
namespace {

std::pair<int64_t, int64_t> Chunk(int64_t n, int chunks, int c) {
  const int64_t begin = n * c / chunks;
  const int64_t end = n * (c + 1) / chunks;
  return {begin, end};
}

}  // namespace

ThreadPool::ThreadPool(int threads)
    : threads_(threads > 0 ? threads
                           : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) {
  for (int c = 1; c < threads_; ++c) workers_.emplace_back([this, c] { WorkerLoop(c); });
}

ThreadPool::~ThreadPool() {
  {
    absl::MutexLock lock(&mu_);
    stop_ = true;
  }
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::ParallelFor(int64_t n,
                             const std::function<void(int, int64_t, int64_t)>& body) {
  if (threads_ == 1 || n < 2) {
    if (n > 0) body(0, 0, n);
    return;
  }
  {
    absl::MutexLock lock(&mu_);
    n_ = n;
    body_ = &body;
    pending_ = threads_ - 1;
    ++generation_;
  }
  const auto [begin, end] = Chunk(n, threads_, 0);
  if (begin < end) body(0, begin, end);
  absl::MutexLock lock(&mu_);
  mu_.Await(absl::Condition(
      +[](int* pending) { return *pending == 0; }, &pending_));
  body_ = nullptr;
}

void ThreadPool::WorkerLoop(int chunk) {
  uint64_t seen = 0;
  while (true) {
    int64_t n;
    const std::function<void(int, int64_t, int64_t)>* body;
    {
      absl::MutexLock lock(&mu_);
      // Runs under mu_ (Await evaluates conditions with the lock held).
      auto ready = [this, &seen]() { return stop_ || generation_ != seen; };
      mu_.Await(absl::Condition(&ready));
      if (stop_) return;
      seen = generation_;
      n = n_;
      body = body_;
    }
    const auto [begin, end] = Chunk(n, threads_, chunk);
    if (begin < end) (*body)(chunk, begin, end);
    absl::MutexLock lock(&mu_);
    --pending_;
  }
}

}  // namespace smoke::sim
