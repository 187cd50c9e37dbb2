#include "server/work_pool.h"

namespace metachron::server {

WorkPool::WorkPool(int threads, std::size_t backlog) : backlog_(backlog) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { loop(); });
}

WorkPool::~WorkPool() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

bool WorkPool::post(std::function<void()> task) {
  {
    std::lock_guard lock(mu_);
    if (tasks_.size() >= backlog_) return false;
    tasks_.push_back(std::move(task));
  }
  cv_.notify_one();
  return true;
}

void WorkPool::loop() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !tasks_.empty(); });
      if (tasks_.empty()) return;  // stopping, and nothing left to run
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task();  // never throws: the service's tasks finish their call with a status
  }
}

}  // namespace metachron::server
