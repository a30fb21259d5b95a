#include "plumb/core/parallel.hpp"

#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <system_error>
#include <thread>

#include "core/async.hpp"

namespace plumb {
namespace {

// Kept threads: one fewer than the processors (the caller is the other), at least one and at
// most kMaxKept. Today's stages split their work in two, and at most two such halves run
// beside their callers at once (the white noise beside the sweep's or the cross-validation's);
// a job that finds no idle thread gets a new one, as before.
constexpr unsigned kMaxKept = 3;

// Each job handed over has claimed an idle thread, so none waits in the queue behind another.
class Workers {
 public:
  // Starts up to `count` threads; fewer when the system refuses one (they take no jobs then,
  // and every job gets a thread of its own, as with std::async).
  explicit Workers(unsigned count) {
    for (unsigned i = 0; i < count; ++i) {
      try {
        std::thread([this] { serve(); }).detach();
      } catch (const std::system_error&) {
        break;
      }
    }
  }

  bool take(detail::Job& job) {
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
    ++idle_;
    while (true) {
      wake_.wait(lock, [this] { return !jobs_.empty(); });
      detail::Job job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      job.work();  // keeps what the task returns or throws, and lets go of the task
      job.work = nullptr;
      lock.lock();
      ++idle_;  // idle before the result is out: the caller's next job finds this thread
      lock.unlock();
      job.publish();
      job = {};
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<detail::Job> jobs_;
  unsigned idle_ = 0;  // idle threads no job has claimed
};

// The process's kept threads, made on first use. A child of fork() has none of its parent's
// threads: it forgets their Workers (left allocated, never touched again: its mutex may be held
// by a thread the child does not have) and makes its own. The handler is registered when the
// library is loaded, so no fork can come between making the threads and registering it.
std::atomic<Workers*> g_workers{nullptr};
std::atomic_flag g_making = ATOMIC_FLAG_INIT;

void forget_workers_in_child() {
  g_workers.store(nullptr, std::memory_order_relaxed);
  g_making.clear(std::memory_order_relaxed);
}

[[maybe_unused]] const int g_fork_handler =
    pthread_atfork(nullptr, nullptr, forget_workers_in_child);

Workers& workers() {
  if (Workers* w = g_workers.load(std::memory_order_acquire)) return *w;
  while (g_making.test_and_set(std::memory_order_acquire)) std::this_thread::yield();
  struct Done {  // lets the next caller in however this one leaves
    ~Done() { g_making.clear(std::memory_order_release); }
  } done;
  Workers* w = g_workers.load(std::memory_order_acquire);
  if (w == nullptr) {
    const unsigned processors = std::thread::hardware_concurrency();
    w = new Workers(std::clamp(processors, 2u, kMaxKept + 1) - 1);
    g_workers.store(w, std::memory_order_release);
  }
  return *w;
}

}  // namespace

void start_worker_threads() { (void)workers(); }

bool detail::hand_to_worker(Job& job) { return workers().take(job); }

}  // namespace plumb
