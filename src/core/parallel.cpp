#include "plumb/core/parallel.hpp"

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "core/async.hpp"

namespace plumb {
namespace {

// Kept threads: one fewer than the processors (the caller is the other), at least one and at
// most kMaxKept: plumb's stages split their work in two, at most two such splits at a time.
// Each job handed over has claimed an idle thread, so none waits in the queue behind another.
constexpr unsigned kMaxKept = 3;

class Workers {
 public:
  explicit Workers(unsigned count) {
    for (unsigned i = 0; i < count; ++i) std::thread([this] { serve(); }).detach();
  }

  bool take(std::function<void()>& job) {
    std::lock_guard lock(mutex_);
    if (idle_ == 0) return false;
    --idle_;
    jobs_.push_back(std::move(job));
    wake_.notify_one();
    return true;
  }

 private:
  [[noreturn]] void serve() {
    std::unique_lock lock(mutex_);
    while (true) {
      ++idle_;
      wake_.wait(lock, [this] { return !jobs_.empty(); });
      std::function<void()> job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      job();  // a packaged task: what it throws goes to its future
      job = nullptr;
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  unsigned idle_ = 0;  // idle threads no job has claimed
};

// The process's kept threads, made on first use. A child of fork() has none of its parent's
// threads: it forgets their Workers (left allocated, never touched again: its mutex may be held
// by a thread the child does not have) and makes its own.
std::atomic<Workers*> g_workers{nullptr};
std::atomic_flag g_making = ATOMIC_FLAG_INIT;

void forget_workers_in_child() {
  g_workers.store(nullptr, std::memory_order_relaxed);
  g_making.clear(std::memory_order_relaxed);
}

Workers& workers() {
  if (Workers* w = g_workers.load(std::memory_order_acquire)) return *w;
  while (g_making.test_and_set(std::memory_order_acquire)) std::this_thread::yield();
  Workers* w = g_workers.load(std::memory_order_acquire);
  if (w == nullptr) {
    static const bool registered = [] {
      pthread_atfork(nullptr, nullptr, forget_workers_in_child);
      return true;
    }();
    (void)registered;
    const unsigned processors = std::thread::hardware_concurrency();
    w = new Workers(std::clamp(processors, 2u, kMaxKept + 1) - 1);
    g_workers.store(w, std::memory_order_release);
  }
  g_making.clear(std::memory_order_release);
  return *w;
}

}  // namespace

void start_worker_threads() { (void)workers(); }

bool detail::hand_to_worker(std::function<void()>& job) { return workers().take(job); }

}  // namespace plumb
