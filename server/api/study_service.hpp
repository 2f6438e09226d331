// crater.v1.StudyService over the study store and monitor: authentication, access checks and
// admission here; the study logic is in study_expansion, study_admission, study_monitor and
// study_table. WatchStudy is on gRPC's callback API (a StudyWatch stream on the watch pool, no
// thread per watcher); the other methods are synchronous.
#pragma once

#include <atomic>
#include <chrono>

#include "crater/v1/study.grpc.pb.h"
#include "server/common/task_pool.hpp"
#include "server/config/craterd_config.pb.h"
#include "server/jobs/auth.hpp"
#include "server/store/study_store.hpp"
#include "server/studies/study_monitor.hpp"

namespace craterd {

class StudyServiceImpl final : public crater::v1::StudyService::WithCallbackMethod_WatchStudy<
                                   crater::v1::StudyService::Service> {
 public:
  // watch_pool runs the watch streams' steps; it must outlive the gRPC server.
  StudyServiceImpl(const crater::server::Config& config, StudyStore& studies, StudyMonitor& monitor,
                   TaskPool& watch_pool);

  // Open watch streams return UNAVAILABLE (clients resume with after_seq).
  void Shutdown() { shutting_down_ = true; }

  grpc::Status SubmitStudy(grpc::ServerContext* context,
                           const crater::v1::SubmitStudyRequest* request,
                           crater::v1::Study* study) override;
  grpc::Status GetStudy(grpc::ServerContext* context, const crater::v1::GetStudyRequest* request,
                        crater::v1::Study* study) override;
  grpc::Status ListStudies(grpc::ServerContext* context,
                           const crater::v1::ListStudiesRequest* request,
                           crater::v1::ListStudiesResponse* response) override;
  grpc::ServerWriteReactor<crater::v1::WatchStudyResponse>* WatchStudy(
      grpc::CallbackServerContext* context, const crater::v1::WatchStudyRequest* request) override;
  grpc::Status CancelStudy(grpc::ServerContext* context,
                           const crater::v1::CancelStudyRequest* request,
                           crater::v1::Study* study) override;
  grpc::Status GetStudyTable(grpc::ServerContext* context,
                             const crater::v1::GetStudyTableRequest* request,
                             crater::v1::StudyTable* table) override;
  grpc::Status DownloadStudy(grpc::ServerContext* context,
                             const crater::v1::DownloadStudyRequest* request,
                             grpc::ServerWriter<crater::v1::ResultChunk>* writer) override;

 private:
  grpc::Status Caller(const grpc::ServerContextBase& context,
                      const crater::server::User** user) const;
  // The study the caller asked for, with its counters and last_seq: INVALID_ARGUMENT,
  // NOT_FOUND or PERMISSION_DENIED as for jobs.
  grpc::Status VisibleStudy(const grpc::ServerContextBase& context, const std::string& study_id,
                            const crater::server::User** user, crater::v1::Study* study);
  grpc::Status Admit(const crater::server::User& user,
                     const crater::v1::SubmitStudyRequest& request, crater::v1::Study* study);

  const crater::server::Config& config_;
  Authenticator auth_;
  StudyStore& studies_;
  StudyMonitor& monitor_;
  TaskPool& watch_pool_;
  std::chrono::milliseconds heartbeat_;
  std::atomic<bool> shutting_down_{false};
};

}  // namespace craterd
