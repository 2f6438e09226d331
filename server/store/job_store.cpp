#include "server/store/job_store.hpp"

#include <google/protobuf/util/time_util.h>

#include <chrono>

namespace craterd {
namespace {

using crater::v1::Job;
using crater::v1::JobState;
using google::protobuf::util::TimeUtil;

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  num INTEGER PRIMARY KEY AUTOINCREMENT,  -- insertion order, for paging
  id TEXT NOT NULL UNIQUE,
  owner TEXT NOT NULL,
  state INTEGER NOT NULL,
  reason TEXT NOT NULL DEFAULT '',
  create_ns INTEGER NOT NULL,
  start_ns INTEGER NOT NULL DEFAULT 0,
  finish_ns INTEGER NOT NULL DEFAULT 0,
  request_id TEXT NOT NULL DEFAULT '',
  spec_json TEXT NOT NULL,
  grains INTEGER NOT NULL DEFAULT 0,
  bed_hash TEXT NOT NULL DEFAULT '',
  last_seq INTEGER NOT NULL DEFAULT 0,
  kind TEXT NOT NULL DEFAULT 'impact',  -- 'impact' or 'bed'
  handle TEXT NOT NULL DEFAULT '',  -- the launcher's id of its solver (process group, Slurm job)
  resumes INTEGER NOT NULL DEFAULT 0,  -- times the daemon resumed it from a checkpoint
  resumed_from TEXT NOT NULL DEFAULT '',  -- where the last resume started ("step N")
  result_sha256 TEXT NOT NULL DEFAULT ''  -- of result.h5 when the job ended SUCCEEDED
);
CREATE UNIQUE INDEX IF NOT EXISTS jobs_request ON jobs(owner, request_id) WHERE request_id <> '';
CREATE INDEX IF NOT EXISTS jobs_owner ON jobs(owner, num);
)sql";

constexpr const char* kColumns =
    "id, owner, state, reason, create_ns, start_ns, finish_ns, request_id, spec_json, grains, "
    "bed_hash, last_seq, num, kind, resumes, resumed_from, result_sha256";

// Data directories of daemons from before the kind column (every job an impact).
constexpr const char* kAddKind = "ALTER TABLE jobs ADD COLUMN kind TEXT NOT NULL DEFAULT 'impact'";

// Data directories from before the handle column kept a process group number instead (the
// local launcher's handle, which is that number in decimal).
constexpr const char* kAddHandle = "ALTER TABLE jobs ADD COLUMN handle TEXT NOT NULL DEFAULT ''";
// Data directories from before resuming (issue 28): no job was ever resumed.
constexpr const char* kAddResumes =
    "ALTER TABLE jobs ADD COLUMN resumes INTEGER NOT NULL DEFAULT 0";
constexpr const char* kAddResumedFrom =
    "ALTER TABLE jobs ADD COLUMN resumed_from TEXT NOT NULL DEFAULT ''";
// Data directories from before result checksums: their jobs keep none (downloads of them are
// served unverified, as before).
constexpr const char* kAddResultSha256 =
    "ALTER TABLE jobs ADD COLUMN result_sha256 TEXT NOT NULL DEFAULT ''";
constexpr const char* kHandleFromProcessGroup =
    "UPDATE jobs SET handle = CAST(process_group AS TEXT) WHERE process_group <> 0";

std::string KindName(crater::v1::JobKind kind) {
  return kind == crater::v1::BED ? "bed" : "impact";
}
crater::v1::JobKind KindOf(const std::string& name) {
  return name == "bed" ? crater::v1::BED : crater::v1::IMPACT;
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void SetTime(std::int64_t ns, google::protobuf::Timestamp* t) {
  *t = TimeUtil::NanosecondsToTimestamp(ns);
}

// Reads the kColumns of the current row; returns its row number.
std::int64_t ReadJob(const Statement& s, Job& job) {
  job.set_id(s.Text(0));
  job.set_owner(s.Text(1));
  job.set_state(static_cast<JobState>(s.Int(2)));
  job.set_reason(s.Text(3));
  SetTime(s.Int(4), job.mutable_create_time());
  if (s.Int(5) != 0) SetTime(s.Int(5), job.mutable_start_time());
  if (s.Int(6) != 0) SetTime(s.Int(6), job.mutable_finish_time());
  job.set_request_id(s.Text(7));
  job.set_spec_json(s.Text(8));
  job.set_grains(s.Int(9));
  job.set_bed_hash(s.Text(10));
  job.set_last_seq(static_cast<std::uint64_t>(s.Int(11)));
  job.set_kind(KindOf(s.Text(13)));
  job.set_resumes(static_cast<std::int32_t>(s.Int(14)));
  job.set_resumed_from(s.Text(15));
  job.set_result_sha256(s.Text(16));
  return s.Int(12);
}

std::optional<Job> FindOne(const Database& db, const std::string& where, const std::string& a,
                           const std::string& b = {}) {
  Statement s(db, std::string("SELECT ") + kColumns + " FROM jobs WHERE " + where);
  s.Bind(a);
  if (!b.empty()) s.Bind(b);
  if (!s.Step()) return std::nullopt;
  Job job;
  ReadJob(s, job);
  return job;
}

}  // namespace

// The database's pragmas (sqlite_database.hpp), then the schema and the columns added since.
JobStore::JobStore(const std::filesystem::path& path) : db_(path, "sqlite: ") {
  db_.Execute(kSchema);
  if (!db_.HasColumn("jobs", "kind")) db_.Execute(kAddKind);
  if (!db_.HasColumn("jobs", "handle")) {
    Transaction tx(db_);
    db_.Execute(kAddHandle);
    if (db_.HasColumn("jobs", "process_group")) db_.Execute(kHandleFromProcessGroup);
    tx.Commit();
  }
  if (!db_.HasColumn("jobs", "resumes")) db_.Execute(kAddResumes);
  if (!db_.HasColumn("jobs", "resumed_from")) db_.Execute(kAddResumedFrom);
  if (!db_.HasColumn("jobs", "result_sha256")) db_.Execute(kAddResultSha256);
}

JobStore::~JobStore() = default;

CreateResult JobStore::Create(const Job& job, int max_active) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  CreateResult result{CreateOutcome::kCreated, job};
  if (!job.request_id().empty()) {
    if (auto existing =
            FindOne(db_, "owner = ? AND request_id = ?", job.owner(), job.request_id())) {
      const bool same = existing->spec_json() == job.spec_json() && existing->kind() == job.kind();
      result.outcome = same ? CreateOutcome::kExisting : CreateOutcome::kRequestIdConflict;
      result.job = std::move(*existing);
      tx.Commit();
      return result;
    }
  }
  Statement count(db_, "SELECT COUNT(*) FROM jobs WHERE owner = ? AND state IN (?, ?)");
  count.Bind(job.owner())
      .Bind(std::int64_t{crater::v1::QUEUED})
      .Bind(std::int64_t{crater::v1::RUNNING});
  count.Step();
  if (count.Int(0) >= max_active) {
    tx.Commit();
    return {CreateOutcome::kTooManyActive, job};
  }
  const std::int64_t now = NowNs();
  Statement insert(db_,
                   "INSERT INTO jobs (id, owner, state, create_ns, request_id, spec_json, grains, "
                   "bed_hash, kind) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.Bind(job.id()).Bind(job.owner()).Bind(std::int64_t{crater::v1::QUEUED}).Bind(now);
  insert.Bind(job.request_id()).Bind(job.spec_json()).Bind(job.grains()).Bind(job.bed_hash());
  insert.Bind(KindName(job.kind()));
  insert.Step();
  tx.Commit();
  result.job.set_state(crater::v1::QUEUED);
  SetTime(now, result.job.mutable_create_time());
  if (log_) {
    log_->JobTransition(job.id(), job.owner(), crater::v1::JobKind_Name(job.kind()), "", "QUEUED",
                        "");
  }
  return result;
}

std::optional<Job> JobStore::Get(const std::string& id) {
  std::lock_guard lock(mutex_);
  return FindOne(db_, "id = ?", id);
}

ListPage JobStore::List(const ListQuery& q) {
  std::lock_guard lock(mutex_);
  std::string sql = std::string("SELECT ") + kColumns + " FROM jobs WHERE num < ?";
  if (!q.owner.empty()) sql += " AND owner = ?";
  if (q.state != crater::v1::JOB_STATE_UNSPECIFIED) {
    sql += q.or_active ? " AND (state = ? OR state IN (?, ?))" : " AND state = ?";
  }
  sql += " ORDER BY num DESC LIMIT ?";
  Statement s(db_, sql);
  s.Bind(q.before > 0 ? q.before : INT64_MAX);
  if (!q.owner.empty()) s.Bind(q.owner);
  if (q.state != crater::v1::JOB_STATE_UNSPECIFIED) s.Bind(std::int64_t{q.state});
  if (q.state != crater::v1::JOB_STATE_UNSPECIFIED && q.or_active) {
    s.Bind(std::int64_t{crater::v1::QUEUED});
    s.Bind(std::int64_t{crater::v1::RUNNING});
  }
  s.Bind(std::int64_t{q.page_size} + 1);  // one more tells whether another page follows
  ListPage page;
  std::int64_t last_num = 0;
  while (s.Step()) {
    if (static_cast<int>(page.jobs.size()) == q.page_size) {
      page.next_before = last_num;
      break;
    }
    last_num = ReadJob(s, page.jobs.emplace_back());
  }
  return page;
}

std::vector<Job> JobStore::WithState(JobState state) {
  std::lock_guard lock(mutex_);
  Statement s(db_, std::string("SELECT ") + kColumns + " FROM jobs WHERE state = ? ORDER BY num");
  s.Bind(std::int64_t{state});
  std::vector<Job> jobs;
  while (s.Step()) ReadJob(s, jobs.emplace_back());
  return jobs;
}

bool JobStore::MarkLaunched(const std::string& id, const std::string& handle) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "UPDATE jobs SET handle = ? WHERE id = ? AND state = ?");
  s.Bind(handle).Bind(id).Bind(std::int64_t{crater::v1::QUEUED});
  s.Step();
  return s.Changes() == 1;
}

void JobStore::LogTransition(const std::optional<Job>& before, JobState to,
                             const std::string& reason) {
  if (!log_ || !before) return;
  log_->JobTransition(before->id(), before->owner(), crater::v1::JobKind_Name(before->kind()),
                      crater::v1::JobState_Name(before->state()), crater::v1::JobState_Name(to),
                      reason);
}

bool JobStore::MarkRunning(const std::string& id, const std::string& handle) {
  std::lock_guard lock(mutex_);
  const auto before = log_ ? FindOne(db_, "id = ?", id) : std::nullopt;
  Statement s(db_,
              "UPDATE jobs SET state = ?, start_ns = ?, handle = ? WHERE id = ? AND state = ?");
  s.Bind(std::int64_t{crater::v1::RUNNING}).Bind(NowNs()).Bind(handle);
  s.Bind(id).Bind(std::int64_t{crater::v1::QUEUED});
  s.Step();
  if (s.Changes() != 1) return false;
  LogTransition(before, crater::v1::RUNNING, "");
  return true;
}

bool JobStore::MarkResumed(const std::string& id, const std::string& handle,
                           const std::string& resumed_from) {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "UPDATE jobs SET handle = ?, resumes = resumes + 1, resumed_from = ? "
              "WHERE id = ? AND state = ?");
  s.Bind(handle).Bind(resumed_from).Bind(id).Bind(std::int64_t{crater::v1::RUNNING});
  s.Step();
  if (s.Changes() != 1) return false;
  if (log_)
    LogTransition(FindOne(db_, "id = ?", id), crater::v1::RUNNING, "resumed from " + resumed_from);
  return true;
}

bool JobStore::MarkFinished(const std::string& id, JobState state, const std::string& reason,
                            std::uint64_t last_seq, const std::string& result_sha256) {
  std::lock_guard lock(mutex_);
  const auto before = log_ ? FindOne(db_, "id = ?", id) : std::nullopt;
  Statement s(db_,
              "UPDATE jobs SET state = ?, reason = ?, finish_ns = ?, last_seq = ?, "
              "result_sha256 = ? WHERE id = ? AND state IN (?, ?)");
  s.Bind(std::int64_t{state}).Bind(reason).Bind(NowNs()).Bind(static_cast<std::int64_t>(last_seq));
  s.Bind(result_sha256);
  s.Bind(id).Bind(std::int64_t{crater::v1::QUEUED}).Bind(std::int64_t{crater::v1::RUNNING});
  s.Step();
  if (s.Changes() != 1) return false;
  LogTransition(before, state, reason);
  return true;
}

std::string JobStore::Handle(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT handle FROM jobs WHERE id = ?");
  s.Bind(id);
  return s.Step() ? s.Text(0) : "";
}

}  // namespace craterd
