// The pool's shared job store (server/pg_store.h) against a real, throwaway PostgreSQL server:
// the schema and its versions, the single daemon's index semantics, claims that two daemons
// never share, leases that a dead daemon loses and fencing of its late writes, frames written
// by one daemon and read (and notified) through another, cancel requests across daemons, and a
// server restart under the store's feet.
#include <gtest/gtest.h>
#include <libpq-fe.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "server/pg_store.h"
#include "tests/common/pg_server.h"

namespace metachron::server {
namespace {
using namespace std::chrono_literals;
using testing::pg_server;

// A database of its own for each test, on the shared throwaway server.
std::string fresh_database(const std::string& name) {
  const std::string base = pg_server().conninfo();
  PGconn* c = PQconnectdb(base.c_str());
  EXPECT_EQ(PQstatus(c), CONNECTION_OK) << PQerrorMessage(c);
  PQsetNoticeProcessor(c, [](void*, const char*) {}, nullptr);
  PQclear(PQexec(c, ("DROP DATABASE IF EXISTS " + name).c_str()));
  PGresult* r = PQexec(c, ("CREATE DATABASE " + name).c_str());
  EXPECT_EQ(PQresultStatus(r), PGRES_COMMAND_OK) << PQerrorMessage(c);
  PQclear(r);
  PQfinish(c);
  const std::string key = "dbname=postgres";
  std::string info = base;
  info.replace(info.find(key), key.size(), "dbname=" + name);
  return info;
}

v1::Job queued_job(const std::string& id, const std::string& request_id = "") {
  v1::Job j;
  j.set_name("jobs/" + id);
  j.set_state(v1::QUEUED);
  j.set_request_id(request_id);
  return j;
}

TEST(PgStore, CreatesItsSchemaAndRefusesOneNewerThanItKnows) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("schema_versions");
  {
    PgStore a(db);
    EXPECT_EQ(a.schema_version(), PgStore::kSchemaVersion);
    PgStore b(db);  // a second daemon on a migrated database migrates nothing
    EXPECT_EQ(b.schema_version(), PgStore::kSchemaVersion);
  }
  PGconn* c = PQconnectdb(db.c_str());
  PQclear(PQexec(c, ("INSERT INTO metachron_schema VALUES (" + std::to_string(PgStore::kSchemaVersion + 1) + ")").c_str()));
  PQfinish(c);
  try {
    PgStore newer(db);
    FAIL() << "a schema newer than the build was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("version " + std::to_string(PgStore::kSchemaVersion + 1)), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("upgrade the daemon"), std::string::npos) << e.what();
  }
}

TEST(PgStore, AnUnreachableServerIsAClearError) {
  METACHRON_NEED_POSTGRES();
  try {
    PgStore s("host=127.0.0.1 port=1 user=postgres dbname=postgres connect_timeout=2");
    FAIL() << "connected to port 1";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect to PostgreSQL"), std::string::npos) << e.what();
  }
}

TEST(PgStore, KeepsJobsAsTheSingleDaemonsIndexDoes) {
  METACHRON_NEED_POSTGRES();
  PgStore s(fresh_database("index_semantics"));
  const std::string spec("\x00\x01binary\xff spec", 16);
  ASSERT_TRUE(s.insert("a", queued_job("a", "req-1"), spec));
  ASSERT_TRUE(s.insert("b", queued_job("b"), "spec-b"));
  ASSERT_TRUE(s.insert("c", queued_job("c"), "spec-c"));
  EXPECT_FALSE(s.insert("a", queued_job("a"), "again"));           // the id is taken
  EXPECT_FALSE(s.insert("d", queued_job("d", "req-1"), "again"));  // so is the request id
  EXPECT_EQ(s.spec("a").value(), spec);                            // bytes kept exactly
  EXPECT_EQ(s.find_request("req-1").value(), "a");
  EXPECT_FALSE(s.find_request("req-2"));
  v1::Job done = queued_job("b");
  done.set_state(v1::SUCCEEDED);
  s.update("b", done);
  EXPECT_EQ(s.get("b")->state(), v1::SUCCEEDED);
  EXPECT_FALSE(s.get("zz"));
  const auto all = s.list({}, 0, 10);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].second.name(), "jobs/c");  // newest first
  const auto page2 = s.list({}, all[0].first, 1);
  ASSERT_EQ(page2.size(), 1u);
  EXPECT_EQ(page2[0].second.name(), "jobs/b");
  const auto queued = s.list({v1::QUEUED}, 0, 10);
  EXPECT_EQ(queued.size(), 2u);
  s.remove("a");
  EXPECT_FALSE(s.get("a"));
  EXPECT_EQ(s.all_ids(), (std::vector<std::string>{"b", "c"}));
}

// Three daemons (three connections) claim 30 jobs as fast as they can: every job is claimed by
// exactly one of them, none twice, none left.
TEST(PgStore, ConcurrentClaimsNeverShareAJob) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("concurrent_claims");
  {
    PgStore s(db);
    for (int i = 0; i < 30; ++i) {
      const std::string id = std::string("j") + std::to_string(i);
      ASSERT_TRUE(s.insert(id, queued_job(id), "s"));
    }
  }
  std::map<std::string, std::vector<std::string>> claimed;  // job -> owners
  std::mutex mu;
  std::vector<std::thread> daemons;
  for (int d = 0; d < 3; ++d)
    daemons.emplace_back([&, d] {
      PgStore s(db);
      const std::string me = "daemon-" + std::to_string(d);
      while (auto c = s.claim(me, 60s)) {
        v1::Job j = c->job;
        j.set_state(v1::SUCCEEDED);
        s.update_claimed(*c, j);
        std::lock_guard lock(mu);
        claimed[c->job_id].push_back(me);
      }
    });
  for (auto& t : daemons) t.join();
  ASSERT_EQ(claimed.size(), 30u);
  std::set<std::string> owners;
  for (const auto& [job, by] : claimed) {
    EXPECT_EQ(by.size(), 1u) << job << " claimed " << by.size() << " times";
    owners.insert(by.front());
  }
  PgStore s(db);
  EXPECT_TRUE(s.list({v1::QUEUED, v1::RUNNING}, 0, 100).empty());
  EXPECT_FALSE(s.claim("late", 60s));
}

// A daemon that dies (stops renewing) loses its job when the lease runs out; another takes it
// over, and the dead one's late writes are refused (fencing), frames included.
TEST(PgStore, AnExpiredLeaseIsTakenOverAndTheOldOwnerIsFenced) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("lease_takeover");
  PgStore a(db), b(db);
  ASSERT_TRUE(a.insert("job", queued_job("job"), "spec"));
  auto first = a.claim("daemon-a", 300ms);
  ASSERT_TRUE(first);
  v1::Job running = first->job;
  running.set_state(v1::RUNNING);
  a.update_claimed(*first, running);
  a.append_frames(*first, 0, {"f0", "f1"});
  EXPECT_FALSE(b.claim("daemon-b", 300ms));  // held
  a.renew(*first, 300ms);
  EXPECT_EQ(b.owner("job"), "daemon-a");
  std::this_thread::sleep_for(450ms);  // daemon-a "killed": no renewal
  auto second = b.claim("daemon-b", 60s);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->job_id, "job");
  EXPECT_GT(second->number, first->number);
  EXPECT_EQ(second->job.state(), v1::RUNNING);
  EXPECT_EQ(b.owner("job"), "daemon-b");
  EXPECT_THROW(a.renew(*first, 300ms), LostClaim);
  EXPECT_THROW(a.update_claimed(*first, running), LostClaim);
  EXPECT_THROW(a.append_frames(*first, 2, {"late"}), LostClaim);
  // The new owner reruns from the start: the stored frames must come out the same...
  b.append_frames(*second, 0, {"f0", "f1", "f2"});
  EXPECT_EQ(b.frames("job", 0, 10), (std::vector<std::string>{"f0", "f1", "f2"}));
  // ...and a rerun that does not reproduce them is refused, the stored ones kept.
  EXPECT_THROW(b.append_frames(*second, 1, {"other"}), std::runtime_error);
  EXPECT_EQ(b.frames("job", 0, 10), (std::vector<std::string>{"f0", "f1", "f2"}));
  v1::Job done = second->job;
  done.set_state(v1::SUCCEEDED);
  b.update_claimed(*second, done);
  EXPECT_EQ(a.get("job")->state(), v1::SUCCEEDED);
  EXPECT_EQ(a.owner("job"), "");
  EXPECT_FALSE(a.claim("daemon-a", 60s));  // ended jobs are not claimable
}

// A frame changed in the database after it was stored (a byte of its record, as a damaged page
// or a stray UPDATE leaves it) is refused on every read, naming the frame; the frames before it
// are served; a frame with its record and checksum both rewritten consistently is the one case
// a checksum cannot tell, and rows stored before the checksums (crc NULL) are read as they are.
TEST(PgStore, AChangedFrameIsRefusedNamingItsIndex) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("frame_checksums");
  PgStore a(db);
  ASSERT_TRUE(a.insert("job", queued_job("job"), "spec"));
  auto claim = a.claim("daemon-a", 60s);
  ASSERT_TRUE(claim);
  a.append_frames(*claim, 0, {"frame zero", "frame one", "frame two"});
  ASSERT_EQ(a.frames("job", 0, 10).size(), 3u);
  PGconn* c = PQconnectdb(db.c_str());
  ASSERT_EQ(PQstatus(c), CONNECTION_OK) << PQerrorMessage(c);
  PGresult* r = PQexec(c, "UPDATE frames SET record = overlay(record placing '\\x58'::bytea from 3 for 1) WHERE idx = 1");
  ASSERT_EQ(PQresultStatus(r), PGRES_COMMAND_OK) << PQerrorMessage(c);
  PQclear(r);
  EXPECT_EQ(a.frames("job", 0, 10), (std::vector<std::string>{"frame zero"})) << "the answer ends before it";
  try {
    a.frames("job", 1, 10);
    ADD_FAILURE() << "a changed frame was served";
  } catch (const FrameDamaged& e) {
    EXPECT_EQ(e.index, 1);
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  EXPECT_THROW(a.frames("job", 1, 1), FrameDamaged);
  PQclear(PQexec(c, "UPDATE frames SET crc = NULL WHERE idx = 1"));  // as stored before migration 3
  EXPECT_EQ(a.frames("job", 1, 1), (std::vector<std::string>{"frXme one"}));
  PQfinish(c);
}

// A daemon stalled inside its frames transaction (SIGSTOP, a partition) holds no lock that keeps
// its job from the pool: a cancel request goes through at once, another daemon claims the job as
// soon as the lease has run out, and the new owner's frames wait only until the server ends the
// stalled session (idle in transaction for 5 s); the stalled daemon's batch is then refused.
TEST(PgStore, ADaemonStalledInsideItsFramesTransactionBlocksNoTakeover) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("stalled_peer");
  PgStore a(db), b(db);
  ASSERT_TRUE(a.insert("job", queued_job("job"), "spec"));
  auto first = a.claim("daemon-a", 400ms);
  ASSERT_TRUE(first);
  a.append_frames(*first, 0, {"f0", "f1"});
  a.stall_in_frames_transaction(8s);
  std::atomic<bool> stalled_failed{false};
  std::thread stalled([&] {
    try {
      a.append_frames(*first, 2, {"f2 of a", "f3 of a"});
    } catch (const std::exception&) {
      stalled_failed = true;
    }
  });
  std::this_thread::sleep_for(700ms);  // inside a's transaction, past its lease
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  EXPECT_TRUE(b.request_cancel("job"));
  EXPECT_LT(since(), 2.0) << "a cancel waited behind the stalled transaction";
  auto second = b.claim("daemon-b", 60s);
  ASSERT_TRUE(second) << "the stalled daemon's job was hidden from the takeover";
  EXPECT_LT(since(), 2.0);
  EXPECT_GT(second->number, first->number);
  b.append_frames(*second, 2, {"f2", "f3", "f4"});
  EXPECT_LT(since(), 9.0) << "the new owner's frames waited for the stalled daemon";
  stalled.join();
  EXPECT_TRUE(stalled_failed) << "the stalled daemon's late frames were taken";
  EXPECT_EQ(b.frames("job", 0, 10), (std::vector<std::string>{"f0", "f1", "f2", "f3", "f4"}));
  EXPECT_THROW(a.append_frames(*first, 5, {"late"}), LostClaim);
}

// The pool-wide queue limit under concurrent admissions: four connections (four daemons) try
// 40 admissions at once against a limit of 5: exactly 5 jobs are queued, 35 refused with the
// count they saw, none past the limit; a taken id is kTaken and writes nothing.
TEST(PgStore, TheQueueLimitHoldsUnderConcurrentAdmissions) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("queue_limit");
  std::vector<std::unique_ptr<PgStore>> stores;
  for (int i = 0; i < 4; ++i) stores.push_back(std::make_unique<PgStore>(db));
  std::atomic<int> inserted{0}, full{0}, over{0};
  std::mutex ids_mu;
  std::vector<std::string> ids;  // the jobs inserted (which five of the 40 win is the race's)
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int k = 0; k < 10; ++k) {
        const std::string id = "job-" + std::to_string(t) + "-" + std::to_string(k);
        std::int64_t queued = -1;
        switch (stores[t]->insert_queued(id, queued_job(id), "spec", 5, queued)) {
          case PgStore::Admission::kInserted: {
            ++inserted;
            if (queued >= 5) ++over;
            std::lock_guard lock(ids_mu);
            ids.push_back(id);
            break;
          }
          case PgStore::Admission::kQueueFull: ++full; if (queued != 5) ++over; break;
          case PgStore::Admission::kTaken: break;
        }
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(inserted, 5);
  EXPECT_EQ(full, 35);
  EXPECT_EQ(over, 0);
  EXPECT_EQ(stores[0]->count({v1::QUEUED}), 5);
  std::int64_t queued = 0;
  ASSERT_FALSE(ids.empty());
  EXPECT_EQ(stores[0]->insert_queued(ids[0], queued_job(ids[0]), "spec", 100, queued), PgStore::Admission::kTaken);
  EXPECT_EQ(stores[0]->count({v1::QUEUED}), 5);
}

// A job interrupted on one daemon (shutdown: back to QUEUED) is claimable at once by another.
TEST(PgStore, AnInterruptedJobIsReleasedAtOnce) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("interrupted");
  PgStore a(db), b(db);
  ASSERT_TRUE(a.insert("job", queued_job("job"), "spec"));
  auto c = a.claim("daemon-a", 60s);
  ASSERT_TRUE(c);
  a.update_claimed(*c, queued_job("job"));
  auto d = b.claim("daemon-b", 60s);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->job_id, "job");
}

// Frames appended on one daemon reach a listener on another through NOTIFY, and the reader
// there gets them in order; a cancel request set through one daemon is seen by the owner.
TEST(PgStore, FramesAndCancelRequestsReachOtherDaemons) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("frames_cancel");
  PgStore owner(db), other(db);
  PgStore::FrameListener listener(db);
  ASSERT_TRUE(owner.insert("job", queued_job("job"), "spec"));
  auto c = owner.claim("daemon-a", 60s);
  ASSERT_TRUE(c);
  std::vector<std::string> seen;
  std::atomic<bool> done{false};
  std::thread reader([&] {
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    while (seen.size() < 100 && std::chrono::steady_clock::now() < deadline) {
      for (auto& f : other.frames("job", static_cast<std::int64_t>(seen.size()), 1000)) seen.push_back(f);
      if (seen.size() < 100) listener.wait(1000ms);
    }
    done = true;
  });
  std::vector<std::string> sent;
  for (int batch = 0; batch < 10; ++batch) {
    std::vector<std::string> records;
    for (int k = 0; k < 10; ++k) records.push_back("frame " + std::to_string(10 * batch + k));
    owner.append_frames(*c, 10 * batch, records);
    sent.insert(sent.end(), records.begin(), records.end());
    std::this_thread::sleep_for(20ms);
  }
  reader.join();
  EXPECT_EQ(seen, sent);
  EXPECT_EQ(other.frame_count("job"), 100);
  EXPECT_FALSE(owner.cancel_requested("job"));
  EXPECT_TRUE(other.request_cancel("job"));
  EXPECT_TRUE(owner.cancel_requested("job"));
  EXPECT_FALSE(other.request_cancel("no-such-job"));
}

// The server restarted (immediate stop: like a crash) between two calls: the store reconnects
// and nothing committed is lost.
TEST(PgStore, ReconnectsAfterTheServerRestarts) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("restart");
  PgStore s(db);
  ASSERT_TRUE(s.insert("before", queued_job("before"), "spec"));
  ASSERT_TRUE(pg_server().restart());
  EXPECT_TRUE(s.get("before"));  // the first call after the restart reconnects
  ASSERT_TRUE(s.insert("after", queued_job("after"), "spec"));
  EXPECT_EQ(s.all_ids(), (std::vector<std::string>{"before", "after"}));
}

}  // namespace
}  // namespace metachron::server
