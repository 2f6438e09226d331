// The study store: studies, their members and each study's event log in SQLite
// (<data_dir>/studies.sqlite, beside the job store), so that studies and their tables survive
// a daemon restart. Member jobs live in the job store; a member row holds its job's id once it
// is queued. One connection behind a mutex; every change that must not be half-done (a study
// with its members; a member's new state with its events) is one transaction.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "crater/v1/study.pb.h"
#include "server/common/service_log.hpp"
#include "server/store/sqlite_database.hpp"

namespace craterd {

struct MemberRecord {
  crater::v1::StudyMember member;  // index, point, replica, job id, state, parameters, ...
  std::string spec_json;
  std::int64_t grains = 0;
  std::optional<crater::v1::RunSummary> summary;  // once the member SUCCEEDED
};

enum class StudyCreateOutcome { kCreated, kExisting, kRequestIdConflict };

struct StudyPage {
  std::vector<crater::v1::Study> studies;
  std::int64_t next_before = 0;  // 0 on the last page
};

class StudyStore {
 public:
  explicit StudyStore(const std::filesystem::path& path);
  ~StudyStore();
  StudyStore(const StudyStore&) = delete;
  StudyStore& operator=(const StudyStore&) = delete;

  // Inserts the study (its stored fields: no counters, no members) with its members, unless the
  // owner already has a study with its request_id: then *existing is that study, and the
  // outcome says whether its definition is the same.
  StudyCreateOutcome Create(const crater::v1::Study& study,
                            const std::vector<MemberRecord>& members, crater::v1::Study* existing);
  std::optional<crater::v1::Study> Get(const std::string& id);
  std::vector<MemberRecord> Members(const std::string& id);
  // Newest first; owner "" = everyone's.
  StudyPage List(const std::string& owner, int page_size, std::int64_t before);
  // Ids of studies that have not ended, oldest first.
  std::vector<std::string> Unfinished();

  void SetMemberJob(const std::string& study_id, int index, const std::string& job_id);
  // The member's new state (and summary), and the events that tell it, in one transaction.
  void RecordMember(const std::string& study_id, const MemberRecord& member,
                    std::vector<crater::v1::StudyEvent> events);
  // The study's new state (ended ones get their finish time) and its event.
  void SetState(const std::string& study_id, crater::v1::JobState state, const std::string& reason);
  // Marks the study cancelled by `by`; false when it had ended already.
  bool RequestCancel(const std::string& study_id, const std::string& by);
  // "" unless a cancel was asked for: who asked.
  std::string CancelledBy(const std::string& study_id);

  std::vector<crater::v1::StudyEvent> EventsAfter(const std::string& study_id,
                                                  std::uint64_t after_seq);
  std::uint64_t LastSeq(const std::string& study_id);

  // Every study's creation and state change from now on is also a line of `log`'s structured
  // log (docs/operations.md); nullptr: none.
  void SetLog(ServiceLog* log) { log_ = log; }

 private:
  // Appends events with the next seqs; the caller holds mutex_ inside a transaction.
  void AppendLocked(const std::string& study_id, std::vector<crater::v1::StudyEvent>& events);

  std::mutex mutex_;
  Database db_;
  ServiceLog* log_ = nullptr;
};

}  // namespace craterd
