#pragma once
// A fixed set of worker threads that run a batch of independent tasks and wait for all of them.
// Tasks are claimed under the pool's mutex: a task is a whole episode, so the lock is taken once
// per episode and never inside the step loop. Which worker runs which task varies from run to
// run, so a task's result must depend on its index alone.

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gs {

class ThreadPool {
 public:
  /// The most workers a pool has: more only thrash on any machine this runs on, and each one
  /// holds a stack (8 MiB of address space by default).
  static constexpr std::size_t kMaxThreads = 256;

  /// `threads` workers; 0 means one per hardware thread. With 1, tasks run on the caller.
  /// ConfigError when `threads` exceeds kMaxThreads; Error, saying how many could be started
  /// and why, when the system refuses a worker (a process limit such as `ulimit -u`, or the
  /// address space): the workers already started are stopped and joined first.
  explicit ThreadPool(std::size_t threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  std::size_t size() const { return size_; }

  /// Runs task(index, worker) for every index in [0, count), worker < size(), and returns when
  /// all are done. If tasks throw, rethrows the exception of the lowest index that threw.
  void run(std::size_t count, const std::function<void(std::size_t, std::size_t)>& task);

 private:
  void work(std::size_t worker);
  void stop() noexcept;

  std::size_t size_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable done_;
  const std::function<void(std::size_t, std::size_t)>* task_ = nullptr;
  std::size_t count_ = 0;
  std::size_t next_ = 0;
  std::size_t finished_ = 0;
  std::size_t busy_ = 0;
  std::size_t generation_ = 0;
  bool stopping_ = false;
  std::vector<std::pair<std::size_t, std::exception_ptr>> errors_;
};

}  // namespace gs
