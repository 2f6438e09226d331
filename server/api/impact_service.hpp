// crater.v1.ImpactService over the job store, scheduler, event relay and bed catalog:
// authentication, access checks and input validation here; no job logic of its own. WatchJob is
// on gRPC's callback API (a JobWatch stream on the watch pool, no thread per watcher); the other
// methods are synchronous.
#pragma once

#include <chrono>

#include "crater/v1/service.grpc.pb.h"
#include "server/api/job_watch.hpp"
#include "server/common/task_pool.hpp"
#include "server/config/craterd_config.pb.h"
#include "server/jobs/auth.hpp"
#include "server/jobs/event_relay.hpp"
#include "server/jobs/job_layout.hpp"
#include "server/jobs/request_validation.hpp"
#include "server/jobs/scheduler.hpp"
#include "server/jobs/submission_rate.hpp"
#include "server/store/job_store.hpp"

namespace craterd {

class ImpactServiceImpl final : public crater::v1::ImpactService::WithCallbackMethod_WatchJob<
                                    crater::v1::ImpactService::Service> {
 public:
  // watch_pool runs the watch streams' steps; it must outlive the gRPC server.
  ImpactServiceImpl(const crater::server::Config& config, JobStore& store, Scheduler& scheduler,
                    EventRelay& relay, JobLayout layout, TaskPool& watch_pool);

  grpc::Status SubmitImpact(grpc::ServerContext* context,
                            const crater::v1::SubmitImpactRequest* request,
                            crater::v1::Job* job) override;
  grpc::Status GetJob(grpc::ServerContext* context, const crater::v1::GetJobRequest* request,
                      crater::v1::Job* job) override;
  grpc::Status ListJobs(grpc::ServerContext* context, const crater::v1::ListJobsRequest* request,
                        crater::v1::ListJobsResponse* response) override;
  grpc::ServerWriteReactor<crater::v1::WatchJobResponse>* WatchJob(
      grpc::CallbackServerContext* context, const crater::v1::WatchJobRequest* request) override;
  grpc::Status CancelJob(grpc::ServerContext* context, const crater::v1::CancelJobRequest* request,
                         crater::v1::Job* job) override;
  grpc::Status GetResult(grpc::ServerContext* context, const crater::v1::GetResultRequest* request,
                         crater::v1::RunSummary* summary) override;
  grpc::Status DownloadResult(grpc::ServerContext* context,
                              const crater::v1::DownloadResultRequest* request,
                              grpc::ServerWriter<crater::v1::ResultChunk>* writer) override;
  grpc::Status PrepareBed(grpc::ServerContext* context,
                          const crater::v1::PrepareBedRequest* request,
                          crater::v1::Job* job) override;
  grpc::Status ListBeds(grpc::ServerContext* context, const crater::v1::ListBedsRequest* request,
                        crater::v1::ListBedsResponse* response) override;

 private:
  // The caller, or UNAUTHENTICATED.
  grpc::Status Caller(const grpc::ServerContextBase& context,
                      const crater::server::User** user) const;
  // The job the caller asked for: INVALID_ARGUMENT for a malformed id, NOT_FOUND, or
  // PERMISSION_DENIED for another user's job.
  grpc::Status VisibleJob(const grpc::ServerContextBase& context, const std::string& job_id,
                          const crater::server::User** user, crater::v1::Job* job);
  // SubmitImpact and PrepareBed: the same checks, limits and idempotency for both kinds.
  // The rate limits and the spec's admission (request_validation.hpp).
  grpc::Status Admit(const crater::server::User& user, const std::string& spec_json,
                     const std::string& request_id, AdmittedSpec* admitted);
  grpc::Status CreateJob(grpc::ServerContext& context, crater::v1::JobKind kind,
                         const std::string& spec_json, const std::string& request_id,
                         crater::v1::Job* job);
  // WatchJob's checks (the caller, the job, after_seq); the stream's source when they pass.
  grpc::Status OpenWatch(const grpc::ServerContextBase& context,
                         const crater::v1::WatchJobRequest& request,
                         std::unique_ptr<JobWatch>* watch);
  // last_seq (and a terminal state the scheduler has not settled yet) of a job still being
  // written come from its log, not the store.
  void FillFromLog(crater::v1::Job& job) const;

  const crater::server::Config& config_;
  Authenticator auth_;
  JobStore& store_;
  Scheduler& scheduler_;
  EventRelay& relay_;
  JobLayout layout_;
  TaskPool& watch_pool_;
  std::chrono::milliseconds heartbeat_;
  // A user may have this many refused submissions per accepted one of the per-minute limit.
  static constexpr int kRefusalsPerSubmission = 10;
  SubmissionRate accepted_;
  SubmissionRate refused_;
};

}  // namespace craterd
