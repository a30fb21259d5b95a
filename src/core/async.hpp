#pragma once
// run_async: std::async(std::launch::async, f) on plumb's kept threads (plumb/core/parallel.hpp).

#include <exception>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <thread>
#include <type_traits>
#include <utility>

namespace plumb::detail {

/// A job in two steps: `work` runs the task and keeps its outcome (and lets go of the task),
/// `publish` hands the outcome to the task's future. A kept thread counts itself idle between
/// the two, so a caller woken by the result finds it free for the next job.
struct Job {
  std::function<void()> work;
  std::function<void()> publish;
};

/// Hands `job` to a kept thread that is idle and returns true, or returns false when none is
/// (the caller then starts a thread of its own, so a job never waits behind another).
bool hand_to_worker(Job& job);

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
/// one is idle, else on a new one. The task (and what it holds) is destroyed before its result
/// is ready.
template <class F>
AsyncResult<std::invoke_result_t<std::decay_t<F>>> run_async(F&& f) {
  using R = std::invoke_result_t<std::decay_t<F>>;
  struct State {
    std::optional<std::decay_t<F>> task;
    std::conditional_t<std::is_void_v<R>, bool, std::optional<R>> value{};
    std::exception_ptr error;
    std::promise<R> promise;
  };
  auto s = std::make_shared<State>();
  s->task.emplace(std::forward<F>(f));
  AsyncResult<R> out(s->promise.get_future());
  Job job{[s] {
            try {
              if constexpr (std::is_void_v<R>)
                (*s->task)();
              else
                s->value.emplace((*s->task)());
            } catch (...) {
              s->error = std::current_exception();
            }
            s->task.reset();
          },
          [s] {
            if (s->error)
              s->promise.set_exception(s->error);
            else if constexpr (std::is_void_v<R>)
              s->promise.set_value();
            else
              s->promise.set_value(std::move(*s->value));
          }};
  if (!hand_to_worker(job))
    std::thread([job = std::move(job)] {
      job.work();
      job.publish();
    }).detach();
  return out;
}

}  // namespace plumb::detail
