#pragma once
// run_async: std::async(std::launch::async, f) on plumb's kept threads (plumb/core/parallel.hpp).

#include <functional>
#include <future>
#include <memory>
#include <thread>
#include <type_traits>
#include <utility>

namespace plumb::detail {

/// Hands `job` to a kept thread that is idle and returns true, or returns false when none is
/// (the caller then starts a thread of its own, so a job never waits behind another).
bool hand_to_worker(std::function<void()>& job);

/// The result of run_async: a std::future that, like std::async's, waits for its task when it
/// is destroyed unfinished (a task may refer to its caller's locals, and the caller may be
/// leaving by an exception).
template <class R>
class AsyncResult {
 public:
  AsyncResult() = default;
  explicit AsyncResult(std::future<R> f) : future_(std::move(f)) {}
  AsyncResult(AsyncResult&&) noexcept = default;
  AsyncResult& operator=(AsyncResult&& other) noexcept {
    if (this != &other) {
      wait();
      future_ = std::move(other.future_);
    }
    return *this;
  }
  ~AsyncResult() { wait(); }

  [[nodiscard]] bool valid() const { return future_.valid(); }
  /// The task's value, or its exception rethrown; valid() is false after.
  R get() { return future_.get(); }
  void wait() const {
    if (future_.valid()) future_.wait();
  }

 private:
  std::future<R> future_;
};

/// Runs `f()` on another thread, as std::async(std::launch::async, f) does: on a kept thread when
/// one is idle, else on a new one.
template <class F>
AsyncResult<std::invoke_result_t<std::decay_t<F>>> run_async(F&& f) {
  using R = std::invoke_result_t<std::decay_t<F>>;
  auto task = std::make_shared<std::packaged_task<R()>>(std::forward<F>(f));
  AsyncResult<R> out(task->get_future());
  std::function<void()> job = [task] { (*task)(); };
  if (!hand_to_worker(job)) std::thread(std::move(job)).detach();
  return out;
}

}  // namespace plumb::detail
