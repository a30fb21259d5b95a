#include "plumb/core/parallel.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/async.hpp"

namespace plumb {
namespace {

using namespace std::chrono_literals;

TEST(RunAsync, ReturnsTheValueAndRethrowsTheException) {
  start_worker_threads();
  auto value = detail::run_async([] { return 42; });
  auto failure = detail::run_async([]() -> int { throw std::runtime_error("refused"); });
  EXPECT_EQ(value.get(), 42);
  EXPECT_FALSE(value.valid());
  EXPECT_THROW(failure.get(), std::runtime_error);
}

// More tasks at once than there are kept threads, each waiting for the one started after it:
// none may wait in a queue behind another, or the first would never finish.
TEST(RunAsync, NoTaskWaitsBehindAnother) {
  constexpr int kTasks = 12;
  std::vector<std::promise<void>> done(kTasks);
  std::vector<std::shared_future<void>> seen;
  for (auto& d : done) seen.push_back(d.get_future().share());
  std::vector<detail::AsyncResult<void>> tasks;
  for (int i = 0; i < kTasks; ++i)
    tasks.push_back(detail::run_async([&, i] {
      if (i + 1 < kTasks) seen[i + 1].wait();
      done[i].set_value();
    }));
  for (int i = 0; i < kTasks; ++i)
    ASSERT_EQ(seen[i].wait_for(20s), std::future_status::ready) << "task " << i << " waits";
}

// Like std::async's future, a result dropped unread waits for its task, which may use what its
// caller is about to destroy.
TEST(RunAsync, DroppingTheResultWaitsForTheTask) {
  std::atomic<bool> finished{false};
  {
    auto r = detail::run_async([&] {
      std::this_thread::sleep_for(30ms);
      finished = true;
    });
  }
  EXPECT_TRUE(finished);
  auto first = detail::run_async([&] {
    std::this_thread::sleep_for(30ms);
    return 1;
  });
  first = detail::run_async([] { return 2; });  // waits for the first before taking the second
  EXPECT_EQ(first.get(), 2);
}

// The task, and what it holds, is gone before its result is out: a caller woken by the result
// may destroy what the task's captures refer to.
TEST(RunAsync, TheTaskIsDestroyedBeforeItsResultIsReady) {
  for (int i = 0; i < 200; ++i) {
    auto released = std::make_shared<std::atomic<bool>>(false);
    struct Holder {
      std::shared_ptr<std::atomic<bool>> flag;
      Holder(std::shared_ptr<std::atomic<bool>> f) : flag(std::move(f)) {}
      Holder(Holder&& o) noexcept = default;
      ~Holder() {
        if (flag) *flag = true;
      }
    };
    auto r = detail::run_async([h = Holder(released)] { return 1; });
    ASSERT_EQ(r.get(), 1);
    ASSERT_TRUE(*released) << "iteration " << i;
  }
}

// Hundreds of short tasks one after another, as a streamed `apply` hands over its batches: each
// runs once, on whichever thread takes it.
TEST(RunAsync, EveryTaskRunsOnce) {
  std::atomic<int> runs{0};
  for (int i = 0; i < 500; ++i) detail::run_async([&] { ++runs; }).get();
  EXPECT_EQ(runs.load(), 500);
}

// A child of fork() has none of its parent's threads: its tasks run on threads of its own
// rather than being handed to threads that are not there (they would never run).
TEST(RunAsync, RunsInAChildAfterFork) {
  start_worker_threads();
  detail::run_async([] {}).get();  // the parent's kept threads exist and have worked
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    auto r = detail::run_async([] { return 7; });
    const bool ok = r.get() == 7;
    start_worker_threads();
    const bool again = detail::run_async([] { return 8; }).get() == 8;
    _exit(ok && again ? 0 : 1);
  }
  int status = 0;
  // A child that hangs fails the test rather than the suite: it is killed after 20 s.
  for (int waited_ms = 0; waitpid(pid, &status, WNOHANG) == 0; waited_ms += 10) {
    if (waited_ms > 20000) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL() << "the child's task never ran";
    }
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace plumb
