#include "server/api/impact_service.hpp"

#include <optional>

#include "crater/spec/event_log.hpp"
#include "server/api/file_stream.hpp"
#include "server/api/guarded.hpp"
#include "server/common/job_state.hpp"
#include "server/jobs/bed_catalog.hpp"
#include "server/jobs/job_access.hpp"
#include "server/jobs/job_intake.hpp"
#include "server/jobs/log_state.hpp"
#include "server/jobs/request_validation.hpp"
#include "server/jobs/result_integrity.hpp"
#include "server/jobs/run_summary.hpp"

namespace craterd {
namespace {

using crater::server::User;
using crater::v1::Job;
using grpc::Status;
using grpc::StatusCode;

Status NotSucceeded(const Job& job) {
  return Status(
      StatusCode::FAILED_PRECONDITION,
      "job " + job.id() + " is " + crater::v1::JobState_Name(job.state()) + ", not SUCCEEDED");
}

// Why GetResult/DownloadResult have nothing: only a SUCCEEDED impact has a result.
Status NoResult(const Job& job) {
  if (job.kind() == crater::v1::BED) {
    return Status(StatusCode::FAILED_PRECONDITION,
                  "job " + job.id() + " is a BED job: it prepares bed " + job.bed_hash() +
                      " and has no result (see ListBeds)");
  }
  return NotSucceeded(job);
}

}  // namespace

ImpactServiceImpl::ImpactServiceImpl(const crater::server::Config& config, JobStore& store,
                                     Scheduler& scheduler, EventRelay& relay, JobLayout layout,
                                     TaskPool& watch_pool)
    : config_(config),
      auth_(config),
      store_(store),
      scheduler_(scheduler),
      relay_(relay),
      layout_(std::move(layout)),
      watch_pool_(watch_pool),
      heartbeat_(static_cast<std::int64_t>(config.heartbeat_seconds() * 1000.0)) {}

Status ImpactServiceImpl::Caller(const grpc::ServerContextBase& context, const User** user) const {
  *user = auth_.Authenticate(context);
  if (*user) return Status::OK;
  return Status(StatusCode::UNAUTHENTICATED,
                "authorization: expected \"Bearer <token>\" of a known user");
}

Status ImpactServiceImpl::VisibleJob(const grpc::ServerContextBase& context,
                                     const std::string& job_id, const User** user, Job* job) {
  if (Status s = Caller(context, user); !s.ok()) return s;
  if (Status s = VisibleStoredJob(store_, **user, job_id, job); !s.ok()) return s;
  FillFromLog(*job);
  return Status::OK;
}

void ImpactServiceImpl::FillFromLog(Job& job) const {
  if (Ended(job.state())) return;
  std::optional<crater::v1::JobEvent> last;
  try {
    last = crater::last_event(layout_.events(job.id()));
  } catch (const crater::EventLogError&) {
    return;  // a damaged log: the store's row is all there is (WatchJob says what is damaged)
  }
  job.set_last_seq(last ? last->seq() : 0);
  // The solver's terminal event is the truth even before the scheduler noticed its exit.
  if (last && crater::is_terminal(*last)) ShowTerminalEvent(*last, job);
}

Status ImpactServiceImpl::SubmitImpact(grpc::ServerContext* context,
                                       const crater::v1::SubmitImpactRequest* request, Job* job) {
  return Guarded([&] {
    return CreateJob(*context, crater::v1::IMPACT, request->spec_json(), request->request_id(),
                     job);
  });
}

Status ImpactServiceImpl::PrepareBed(grpc::ServerContext* context,
                                     const crater::v1::PrepareBedRequest* request, Job* job) {
  return Guarded([&] {
    return CreateJob(*context, crater::v1::BED, request->spec_json(), request->request_id(), job);
  });
}

Status ImpactServiceImpl::ListBeds(grpc::ServerContext* context, const crater::v1::ListBedsRequest*,
                                   crater::v1::ListBedsResponse* response) {
  return Guarded([&] {
    const User* user = nullptr;
    if (Status s = Caller(*context, &user); !s.ok()) return s;
    for (auto& bed : ListPreparedBeds(config_.bed_cache_dir()))
      *response->add_beds() = std::move(bed);
    return Status::OK;
  });
}

// Accepted and refused submissions are counted apart: refusals cost no solver time and have
// their own, higher limit, so a user fixing typos is not locked out of submitting.
Status ImpactServiceImpl::Admit(const User& user, const std::string& spec_json,
                                const std::string& request_id, AdmittedSpec* admitted) {
  const int limit = user.max_submissions_per_minute();
  const int refusal_limit = kRefusalsPerSubmission * limit;
  if (!refused_.HasRoom(user.name(), refusal_limit)) {
    return Status(StatusCode::RESOURCE_EXHAUSTED,
                  "submissions: " + std::to_string(refusal_limit) +
                      " refused submissions in the last minute for user " + user.name() +
                      " (at most " + std::to_string(refusal_limit) + " per minute); retry later");
  }
  const auto too_many = [&] {
    return Status(StatusCode::RESOURCE_EXHAUSTED, "submissions: at most " + std::to_string(limit) +
                                                      " per minute for user " + user.name() +
                                                      "; retry later");
  };
  if (!accepted_.HasRoom(user.name(), limit)) return too_many();
  Status s = CheckRequestId(request_id);
  if (s.ok()) s = AdmitSpec(spec_json, user, config_.max_spec_bytes(), admitted);
  if (!s.ok()) {
    refused_.Allow(user.name(), refusal_limit);
    return s;
  }
  return accepted_.Allow(user.name(), limit) ? Status::OK : too_many();
}

// The job enters through QueueJob (job_intake.hpp), as a study's members do.
Status ImpactServiceImpl::CreateJob(grpc::ServerContext& context, crater::v1::JobKind kind,
                                    const std::string& spec_json, const std::string& request_id,
                                    Job* job) {
  const User* caller = nullptr;
  if (Status s = Caller(context, &caller); !s.ok()) return s;
  const User& user = *caller;
  if (const DiskSpace* disk = scheduler_.disk(); disk && disk->Low()) {
    return Status(StatusCode::RESOURCE_EXHAUSTED,
                  disk->Describe() + ": no job is accepted until there is room");
  }
  AdmittedSpec admitted;
  if (Status s = Admit(user, spec_json, request_id, &admitted); !s.ok()) return s;
  Job draft;
  draft.set_owner(user.name());
  draft.set_kind(kind);
  draft.set_request_id(request_id);
  draft.set_spec_json(spec_json);
  draft.set_grains(admitted.grains);
  draft.set_bed_hash(admitted.bed_hash);
  CreateResult result = QueueJob(store_, layout_, std::move(draft), user.max_active_jobs());
  switch (result.outcome) {
    case CreateOutcome::kRequestIdConflict:
      return Status(StatusCode::ALREADY_EXISTS, "request_id: " + request_id + " was used for job " +
                                                    result.job.id() +
                                                    " with a different spec or kind");
    case CreateOutcome::kTooManyActive:
      return Status(StatusCode::RESOURCE_EXHAUSTED, "user " + user.name() + " already has " +
                                                        std::to_string(user.max_active_jobs()) +
                                                        " queued or running jobs");
    case CreateOutcome::kCreated:
      scheduler_.Wake();
      break;
    case CreateOutcome::kExisting:
      break;
  }
  *job = std::move(result.job);
  FillFromLog(*job);
  return Status::OK;
}

Status ImpactServiceImpl::GetJob(grpc::ServerContext* context,
                                 const crater::v1::GetJobRequest* request, Job* job) {
  return Guarded([&] {
    const User* user = nullptr;
    return VisibleJob(*context, request->job_id(), &user, job);
  });
}

Status ImpactServiceImpl::ListJobs(grpc::ServerContext* context,
                                   const crater::v1::ListJobsRequest* request,
                                   crater::v1::ListJobsResponse* response) {
  return Guarded([&] {
    const User* user = nullptr;
    if (Status s = Caller(*context, &user); !s.ok()) return s;
    ListQuery query;
    if (Status s = CheckPageSize(request->page_size(), &query.page_size); !s.ok()) return s;
    if (Status s = ParsePageToken(request->page_token(), &query.before); !s.ok()) return s;
    if (!crater::v1::JobState_IsValid(request->state())) {
      return Status(StatusCode::INVALID_ARGUMENT, "state: unknown job state");
    }
    query.state = request->state();
    // A job's end is in its log a moment before the scheduler settles it in the store: ask the
    // store for the active jobs too, and filter on the state each returned job shows.
    query.or_active = Ended(request->state());
    query.owner = request->owner().empty() && !user->admin() ? user->name() : request->owner();
    if (!MayAccess(*user, query.owner.empty() ? user->name() : query.owner)) {
      return Status(StatusCode::PERMISSION_DENIED, "owner: only admins list other users' jobs");
    }
    ListPage page = store_.List(query);
    for (auto& job : page.jobs) {
      FillFromLog(job);
      if (request->state() != crater::v1::JOB_STATE_UNSPECIFIED && job.state() != request->state())
        continue;
      *response->add_jobs() = std::move(job);
    }
    if (page.next_before > 0) response->set_next_page_token(std::to_string(page.next_before));
    return Status::OK;
  });
}

grpc::ServerWriteReactor<crater::v1::WatchJobResponse>* ImpactServiceImpl::WatchJob(
    grpc::CallbackServerContext* context, const crater::v1::WatchJobRequest* request) {
  std::unique_ptr<JobWatch> watch;
  const Status opened = Guarded([&] { return OpenWatch(*context, *request, &watch); });
  if (!opened.ok()) return RefusedWatch<crater::v1::WatchJobResponse>(opened);
  return WatchStream<crater::v1::WatchJobResponse>::Start(watch_pool_, std::move(watch));
}

Status ImpactServiceImpl::OpenWatch(const grpc::ServerContextBase& context,
                                    const crater::v1::WatchJobRequest& request,
                                    std::unique_ptr<JobWatch>* watch) {
  const User* user = nullptr;
  Job job;
  if (Status s = VisibleJob(context, request.job_id(), &user, &job); !s.ok()) return s;
  try {
    const auto newest = crater::last_event(layout_.events(job.id()));
    if (Status s = CheckAfterSeq(request.after_seq(), newest ? newest->seq() : 0); !s.ok())
      return s;
  } catch (const crater::EventLogError& e) {
    return DamagedLog(job.id(), e);
  }
  *watch = std::make_unique<JobWatch>(job, request.after_seq(), store_, relay_,
                                      layout_.events(job.id()), heartbeat_);
  return Status::OK;
}

Status ImpactServiceImpl::CancelJob(grpc::ServerContext* context,
                                    const crater::v1::CancelJobRequest* request, Job* job) {
  return Guarded([&] {
    const User* user = nullptr;
    if (Status s = VisibleJob(*context, request->job_id(), &user, job); !s.ok()) return s;
    switch (scheduler_.Cancel(job->id(), user->name())) {
      case CancelOutcome::kAlreadyEnded:
        return Status(StatusCode::FAILED_PRECONDITION, "job " + job->id() + " has already ended (" +
                                                           crater::v1::JobState_Name(job->state()) +
                                                           ")");
      case CancelOutcome::kNotFound:
        return Status(StatusCode::NOT_FOUND, "job_id: no job " + job->id());
      case CancelOutcome::kCancelled:
      case CancelOutcome::kStopping:
        break;
    }
    // RUNNING jobs are still stopping: the caller watches for the CANCELLED event.
    if (auto current = store_.Get(job->id())) *job = std::move(*current);
    FillFromLog(*job);
    return Status::OK;
  });
}

Status ImpactServiceImpl::GetResult(grpc::ServerContext* context,
                                    const crater::v1::GetResultRequest* request,
                                    crater::v1::RunSummary* summary) {
  return Guarded([&] {
    const User* user = nullptr;
    Job job;
    if (Status s = VisibleJob(*context, request->job_id(), &user, &job); !s.ok()) return s;
    if (job.kind() == crater::v1::BED || job.state() != crater::v1::SUCCEEDED) return NoResult(job);
    auto read = ReadRunSummary(layout_.summary(job.id()));
    if (!read) {
      return Status(StatusCode::DATA_LOSS,
                    "summary.json of job " + job.id() + " is missing or unreadable");
    }
    *summary = std::move(*read);
    return Status::OK;
  });
}

Status ImpactServiceImpl::DownloadResult(grpc::ServerContext* context,
                                         const crater::v1::DownloadResultRequest* request,
                                         grpc::ServerWriter<crater::v1::ResultChunk>* writer) {
  return Guarded([&] {
    const User* user = nullptr;
    Job job;
    if (Status s = VisibleJob(*context, request->job_id(), &user, &job); !s.ok()) return s;
    if (!crater::v1::DownloadResultRequest::File_IsValid(request->file())) {
      return Status(StatusCode::INVALID_ARGUMENT, "file: unknown result file");
    }
    if (job.kind() == crater::v1::BED || job.state() != crater::v1::SUCCEEDED) return NoResult(job);
    if (request->file() == crater::v1::DownloadResultRequest::RESULT_XMF)
      return StreamFileChunks(*context, layout_.result_xmf(job.id()), request->offset(), *writer);
    // The stored checksum, as the store has it now (VisibleJob's state may be ahead of it).
    const auto stored = store_.Get(job.id());
    const bool settled = stored && Ended(stored->state());
    if (stored) job.set_result_sha256(stored->result_sha256());
    return StreamFileChunks(*context, layout_.result_h5(job.id()), request->offset(), *writer,
                            [&](const std::string& sha256) {
                              const std::string damage = ResultDamage(job, sha256, settled);
                              return damage.empty() ? Status::OK
                                                    : Status(StatusCode::DATA_LOSS, damage);
                            });
  });
}

}  // namespace craterd
