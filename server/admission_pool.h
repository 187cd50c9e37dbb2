#pragma once
// Where submissions are admitted: validation and the mesh (the checks that need it) can take
// seconds for a large job, so SubmitJob hands them to these few threads instead of doing them on
// gRPC's callback threads, which every other call shares. The backlog is bounded: past it a
// submission is refused at once (RESOURCE_EXHAUSTED), so a burst of large submissions cannot
// hold unbounded memory in meshes being built. Destruction runs what is queued, then joins.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace metachron::server {

class AdmissionPool {
 public:
  AdmissionPool(int threads, std::size_t backlog);
  ~AdmissionPool();
  AdmissionPool(const AdmissionPool&) = delete;
  AdmissionPool& operator=(const AdmissionPool&) = delete;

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
