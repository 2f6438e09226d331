#include "server/api/study_service.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>
#include <google/protobuf/util/type_resolver_util.h>

#include "server/api/file_stream.hpp"
#include "server/api/guarded.hpp"
#include "server/api/study_watch.hpp"
#include "server/jobs/job_id.hpp"
#include "server/jobs/request_validation.hpp"
#include "server/studies/study_access.hpp"
#include "server/studies/study_admission.hpp"
#include "server/studies/study_table.hpp"

namespace craterd {
namespace {

using crater::server::User;
using crater::v1::Study;
using grpc::Status;
using grpc::StatusCode;

// The definition as JSON with every map (Struct) in key order: protobuf's own map order is
// not stable, and idempotent resubmission compares this text. Deterministic binary sorts the
// keys, and the JSON is printed from those bytes.
std::string CanonicalJson(const google::protobuf::Message& m) {
  std::string binary;
  {
    google::protobuf::io::StringOutputStream stream(&binary);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    m.SerializeToCodedStream(&coded);
  }
  static const std::unique_ptr<google::protobuf::util::TypeResolver> resolver(
      google::protobuf::util::NewTypeResolverForDescriptorPool(
          "type.googleapis.com", google::protobuf::DescriptorPool::generated_pool()));
  std::string text;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  (void)google::protobuf::util::BinaryToJsonString(
      resolver.get(), "type.googleapis.com/" + m.GetDescriptor()->full_name(), binary, &text,
      options);
  return text;
}

Study Draft(const User& user, const crater::v1::SubmitStudyRequest& request,
            const AdmittedStudy& admitted) {
  Study study;
  study.set_id(NewJobId());
  study.set_owner(user.name());
  study.set_name(request.study().name().empty() ? "study" : request.study().name());
  study.set_state(crater::v1::QUEUED);
  *study.mutable_create_time() = google::protobuf::util::TimeUtil::GetCurrentTime();
  study.set_request_id(request.request_id());
  study.set_study_json(CanonicalJson(request.study()));
  for (const auto& name : admitted.axis_names) study.add_axis_names(name);
  study.set_points(admitted.points);
  study.set_replicas(admitted.replicas);
  study.set_members_total(static_cast<int>(admitted.members.size()));
  for (const auto& bed : admitted.bed_hashes) study.add_bed_hashes(bed);
  study.set_estimated_grain_steps(admitted.grain_steps);
  return study;
}

std::vector<MemberRecord> Records(const AdmittedStudy& admitted) {
  std::vector<MemberRecord> records;
  for (std::size_t i = 0; i < admitted.members.size(); ++i) {
    const AdmittedMember& a = admitted.members[i];
    MemberRecord r;
    r.member.set_index(static_cast<int>(i));
    r.member.set_point(a.plan.point);
    r.member.set_replica(a.plan.replica);
    r.member.set_state(crater::v1::QUEUED);
    r.member.set_bed_hash(a.bed_hash);
    r.member.mutable_parameters()->insert(a.plan.parameters.begin(), a.plan.parameters.end());
    r.member.set_seed(a.seed);
    r.member.set_impact_x_m(a.impact_x);
    r.member.set_impact_z_m(a.impact_z);
    r.spec_json = a.plan.spec_json;
    r.grains = a.grains;
    records.push_back(std::move(r));
  }
  return records;
}

}  // namespace

StudyServiceImpl::StudyServiceImpl(const crater::server::Config& config, StudyStore& studies,
                                   StudyMonitor& monitor, TaskPool& watch_pool)
    : config_(config),
      auth_(config),
      studies_(studies),
      monitor_(monitor),
      watch_pool_(watch_pool),
      heartbeat_(static_cast<std::int64_t>(config.heartbeat_seconds() * 1000.0)) {}

Status StudyServiceImpl::Caller(const grpc::ServerContextBase& context, const User** user) const {
  *user = auth_.Authenticate(context);
  if (*user) return Status::OK;
  return Status(StatusCode::UNAUTHENTICATED,
                "authorization: expected \"Bearer <token>\" of a known user");
}

Status StudyServiceImpl::VisibleStudy(const grpc::ServerContextBase& context,
                                      const std::string& study_id, const User** user,
                                      Study* study) {
  if (Status s = Caller(context, user); !s.ok()) return s;
  return craterd::VisibleStudy(studies_, **user, study_id, study);
}

Status StudyServiceImpl::Admit(const User& user, const crater::v1::SubmitStudyRequest& request,
                               Study* study) {
  if (Status s = CheckRequestId(request.request_id()); !s.ok()) return s;
  const StudyLimits limits{user.name(), user.max_study_members(), user.max_grains_per_job(),
                           user.max_study_grain_steps(), config_.max_spec_bytes()};
  AdmittedStudy admitted;
  try {
    admitted = AdmitStudy(request.study(), limits);
  } catch (const StudyError& e) {
    return Status(StatusCode::INVALID_ARGUMENT, e.what());
  }
  const Study draft = Draft(user, request, admitted);
  Study existing;
  switch (studies_.Create(draft, Records(admitted), &existing)) {
    case StudyCreateOutcome::kRequestIdConflict:
      return Status(StatusCode::ALREADY_EXISTS, "request_id: " + request.request_id() +
                                                    " was used for study " + existing.id() +
                                                    " with a different definition");
    case StudyCreateOutcome::kExisting:
      *study = existing;
      return Status::OK;
    case StudyCreateOutcome::kCreated:
      *study = draft;
      return Status::OK;
  }
  return Status::OK;
}

Status StudyServiceImpl::SubmitStudy(grpc::ServerContext* context,
                                     const crater::v1::SubmitStudyRequest* request, Study* study) {
  return Guarded([&] {
    const User* user = nullptr;
    if (Status s = Caller(*context, &user); !s.ok()) return s;
    if (Status s = Admit(*user, *request, study); !s.ok()) return s;
    monitor_.Update(study->id());  // queues the members now, so the reply lists their jobs
    const std::string id = study->id();
    return VisibleStudy(*context, id, &user, study);
  });
}

Status StudyServiceImpl::GetStudy(grpc::ServerContext* context,
                                  const crater::v1::GetStudyRequest* request, Study* study) {
  return Guarded([&] {
    const User* user = nullptr;
    if (Status s = VisibleStudy(*context, request->study_id(), &user, study); !s.ok()) return s;
    for (const MemberRecord& m : studies_.Members(study->id())) *study->add_members() = m.member;
    return Status::OK;
  });
}

Status StudyServiceImpl::ListStudies(grpc::ServerContext* context,
                                     const crater::v1::ListStudiesRequest* request,
                                     crater::v1::ListStudiesResponse* response) {
  return Guarded([&] {
    const User* user = nullptr;
    if (Status s = Caller(*context, &user); !s.ok()) return s;
    int page_size = 0;
    std::int64_t before = 0;
    if (Status s = CheckPageSize(request->page_size(), &page_size); !s.ok()) return s;
    if (Status s = ParsePageToken(request->page_token(), &before); !s.ok()) return s;
    const std::string owner =
        request->owner().empty() && !user->admin() ? user->name() : request->owner();
    if (!MayAccess(*user, owner.empty() ? user->name() : owner)) {
      return Status(StatusCode::PERMISSION_DENIED, "owner: only admins list other users' studies");
    }
    StudyPage page = studies_.List(owner, page_size, before);
    for (Study& study : page.studies) {
      AddLiveFields(studies_, study);
      *response->add_studies() = std::move(study);
    }
    if (page.next_before > 0) response->set_next_page_token(std::to_string(page.next_before));
    return Status::OK;
  });
}

grpc::ServerWriteReactor<crater::v1::WatchStudyResponse>* StudyServiceImpl::WatchStudy(
    grpc::CallbackServerContext* context, const crater::v1::WatchStudyRequest* request) {
  Study study;
  const Status opened = Guarded([&] {
    const User* user = nullptr;
    return VisibleStudy(*context, request->study_id(), &user, &study);
  });
  if (!opened.ok()) return RefusedWatch<crater::v1::WatchStudyResponse>(opened);
  return WatchStream<crater::v1::WatchStudyResponse>::Start(
      watch_pool_, std::make_unique<StudyWatch>(study, request->after_seq(), studies_,
                                                shutting_down_, heartbeat_));
}

Status StudyServiceImpl::CancelStudy(grpc::ServerContext* context,
                                     const crater::v1::CancelStudyRequest* request, Study* study) {
  return Guarded([&] {
    const User* user = nullptr;
    if (Status s = VisibleStudy(*context, request->study_id(), &user, study); !s.ok()) return s;
    if (Status s = CancelVisibleStudy(studies_, monitor_, *user, *study); !s.ok()) return s;
    const std::string id = study->id();
    return VisibleStudy(*context, id, &user, study);
  });
}

Status StudyServiceImpl::GetStudyTable(grpc::ServerContext* context,
                                       const crater::v1::GetStudyTableRequest* request,
                                       crater::v1::StudyTable* table) {
  return Guarded([&] {
    const User* user = nullptr;
    Study study;
    if (Status s = VisibleStudy(*context, request->study_id(), &user, &study); !s.ok()) return s;
    *table = BuildStudyTable(study, studies_.Members(study.id()));
    return Status::OK;
  });
}

Status StudyServiceImpl::DownloadStudy(grpc::ServerContext* context,
                                       const crater::v1::DownloadStudyRequest* request,
                                       grpc::ServerWriter<crater::v1::ResultChunk>* writer) {
  return Guarded([&] {
    const User* user = nullptr;
    Study study;
    if (Status s = VisibleStudy(*context, request->study_id(), &user, &study); !s.ok()) return s;
    using Outcome = StudyMonitor::StudyFile::Outcome;
    const StudyMonitor::StudyFile file = monitor_.FileToServe(study);
    if (file.outcome == Outcome::kNotEnded)
      return Status(StatusCode::FAILED_PRECONDITION, file.message);
    if (file.outcome == Outcome::kPackFailed) return Status(StatusCode::INTERNAL, file.message);
    return StreamFileChunks(*context, file.path, request->offset(), *writer);
  });
}

}  // namespace craterd
