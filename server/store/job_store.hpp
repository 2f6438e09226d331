// The job store: one SQLite row per job (an impact or a bed preparation), so that jobs survive
// daemon restarts. One connection behind a mutex; every multi-step change (idempotent create,
// state transitions) is one statement or one transaction, so concurrent RPCs cannot interleave
// inside it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "crater/v1/service.pb.h"
#include "server/common/service_log.hpp"
#include "server/store/sqlite_database.hpp"  // Database, StoreError

namespace craterd {

struct ListQuery {
  std::string owner;  // "" = every owner
  crater::v1::JobState state = crater::v1::JOB_STATE_UNSPECIFIED;
  bool or_active = false;  // with a state: also the QUEUED and RUNNING jobs (the caller filters)
  int page_size = 50;
  std::int64_t before = 0;  // list jobs inserted before this row number; 0 = from the newest
};

struct ListPage {
  std::vector<crater::v1::Job> jobs;
  std::int64_t next_before = 0;  // 0 on the last page
};

enum class CreateOutcome { kCreated, kExisting, kRequestIdConflict, kTooManyActive };

struct CreateResult {
  CreateOutcome outcome;
  crater::v1::Job job;  // the new job, or the existing one with the same request_id
};

class JobStore {
 public:
  explicit JobStore(const std::filesystem::path& path);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  // Inserts job (QUEUED) unless the owner already has a job with its request_id (then that
  // job, or kRequestIdConflict when its spec or kind differs) or max_active queued+running
  // jobs of either kind.
  CreateResult Create(const crater::v1::Job& job, int max_active);

  std::optional<crater::v1::Job> Get(const std::string& id);
  ListPage List(const ListQuery& query);
  // Oldest first: the scheduler's queue and its recovery list.
  std::vector<crater::v1::Job> WithState(crater::v1::JobState state);

  // A QUEUED job was handed to its launcher, which keeps it waiting (a batch queue): records
  // the launcher's handle, the job stays QUEUED; false when the job is no longer QUEUED.
  bool MarkLaunched(const std::string& id, const std::string& handle);
  // QUEUED → RUNNING with the launcher's handle; false when the job is no longer QUEUED.
  bool MarkRunning(const std::string& id, const std::string& handle);
  // A RUNNING job's new solver (resumed from a checkpoint); false when it is not RUNNING.
  bool MarkResumed(const std::string& id, const std::string& handle,
                   const std::string& resumed_from);
  // Ends a job that has not ended yet, with result.h5's checksum when it SUCCEEDED ("" for
  // none); false when it already had.
  bool MarkFinished(const std::string& id, crater::v1::JobState state, const std::string& reason,
                    std::uint64_t last_seq, const std::string& result_sha256 = "");
  // The handle recorded by MarkLaunched or MarkRunning ("" when none).
  std::string Handle(const std::string& id);

  // Every transition from now on (created, running, resumed, ended) is also a line of `log`'s
  // structured log (docs/operations.md); nullptr: none.
  void SetLog(ServiceLog* log) { log_ = log; }

 private:
  // Logs job `id`'s transition from `from` (read before the change) to `to`; the mutex is held.
  void LogTransition(const std::optional<crater::v1::Job>& before, crater::v1::JobState to,
                     const std::string& reason);

  std::mutex mutex_;
  Database db_;
  ServiceLog* log_ = nullptr;
};

}  // namespace craterd
