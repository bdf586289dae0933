// ThreadSanitizer annotations for an Abseil that was not built with ThreadSanitizer.
//
// Debian's libabsl_synchronization is compiled without -fsanitize=thread, so TSan cannot see
// absl::Mutex (nor gRPC's gpr_mu and grpc_core::Mutex, which are absl::Mutex): every access
// guarded by one on two threads looks like a data race. This file, linked into every target of
// a SMOKE_SANITIZE=thread build as the shared library smoke_tsan_absl_annotations (root
// CMakeLists.txt), defines the out-of-line absl::Mutex, absl::CondVar, absl::Notification and
// absl::BlockingCounter functions that lock, unlock, wait or publish. The dynamic linker binds
// every call to them to these definitions, from our code, from libgpr / libgrpc / libgrpc++, and
// from inside libabsl (Notification, BlockingCounter and Barrier call Mutex::Lock through the
// PLT). Each one tells TSan what it does (<sanitizer/tsan_interface.h>, the same annotations an
// instrumented Abseil makes in mutex.cc) and forwards to the real function of
// libabsl_synchronization, found with dlsym(RTLD_NEXT).
//
// Contract:
//   - Only for TSan builds. The behaviour of every function is the real one; only TSan's view
//     changes: lock, unlock and the release-and-reacquire inside CondVar::Wait and Mutex::Await
//     become happens-before edges, lock orders feed TSan's deadlock detector, and Notify() ->
//     WaitForNotification*() (whose fast path takes no lock) and BlockingCounter publish too.
//   - Memory accesses inside the real calls are ignored by TSan (they sit between the pre and
//     post annotations), like an instrumented Abseil does: so are absl::Condition functions,
//     which Abseil may evaluate on another thread while it holds the mutex for the waiter.
//   - Not seen: absl::base_internal::SpinLock, absl::call_once, absl::Status's and absl::Cord's
//     refcounts, and any lock-free handoff inside an uninstrumented library (gRPC's completion
//     queues, combiners, closures and refcounts; tests/sanitizers/README.md).
//   - Fails loudly: when the library is loaded it checks, for each function, that the real one
//     exists and that the process binds the name to this library (loaded before
//     libabsl_synchronization); otherwise it prints why and aborts.
//   - Thread-safe: a real function is resolved on first use (a call may come from another
//     library's static initialiser, before this one's) with relaxed atomics; resolving twice is
//     harmless.

#include <dlfcn.h>
#include <sanitizer/tsan_interface.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/base/options.h"
#include "absl/synchronization/blocking_counter.h"
#include "absl/synchronization/mutex.h"
#include "absl/synchronization/notification.h"
#include "absl/time/time.h"

// The mangled names below are built from the inline namespace (Debian: absl::debian3).
static_assert(ABSL_OPTION_USE_INLINE_NAMESPACE == 1,
              "tsan_absl_annotations.cc expects Abseil's symbols in an inline namespace");
// Await and CondVar::Wait read the writer bit of the mutex word (below).
static_assert(sizeof(absl::Mutex) == sizeof(std::intptr_t));

namespace {

#define SMOKE_TSAN_STRINGIFY_INNER(x) #x
#define SMOKE_TSAN_STRINGIFY(x) SMOKE_TSAN_STRINGIFY_INNER(x)
constexpr const char kAbslInlineNamespace[] =
    SMOKE_TSAN_STRINGIFY(ABSL_OPTION_INLINE_NAMESPACE_NAME);

// The Itanium mangled name of absl::<ns>::<suffix>; `is_const` for a const member function.
// `suffix` starts at the class, e.g. "5Mutex4LockEv".
std::string MangledName(const char* suffix, bool is_const) {
  const std::string ns = kAbslInlineNamespace;
  return std::string(is_const ? "_ZNK" : "_ZN") + "4absl" + std::to_string(ns.size()) + ns + suffix;
}

[[noreturn]] void Die(const std::string& name, const char* why) {
  std::fprintf(stderr, "tsan_absl_annotations: %s: %s\n", name.c_str(), why);
  std::abort();
}

void* Resolve(const char* suffix, bool is_const) {
  const std::string name = MangledName(suffix, is_const);
  void* real = dlsym(RTLD_NEXT, name.c_str());
  if (real == nullptr) {
    Die(name, "not found after this library: link smoke_tsan_absl_annotations before Abseil "
              "(root CMakeLists.txt), against Abseil 20220623");
  }
  // The process must bind the name to this library, or the calls TSan should see bypass it.
  Dl_info bound;
  Dl_info self;
  void* bound_address = dlsym(RTLD_DEFAULT, name.c_str());
  if (bound_address == nullptr || dladdr(bound_address, &bound) == 0 ||
      dladdr(reinterpret_cast<void*>(&Resolve), &self) == 0 || bound.dli_fbase != self.dli_fbase) {
    Die(name, "the process binds this function elsewhere: link smoke_tsan_absl_annotations "
              "before Abseil (root CMakeLists.txt)");
  }
  return real;
}

// The real function `Fn` of libabsl_synchronization, resolved on first use.
template <typename Fn>
class Real {
 public:
  constexpr Real(const char* suffix, bool is_const = false)
      : suffix_(suffix), is_const_(is_const) {}

  Fn get() {
    void* fn = fn_.load(std::memory_order_relaxed);
    if (fn == nullptr) {
      fn = Resolve(suffix_, is_const_);
      fn_.store(fn, std::memory_order_relaxed);
    }
    return reinterpret_cast<Fn>(fn);
  }

 private:
  const char* suffix_;
  bool is_const_;
  std::atomic<void*> fn_{nullptr};
};

using absl::Condition;
using absl::Duration;
using absl::Mutex;
using absl::Time;

constexpr unsigned kExclusive = 0;
constexpr unsigned kShared = __tsan_mutex_read_lock;

// A blocking acquisition of `mu` in the scope (it must succeed: Lock, LockWhen*).
class LockAnnotation {
 public:
  LockAnnotation(Mutex* mu, unsigned flags) : mu_(mu), flags_(flags) {
    __tsan_mutex_pre_lock(mu_, flags_);
  }
  ~LockAnnotation() { __tsan_mutex_post_lock(mu_, flags_, 0); }
  LockAnnotation(const LockAnnotation&) = delete;
  LockAnnotation& operator=(const LockAnnotation&) = delete;

 private:
  Mutex* mu_;
  unsigned flags_;
};

// A release of `mu` in the scope.
class UnlockAnnotation {
 public:
  UnlockAnnotation(Mutex* mu, unsigned flags) : mu_(mu), flags_(flags) {
    __tsan_mutex_pre_unlock(mu_, flags_);
  }
  ~UnlockAnnotation() { __tsan_mutex_post_unlock(mu_, flags_); }
  UnlockAnnotation(const UnlockAnnotation&) = delete;
  UnlockAnnotation& operator=(const UnlockAnnotation&) = delete;

 private:
  Mutex* mu_;
  unsigned flags_;
};

// A release and re-acquisition of `mu`, held by the caller in either mode, in the scope
// (Await*, CondVar::Wait*): they return with it held again, whatever they return.
class RelockAnnotation {
 public:
  explicit RelockAnnotation(Mutex* mu) : mu_(mu), flags_(HeldMode(mu)) {
    __tsan_mutex_pre_unlock(mu_, flags_);
  }
  ~RelockAnnotation() {
    __tsan_mutex_post_unlock(mu_, flags_);
    __tsan_mutex_pre_lock(mu_, flags_);
    __tsan_mutex_post_lock(mu_, flags_, 0);
  }
  RelockAnnotation(const RelockAnnotation&) = delete;
  RelockAnnotation& operator=(const RelockAnnotation&) = delete;

 private:
  // The mutex word's writer bit (kMuWriter in Abseil 20220623's mutex.cc, also what
  // Mutex::AssertHeld tests): set while the caller holds it exclusively.
  static unsigned HeldMode(const Mutex* mu) {
    constexpr std::intptr_t kMuWriter = 0x0008;
    const auto* word = reinterpret_cast<const std::atomic<std::intptr_t>*>(mu);
    return (word->load(std::memory_order_relaxed) & kMuWriter) != 0 ? kExclusive : kShared;
  }

  Mutex* mu_;
  unsigned flags_;
};

// The *WithTimeout functions are their *WithDeadline twins with this deadline, as in Abseil
// (whose own *WithTimeout call the *WithDeadline ones through the PLT: forwarding to the real
// *WithTimeout would annotate twice).
Time DeadlineAfter(Duration timeout) { return absl::Now() + timeout; }

// A try-acquisition: returns what the real call returned.
bool AnnotatedTryLock(Mutex* mu, unsigned flags, bool (*real)(Mutex*)) {
  __tsan_mutex_pre_lock(mu, flags | __tsan_mutex_try_lock);
  const bool locked = real(mu);
  const unsigned failed = locked ? 0 : __tsan_mutex_try_lock_failed;
  __tsan_mutex_post_lock(mu, flags | __tsan_mutex_try_lock | failed, 0);
  return locked;
}

Real<void (*)(Mutex*)> real_destroy("5MutexD1Ev");
Real<void (*)(Mutex*)> real_lock("5Mutex4LockEv");
Real<void (*)(Mutex*)> real_reader_lock("5Mutex10ReaderLockEv");
Real<void (*)(Mutex*)> real_unlock("5Mutex6UnlockEv");
Real<void (*)(Mutex*)> real_reader_unlock("5Mutex12ReaderUnlockEv");
Real<bool (*)(Mutex*)> real_try_lock("5Mutex7TryLockEv");
Real<bool (*)(Mutex*)> real_reader_try_lock("5Mutex13ReaderTryLockEv");
Real<void (*)(Mutex*, const Condition&)> real_await("5Mutex5AwaitERKNS0_9ConditionE");
Real<bool (*)(Mutex*, const Condition&, Time)> real_await_with_deadline(
    "5Mutex17AwaitWithDeadlineERKNS0_9ConditionENS0_4TimeE");
Real<void (*)(Mutex*, const Condition&)> real_lock_when("5Mutex8LockWhenERKNS0_9ConditionE");
Real<void (*)(Mutex*, const Condition&)> real_reader_lock_when(
    "5Mutex14ReaderLockWhenERKNS0_9ConditionE");
Real<bool (*)(Mutex*, const Condition&, Time)> real_lock_when_with_deadline(
    "5Mutex20LockWhenWithDeadlineERKNS0_9ConditionENS0_4TimeE");
Real<bool (*)(Mutex*, const Condition&, Time)> real_reader_lock_when_with_deadline(
    "5Mutex26ReaderLockWhenWithDeadlineERKNS0_9ConditionENS0_4TimeE");

Real<void (*)(absl::CondVar*, Mutex*)> real_wait("7CondVar4WaitEPNS0_5MutexE");
Real<bool (*)(absl::CondVar*, Mutex*, Time)> real_wait_with_deadline(
    "7CondVar16WaitWithDeadlineEPNS0_5MutexENS0_4TimeE");

Real<void (*)(absl::Notification*)> real_notify("12Notification6NotifyEv");
Real<void (*)(const absl::Notification*)> real_wait_for_notification(
    "12Notification19WaitForNotificationEv", /*is_const=*/true);
Real<bool (*)(const absl::Notification*, Duration)> real_wait_for_notification_with_timeout(
    "12Notification30WaitForNotificationWithTimeoutENS0_8DurationE", /*is_const=*/true);
Real<bool (*)(const absl::Notification*, Time)> real_wait_for_notification_with_deadline(
    "12Notification31WaitForNotificationWithDeadlineENS0_4TimeE", /*is_const=*/true);

Real<bool (*)(absl::BlockingCounter*)> real_decrement_count("15BlockingCounter14DecrementCountEv");
Real<void (*)(absl::BlockingCounter*)> real_blocking_counter_wait("15BlockingCounter4WaitEv");

// The address through which a Notification or BlockingCounter publishes to TSan: the atomic
// right after its mutex (notified_yet_, count_), not the mutex's own address, which the lock
// annotations use. For a Notification it is the atomic that the inline HasBeenNotified() loads
// with acquire, an instrumented load that TSan then pairs with Notify()'s release.
static_assert(sizeof(absl::Notification) == 2 * sizeof(Mutex),
              "absl::Notification: expected {Mutex mutex_; std::atomic<bool> notified_yet_;}");
void* Published(const void* object) {
  return const_cast<char*>(static_cast<const char*>(object)) + sizeof(Mutex);
}

// Resolves (and so checks) them all when the library is loaded, whether or not the program
// ever locks: a binary linked in the wrong order stops here instead of reporting false races.
[[maybe_unused]] const bool kResolvedAtLoad = [] {
  real_destroy.get(), real_lock.get(), real_reader_lock.get(), real_unlock.get();
  real_reader_unlock.get(), real_try_lock.get(), real_reader_try_lock.get(), real_await.get();
  real_await_with_deadline.get(), real_lock_when.get(), real_reader_lock_when.get();
  real_lock_when_with_deadline.get(), real_reader_lock_when_with_deadline.get(), real_wait.get();
  real_wait_with_deadline.get(), real_notify.get(), real_wait_for_notification.get();
  real_wait_for_notification_with_timeout.get(), real_wait_for_notification_with_deadline.get();
  real_decrement_count.get(), real_blocking_counter_wait.get();
  return true;
}();

}  // namespace

namespace absl {
ABSL_NAMESPACE_BEGIN

Mutex::~Mutex() {
  real_destroy.get()(this);
  __tsan_mutex_destroy(this, __tsan_mutex_not_static);
}

void Mutex::Lock() {
  LockAnnotation annotation(this, kExclusive);
  real_lock.get()(this);
}

void Mutex::ReaderLock() {
  LockAnnotation annotation(this, kShared);
  real_reader_lock.get()(this);
}

void Mutex::Unlock() {
  UnlockAnnotation annotation(this, kExclusive);
  real_unlock.get()(this);
}

void Mutex::ReaderUnlock() {
  UnlockAnnotation annotation(this, kShared);
  real_reader_unlock.get()(this);
}

bool Mutex::TryLock() { return AnnotatedTryLock(this, kExclusive, real_try_lock.get()); }

bool Mutex::ReaderTryLock() { return AnnotatedTryLock(this, kShared, real_reader_try_lock.get()); }

void Mutex::Await(const Condition& cond) {
  RelockAnnotation annotation(this);
  real_await.get()(this, cond);
}

bool Mutex::AwaitWithTimeout(const Condition& cond, Duration timeout) {
  return AwaitWithDeadline(cond, DeadlineAfter(timeout));
}

bool Mutex::AwaitWithDeadline(const Condition& cond, Time deadline) {
  RelockAnnotation annotation(this);
  return real_await_with_deadline.get()(this, cond, deadline);
}

void Mutex::LockWhen(const Condition& cond) {
  LockAnnotation annotation(this, kExclusive);
  real_lock_when.get()(this, cond);
}

void Mutex::ReaderLockWhen(const Condition& cond) {
  LockAnnotation annotation(this, kShared);
  real_reader_lock_when.get()(this, cond);
}

bool Mutex::LockWhenWithTimeout(const Condition& cond, Duration timeout) {
  return LockWhenWithDeadline(cond, DeadlineAfter(timeout));
}

bool Mutex::ReaderLockWhenWithTimeout(const Condition& cond, Duration timeout) {
  return ReaderLockWhenWithDeadline(cond, DeadlineAfter(timeout));
}

bool Mutex::LockWhenWithDeadline(const Condition& cond, Time deadline) {
  LockAnnotation annotation(this, kExclusive);
  return real_lock_when_with_deadline.get()(this, cond, deadline);
}

bool Mutex::ReaderLockWhenWithDeadline(const Condition& cond, Time deadline) {
  LockAnnotation annotation(this, kShared);
  return real_reader_lock_when_with_deadline.get()(this, cond, deadline);
}

void CondVar::Wait(Mutex* mu) {
  RelockAnnotation annotation(mu);
  real_wait.get()(this, mu);
}

bool CondVar::WaitWithTimeout(Mutex* mu, Duration timeout) {
  return WaitWithDeadline(mu, DeadlineAfter(timeout));
}

bool CondVar::WaitWithDeadline(Mutex* mu, Time deadline) {
  RelockAnnotation annotation(mu);
  return real_wait_with_deadline.get()(this, mu, deadline);
}

// Notification::WaitForNotification*() and HasBeenNotified() return at once, without the mutex,
// once notified_yet_ is set: publish through that atomic as well.
void Notification::Notify() {
  __tsan_release(Published(this));
  real_notify.get()(this);
}

void Notification::WaitForNotification() const {
  real_wait_for_notification.get()(this);
  __tsan_acquire(Published(this));
}

bool Notification::WaitForNotificationWithTimeout(Duration timeout) const {
  const bool notified = real_wait_for_notification_with_timeout.get()(this, timeout);
  if (notified) __tsan_acquire(Published(this));
  return notified;
}

bool Notification::WaitForNotificationWithDeadline(Time deadline) const {
  const bool notified = real_wait_for_notification_with_deadline.get()(this, deadline);
  if (notified) __tsan_acquire(Published(this));
  return notified;
}

// Only the last DecrementCount() takes the mutex; the others publish through an atomic.
bool BlockingCounter::DecrementCount() {
  __tsan_release(Published(this));
  const bool last = real_decrement_count.get()(this);
  if (last) __tsan_acquire(Published(this));
  return last;
}

void BlockingCounter::Wait() {
  real_blocking_counter_wait.get()(this);
  __tsan_acquire(Published(this));
}

ABSL_NAMESPACE_END
}  // namespace absl
