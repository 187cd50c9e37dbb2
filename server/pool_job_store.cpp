// A pool's jobs in the shared PostgreSQL store (pool_job_store.h).
#include "server/pool_job_store.h"

#include <spdlog/spdlog.h>

#include "server/job_execution.h"
#include "server/job_live.h"

namespace metachron::server {

namespace {

using Clock = std::chrono::steady_clock;

// A running job's frames and checkpoint in the pool's store: frames wait in memory for the next
// sync, which writes them in one transaction under the claim. A store that is down is retried
// for up to one lease; after that (or once the claim is lost) the run is interrupted.
class PoolJobData final : public JobData {
 public:
  PoolJobData(PgStore& store, Claim claim, std::chrono::milliseconds patience, std::atomic<bool>& lost)
      : store_(store), claim_(std::move(claim)), patience_(patience), lost_(lost),
        durable_(store.frame_count(claim_.job_id)) {}

  std::int64_t count() const override {
    std::lock_guard lock(mu_);
    return durable_ + static_cast<std::int64_t>(pending_.size());
  }
  std::int64_t visible() const override {  // streams serve stored frames only
    std::lock_guard lock(mu_);
    return durable_;
  }
  std::string read(std::int64_t i) const override {
    {
      std::lock_guard lock(mu_);
      if (i >= durable_) return pending_.at(static_cast<std::size_t>(i - durable_));
    }
    auto got = retried([&] { return store_.frames(claim_.job_id, i, 1); });
    if (got.size() != 1) throw std::runtime_error("stored frame " + std::to_string(i) + " is missing from the store");
    return got[0];
  }
  void append(const std::string& record) override {
    std::lock_guard lock(mu_);
    pending_.push_back(record);
  }
  void sync() override {
    std::vector<std::string> batch;
    std::int64_t first = 0;
    {
      std::lock_guard lock(mu_);
      if (pending_.empty()) return;
      batch = pending_;
      first = durable_;
    }
    retried([&] {
      store_.append_frames(claim_, first, batch);
      return 0;
    });
    std::lock_guard lock(mu_);
    durable_ += static_cast<std::int64_t>(batch.size());
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(batch.size()));
  }
  std::optional<Checkpoint> checkpoint() const override {
    auto bytes = store_.checkpoint(claim_.job_id);
    if (!bytes) return std::nullopt;
    return checkpoint_from_bytes(*bytes);
  }
  void save_checkpoint(const Checkpoint& c) override {
    const std::string bytes = checkpoint_bytes(c);
    retried([&] {
      store_.save_checkpoint(claim_, bytes);
      return 0;
    });
  }
  void drop_checkpoint() override { store_.drop_checkpoint(claim_.job_id); }

 private:
  // A store that cannot be reached is retried for a lease (the run is then interrupted and the
  // job resumes where it is claimed next); one that answers with a permanent error (a full
  // disk, a constraint) is tried kPermanentTries times, then the error ends the run: the job
  // FAILS with it, its stored frames kept.
  static constexpr int kPermanentTries = 3;
  template <class F>
  auto retried(F&& f) const -> decltype(f()) {
    const auto give_up = Clock::now() + patience_;
    for (int refused = 1;; ++refused) {
      if (lost_) throw RunInterrupted("its claim was taken over by another daemon");
      try {
        return f();
      } catch (const LostClaim& e) {
        lost_ = true;
        throw RunInterrupted(e.what());
      } catch (const PermanentStoreError& e) {
        if (refused >= kPermanentTries)
          throw std::runtime_error("the pool's job store refused the job's data " + std::to_string(refused) +
                                   " times: " + e.what());
        spdlog::warn("jobs/{}: {}; trying again ({} of {})", claim_.job_id, e.what(), refused, kPermanentTries);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      } catch (const std::exception& e) {
        if (Clock::now() > give_up)
          throw RunInterrupted(std::string("the job store stayed unreachable for a lease: ") + e.what());
        spdlog::warn("jobs/{}: {}; retrying", claim_.job_id, e.what());
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    }
  }

  PgStore& store_;
  const Claim claim_;
  const std::chrono::milliseconds patience_;
  std::atomic<bool>& lost_;
  mutable std::mutex mu_;
  std::int64_t durable_ = 0;
  std::vector<std::string> pending_;
};

class PoolFrameSource final : public FrameSource {
 public:
  PoolFrameSource(const PgStore& store, std::string id) : store_(store), id_(std::move(id)) {}
  std::vector<std::string> read(std::int64_t first, int limit) override { return store_.frames(id_, first, limit); }

 private:
  const PgStore& store_;
  std::string id_;
};

}  // namespace

PoolJobStore::~PoolJobStore() {
  begin_shutdown(Clock::now());
  join();
}

void PoolJobStore::start(std::function<void()> frames_changed) {
  frames_changed_ = std::move(frames_changed);
  listener_ = std::thread([this] { listener_loop(); });
}

void PoolJobStore::begin_shutdown(Clock::time_point t) {
  store_.cap_deadlines(t);
  stopping_ = true;
}

void PoolJobStore::join() {
  if (listener_.joinable()) listener_.join();
}

std::shared_ptr<JobData> PoolJobStore::open_data(const Claim& claim, std::chrono::milliseconds patience,
                                                 std::atomic<bool>& lost) {
  return std::make_shared<PoolJobData>(store_, claim, patience, lost);
}

std::unique_ptr<FrameSource> PoolJobStore::frames(const std::string& id) const {
  return std::make_unique<PoolFrameSource>(store_, id);
}

void PoolJobStore::listener_loop() {
  // The listener's connection is also the readiness probe: lost (the server went away), or no
  // answer to a round trip within its patience (the server hangs, which keepalives do not see).
  constexpr auto kPingEvery = std::chrono::seconds(2);
  std::unique_ptr<PgStore::FrameListener> listener;
  auto last_ping = Clock::now();
  while (!stopping_) {
    if (listener && Clock::now() - last_ping >= kPingEvery) {
      last_ping = Clock::now();
      if (!listener->ping() && reachable_.exchange(false))
        spdlog::warn("the pool's job store does not answer (within {} s)", PgStore::FrameListener::kListenerPatienceS);
    }
    if (!listener || !listener->healthy()) {
      listener.reset();
      try {
        listener = std::make_unique<PgStore::FrameListener>(store_.conninfo());
        last_ping = Clock::now();
        if (!reachable_.exchange(true)) spdlog::info("the pool's job store is reachable again");
      } catch (const std::exception& e) {
        if (reachable_.exchange(false)) spdlog::warn("the pool's job store cannot be reached: {}", e.what());
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        continue;
      }
    } else if (listener->wait(std::chrono::milliseconds(250)).empty()) {
      continue;
    }
    // A notification, or a new listener (notifications may have been missed meanwhile).
    if (frames_changed_) frames_changed_();
  }
}

}  // namespace metachron::server
