#include "server/store/study_store.hpp"

#include <google/protobuf/util/time_util.h>

#include <chrono>

#include "server/common/job_state.hpp"

namespace craterd {
namespace {

using crater::v1::Study;
using crater::v1::StudyEvent;

// The protobuf blobs keep the schema small: a study's and a member's fields change together
// and are never queried by SQL, except the few columns below.
constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS studies (
  num INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  owner TEXT NOT NULL,
  request_id TEXT NOT NULL DEFAULT '',
  ended INTEGER NOT NULL DEFAULT 0,
  cancelled_by TEXT NOT NULL DEFAULT '',
  study BLOB NOT NULL  -- crater.v1.Study without counters and members
);
CREATE UNIQUE INDEX IF NOT EXISTS studies_request ON studies(owner, request_id) WHERE request_id <> '';
CREATE TABLE IF NOT EXISTS study_members (
  study_id TEXT NOT NULL,
  idx INTEGER NOT NULL,
  member BLOB NOT NULL,  -- crater.v1.StudyMember
  spec_json TEXT NOT NULL,
  grains INTEGER NOT NULL,
  summary BLOB,          -- crater.v1.RunSummary once SUCCEEDED
  PRIMARY KEY (study_id, idx)
);
CREATE TABLE IF NOT EXISTS study_events (
  study_id TEXT NOT NULL,
  seq INTEGER NOT NULL,
  event BLOB NOT NULL,  -- crater.v1.StudyEvent
  PRIMARY KEY (study_id, seq)
);
)sql";

template <class Message>
Message Parsed(const std::string& bytes) {
  Message m;
  if (!m.ParseFromString(bytes)) throw StoreError("studies: a stored record does not parse");
  return m;
}

}  // namespace

StudyStore::StudyStore(const std::filesystem::path& path) : db_(path, "sqlite (studies): ") {
  db_.Execute(kSchema);
}

StudyStore::~StudyStore() = default;

StudyCreateOutcome StudyStore::Create(const Study& study, const std::vector<MemberRecord>& members,
                                      Study* existing) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!study.request_id().empty()) {
    Statement find(db_, "SELECT study FROM studies WHERE owner = ? AND request_id = ?");
    find.Bind(study.owner()).Bind(study.request_id());
    if (find.Step()) {
      *existing = Parsed<Study>(find.Bytes(0));
      return existing->study_json() == study.study_json() ? StudyCreateOutcome::kExisting
                                                          : StudyCreateOutcome::kRequestIdConflict;
    }
  }
  Statement insert(db_, "INSERT INTO studies (id, owner, request_id, study) VALUES (?, ?, ?, ?)");
  insert.Bind(study.id())
      .Bind(study.owner())
      .Bind(study.request_id())
      .BindBlob(study.SerializeAsString())
      .Step();
  for (const MemberRecord& m : members) {
    Statement row(db_,
                  "INSERT INTO study_members (study_id, idx, member, spec_json, grains) VALUES (?, "
                  "?, ?, ?, ?)");
    row.Bind(study.id())
        .Bind(std::int64_t{m.member.index()})
        .BindBlob(m.member.SerializeAsString());
    row.Bind(m.spec_json).Bind(m.grains).Step();
  }
  StudyEvent queued;
  queued.mutable_state()->set_state(crater::v1::QUEUED);
  std::vector<StudyEvent> events{queued};
  AppendLocked(study.id(), events);
  tx.Commit();
  if (log_) log_->StudyTransition(study.id(), study.owner(), "", "QUEUED", "");
  return StudyCreateOutcome::kCreated;
}

std::optional<Study> StudyStore::Get(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT study FROM studies WHERE id = ?");
  s.Bind(id);
  if (!s.Step()) return std::nullopt;
  return Parsed<Study>(s.Bytes(0));
}

std::vector<MemberRecord> StudyStore::Members(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "SELECT member, spec_json, grains, summary FROM study_members WHERE study_id = ? "
              "ORDER BY idx");
  s.Bind(id);
  std::vector<MemberRecord> members;
  while (s.Step()) {
    MemberRecord m;
    m.member = Parsed<crater::v1::StudyMember>(s.Bytes(0));
    m.spec_json = s.Bytes(1);
    m.grains = s.Int(2);
    if (!s.IsNull(3)) m.summary = Parsed<crater::v1::RunSummary>(s.Bytes(3));
    members.push_back(std::move(m));
  }
  return members;
}

StudyPage StudyStore::List(const std::string& owner, int page_size, std::int64_t before) {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "SELECT study, num FROM studies WHERE (? = '' OR owner = ?) AND (? = 0 OR num < ?) "
              "ORDER BY num DESC LIMIT ?");
  s.Bind(owner).Bind(owner).Bind(before).Bind(before).Bind(std::int64_t{page_size} + 1);
  StudyPage page;
  std::int64_t last = 0;
  while (s.Step()) {
    if (static_cast<int>(page.studies.size()) == page_size) {
      page.next_before = last;
      break;
    }
    page.studies.push_back(Parsed<Study>(s.Bytes(0)));
    last = s.Int(1);
  }
  return page;
}

std::vector<std::string> StudyStore::Unfinished() {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT study FROM studies WHERE ended = 0 ORDER BY num");
  std::vector<std::string> ids;
  while (s.Step()) ids.push_back(Parsed<Study>(s.Bytes(0)).id());
  return ids;
}

void StudyStore::SetMemberJob(const std::string& study_id, int index, const std::string& job_id) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Statement read(db_, "SELECT member FROM study_members WHERE study_id = ? AND idx = ?");
  read.Bind(study_id).Bind(std::int64_t{index});
  if (!read.Step())
    throw StoreError("studies: no member " + std::to_string(index) + " of " + study_id);
  auto member = Parsed<crater::v1::StudyMember>(read.Bytes(0));
  member.set_job_id(job_id);
  Statement write(db_, "UPDATE study_members SET member = ? WHERE study_id = ? AND idx = ?");
  write.BindBlob(member.SerializeAsString()).Bind(study_id).Bind(std::int64_t{index}).Step();
  tx.Commit();
}

void StudyStore::RecordMember(const std::string& study_id, const MemberRecord& m,
                              std::vector<StudyEvent> events) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Statement write(
      db_, "UPDATE study_members SET member = ?, summary = ? WHERE study_id = ? AND idx = ?");
  write.BindBlob(m.member.SerializeAsString());
  if (m.summary) {
    write.BindBlob(m.summary->SerializeAsString());
  } else {
    write.BindNull();
  }
  write.Bind(study_id).Bind(std::int64_t{m.member.index()}).Step();
  AppendLocked(study_id, events);
  tx.Commit();
}

void StudyStore::SetState(const std::string& study_id, crater::v1::JobState state,
                          const std::string& reason) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Statement read(db_, "SELECT study FROM studies WHERE id = ?");
  read.Bind(study_id);
  if (!read.Step()) throw StoreError("studies: no study " + study_id);
  Study study = Parsed<Study>(read.Bytes(0));
  const crater::v1::JobState before = study.state();
  study.set_state(state);
  study.set_reason(reason);
  if (Ended(state))
    *study.mutable_finish_time() = google::protobuf::util::TimeUtil::GetCurrentTime();
  Statement write(db_, "UPDATE studies SET study = ?, ended = ? WHERE id = ?");
  write.BindBlob(study.SerializeAsString())
      .Bind(std::int64_t{Ended(state) ? 1 : 0})
      .Bind(study_id)
      .Step();
  StudyEvent event;
  event.mutable_state()->set_state(state);
  event.mutable_state()->set_reason(reason);
  std::vector<StudyEvent> events{event};
  AppendLocked(study_id, events);
  tx.Commit();
  if (log_) {
    log_->StudyTransition(study_id, study.owner(), crater::v1::JobState_Name(before),
                          crater::v1::JobState_Name(state), reason);
  }
}

bool StudyStore::RequestCancel(const std::string& study_id, const std::string& by) {
  std::lock_guard lock(mutex_);
  Statement s(
      db_, "UPDATE studies SET cancelled_by = ? WHERE id = ? AND ended = 0 AND cancelled_by = ''");
  s.Bind(by).Bind(study_id).Step();
  return s.Changes() > 0;
}

std::string StudyStore::CancelledBy(const std::string& study_id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT cancelled_by FROM studies WHERE id = ?");
  s.Bind(study_id);
  return s.Step() ? s.Bytes(0) : "";
}

std::vector<StudyEvent> StudyStore::EventsAfter(const std::string& study_id,
                                                std::uint64_t after_seq) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT event FROM study_events WHERE study_id = ? AND seq > ? ORDER BY seq");
  s.Bind(study_id).Bind(static_cast<std::int64_t>(after_seq));
  std::vector<StudyEvent> events;
  while (s.Step()) events.push_back(Parsed<StudyEvent>(s.Bytes(0)));
  return events;
}

std::uint64_t StudyStore::LastSeq(const std::string& study_id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT COALESCE(MAX(seq), 0) FROM study_events WHERE study_id = ?");
  s.Bind(study_id);
  return s.Step() ? static_cast<std::uint64_t>(s.Int(0)) : 0;
}

void StudyStore::AppendLocked(const std::string& study_id, std::vector<StudyEvent>& events) {
  Statement last(db_, "SELECT COALESCE(MAX(seq), 0) FROM study_events WHERE study_id = ?");
  last.Bind(study_id);
  std::int64_t seq = last.Step() ? last.Int(0) : 0;
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  for (StudyEvent& e : events) {
    e.set_seq(static_cast<std::uint64_t>(++seq));
    e.set_unix_time_s(now);
    Statement insert(db_, "INSERT INTO study_events (study_id, seq, event) VALUES (?, ?, ?)");
    insert.Bind(study_id).Bind(seq).BindBlob(e.SerializeAsString()).Step();
  }
}

}  // namespace craterd
