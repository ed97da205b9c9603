#include "gainsched/engine/training/thread_pool.hpp"

#include <algorithm>
#include <system_error>

#include <fmt/format.h>

#include "gainsched/error.hpp"

namespace gs {

ThreadPool::ThreadPool(std::size_t threads)
    : size_(threads == 0
                ? std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, kMaxThreads)
                : threads) {
  if (size_ > kMaxThreads) {
    throw ConfigError(
        fmt::format("{} worker threads asked for: at most {} (ask for 0 to use one "
                    "per core, {} here)",
                    size_, kMaxThreads, std::thread::hardware_concurrency()));
  }
  if (size_ == 1)
    return;
  threads_.reserve(size_);
  try {
    for (std::size_t w = 0; w < size_; ++w)
      threads_.emplace_back([this, w] { work(w); });
  } catch (const std::exception& e) {
    // The workers started so far wait on the condition variables: they must be stopped and
    // joined before the members they use are destroyed (no destructor runs for this object).
    stop();
    throw Error(
        fmt::format("cannot start {} worker threads: the system refused worker {} ({}); "
                    "ask for fewer threads (--threads) or raise the process limits "
                    "(ulimit -u, ulimit -v)",
                    size_, threads_.size() + 1, e.what()));
  }
}

ThreadPool::~ThreadPool() {
  stop();
}

void ThreadPool::stop() noexcept {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (auto& t : threads_)
    t.join();
  threads_.clear();
}

void ThreadPool::run(std::size_t count, const std::function<void(std::size_t, std::size_t)>& task) {
  if (count == 0)
    return;
  errors_.clear();
  if (threads_.empty()) {
    for (std::size_t i = 0; i < count; ++i) {
      try {
        task(i, 0);
      } catch (...) {
        errors_.emplace_back(i, std::current_exception());
      }
    }
  } else {
    std::unique_lock lock(mutex_);
    task_ = &task;
    count_ = count;
    next_ = 0;
    finished_ = 0;
    ++generation_;
    start_.notify_all();
    // Wait until every task ran and no worker still holds a reference to this batch.
    done_.wait(lock, [this] { return finished_ == count_ && busy_ == 0; });
    task_ = nullptr;
  }
  if (!errors_.empty()) {
    auto first = std::min_element(errors_.begin(), errors_.end(),
                                  [](const auto& a, const auto& b) { return a.first < b.first; });
    std::rethrow_exception(first->second);
  }
}

void ThreadPool::work(std::size_t worker) {
  std::size_t seen_generation = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    start_.wait(lock, [&] { return stopping_ || (task_ && generation_ != seen_generation); });
    if (stopping_)
      return;
    seen_generation = generation_;
    ++busy_;
    const auto* task = task_;
    while (next_ < count_) {
      const std::size_t index = next_++;
      lock.unlock();
      std::exception_ptr error;
      try {
        (*task)(index, worker);
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      if (error)
        errors_.emplace_back(index, error);
      ++finished_;
    }
    --busy_;
    if (finished_ == count_ && busy_ == 0)
      done_.notify_all();
  }
}

}  // namespace gs
