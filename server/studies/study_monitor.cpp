#include "server/studies/study_monitor.hpp"

#include <climits>

#include "server/common/job_state.hpp"
#include "server/jobs/job_intake.hpp"
#include "server/jobs/run_summary.hpp"
#include "server/studies/study_pack.hpp"
#include "server/studies/study_table.hpp"

namespace craterd {
namespace {

using crater::v1::JobState;

// The study's state from its members': ended when all have; RUNNING once any has started.
std::pair<JobState, std::string> StudyState(const std::vector<MemberRecord>& members,
                                            const std::string& cancelled_by) {
  int ended = 0, failed = 0, cancelled = 0, started = 0;
  for (const MemberRecord& m : members) {
    const JobState s = m.member.state();
    ended += Ended(s);
    failed += s == crater::v1::FAILED;
    cancelled += s == crater::v1::CANCELLED;
    started += s != crater::v1::QUEUED && s != crater::v1::JOB_STATE_UNSPECIFIED;
  }
  const std::string of = " of " + std::to_string(members.size()) + " members";
  if (ended < static_cast<int>(members.size())) {
    return {started > 0 ? crater::v1::RUNNING : crater::v1::QUEUED, ""};
  }
  if (!cancelled_by.empty()) return {crater::v1::CANCELLED, "cancelled by " + cancelled_by};
  if (failed > 0) return {crater::v1::FAILED, std::to_string(failed) + of + " failed"};
  if (cancelled > 0)
    return {crater::v1::CANCELLED, std::to_string(cancelled) + of + " were cancelled"};
  return {crater::v1::SUCCEEDED, ""};
}

}  // namespace

StudyMonitor::StudyMonitor(StudyStore& studies, JobStore& jobs, Scheduler& scheduler,
                           JobLayout layout, std::filesystem::path packer,
                           std::chrono::milliseconds poll_interval)
    : studies_(studies),
      jobs_(jobs),
      scheduler_(scheduler),
      layout_(std::move(layout)),
      packer_(std::move(packer)),
      thread_(poll_interval) {}

StudyMonitor::~StudyMonitor() { Stop(); }

void StudyMonitor::Start() {
  thread_.Start([this] { Run(); });
}

void StudyMonitor::Stop() { thread_.Stop(); }

void StudyMonitor::Wake() { thread_.Wake(); }

// One round of the thread.
void StudyMonitor::Run() {
  try {
    for (const std::string& id : studies_.Unfinished()) Update(id);
  } catch (const std::exception&) {
    // A store or file error must not end the monitor; the next round retries.
  }
}

void StudyMonitor::Update(const std::string& study_id) {
  std::lock_guard lock(update_mutex_);
  const auto study = studies_.Get(study_id);
  if (!study || Ended(study->state())) return;
  std::vector<MemberRecord> members = studies_.Members(study_id);
  const std::string cancelled_by = studies_.CancelledBy(study_id);
  if (cancelled_by.empty()) QueueMissing(study_id, study->owner(), members);
  if (!cancelled_by.empty()) CancelMembers(study_id, cancelled_by, members);
  Follow(study_id, members);
  Settle(*study, members);
}

void StudyMonitor::QueueMissing(const std::string& study_id, const std::string& owner,
                                std::vector<MemberRecord>& members) {
  bool queued = false;
  for (MemberRecord& m : members) {
    if (!m.member.job_id().empty()) continue;
    m.member.set_job_id(QueueMember(study_id, owner, m));
    studies_.SetMemberJob(study_id, m.member.index(), m.member.job_id());
    queued = true;
  }
  if (queued) scheduler_.Wake();
}

// Through QueueJob, as SubmitImpact: the files before the row, a duplicate's files removed
// again. The study's admission stands for the per-job limit.
std::string StudyMonitor::QueueMember(const std::string& study_id, const std::string& owner,
                                      const MemberRecord& m) {
  crater::v1::Job draft;
  draft.set_owner(owner);
  draft.set_kind(crater::v1::IMPACT);
  draft.set_request_id("study-" + study_id + "-" + std::to_string(m.member.index()));
  draft.set_spec_json(m.spec_json);
  draft.set_grains(m.grains);
  draft.set_bed_hash(m.member.bed_hash());
  const CreateResult result = QueueJob(jobs_, layout_, std::move(draft), INT_MAX);
  if (result.outcome == CreateOutcome::kRequestIdConflict ||
      result.outcome == CreateOutcome::kTooManyActive) {
    throw StoreError("study " + study_id + ": cannot queue member " +
                     std::to_string(m.member.index()));
  }
  return result.job.id();
}

// Members with a job are cancelled through the scheduler (Follow then records their end); a
// member that never got a job (the daemon died before queueing it) ends CANCELLED here.
void StudyMonitor::CancelMembers(const std::string& study_id, const std::string& by,
                                 std::vector<MemberRecord>& members) {
  for (MemberRecord& m : members) {
    if (Ended(m.member.state())) continue;
    if (!m.member.job_id().empty()) {
      scheduler_.Cancel(m.member.job_id(), by);
      continue;
    }
    m.member.set_state(crater::v1::CANCELLED);
    m.member.set_reason("cancelled by " + by + " before it was queued");
    std::vector<crater::v1::StudyEvent> events(1);
    *events[0].mutable_member() = m.member;
    studies_.RecordMember(study_id, m, std::move(events));
  }
}

void StudyMonitor::Follow(const std::string& study_id, std::vector<MemberRecord>& members) {
  for (MemberRecord& m : members) {
    if (m.member.job_id().empty() || Ended(m.member.state())) continue;
    const auto job = jobs_.Get(m.member.job_id());
    if (!job || job->state() == m.member.state()) continue;
    m.member.set_state(job->state());
    m.member.set_reason(job->reason());
    std::vector<crater::v1::StudyEvent> events(1);
    *events[0].mutable_member() = m.member;
    if (job->state() == crater::v1::SUCCEEDED) {
      m.summary = ReadRunSummary(layout_.summary(job->id()));
      auto* row = events.emplace_back().mutable_row();
      *row->mutable_member() = m.member;
      if (m.summary) *row->mutable_summary() = *m.summary;
    }
    studies_.RecordMember(study_id, m, std::move(events));
  }
}

void StudyMonitor::Settle(const crater::v1::Study& study,
                          const std::vector<MemberRecord>& members) {
  const auto [state, reason] = StudyState(members, studies_.CancelledBy(study.id()));
  if (state == study.state()) return;
  // The file first, so that a watcher told the study ended can download it at once; a failed
  // pack is retried by DownloadStudy.
  std::string ignored;
  if (Ended(state)) Pack(study.id(), &ignored);
  studies_.SetState(study.id(), state, reason);
}

StudyMonitor::StudyFile StudyMonitor::FileToServe(const crater::v1::Study& study) {
  if (!Ended(study.state())) {
    return {StudyFile::Outcome::kNotEnded,
            {},
            "study " + study.id() + " is " + crater::v1::JobState_Name(study.state()) +
                "; its file is made when it has ended"};
  }
  std::filesystem::path path = layout_.study_h5(study.id());
  std::string error;
  if (!std::filesystem::exists(path) && !Pack(study.id(), &error))
    return {StudyFile::Outcome::kPackFailed,
            {},
            "study " + study.id() + ": crater-study-pack failed: " + error};
  return {StudyFile::Outcome::kReady, std::move(path), ""};
}

bool StudyMonitor::Pack(const std::string& study_id, std::string* error) {
  std::lock_guard lock(pack_mutex_);
  const auto study = studies_.Get(study_id);
  if (!study) return false;
  return PackStudy(packer_, layout_, *study, BuildStudyTable(*study, studies_.Members(study_id)),
                   error);
}

}  // namespace craterd
