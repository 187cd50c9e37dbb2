#pragma once
// A few threads of their own for the work of calls that may wait, so that it never runs on
// gRPC's callback threads, which every other call shares (the health check too): admissions
// (validation and the mesh can take seconds for a large job) and the calls that read or write a
// pool's store (which may wait for a slow database until the call's deadline). The backlog is
// bounded: past it a call is refused at once, so a burst cannot hold unbounded memory or
// threads. Destruction runs what is queued, then joins.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace metachron::server {

class WorkPool {
 public:
  WorkPool(int threads, std::size_t backlog);
  ~WorkPool();
  WorkPool(const WorkPool&) = delete;
  WorkPool& operator=(const WorkPool&) = delete;

  // Queues `task`; false (and `task` dropped) when the backlog is full.
  bool post(std::function<void()> task);
  std::size_t backlog() const { return backlog_; }

 private:
  void loop();

  const std::size_t backlog_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> tasks_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace metachron::server
