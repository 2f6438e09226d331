#include "server/jobs/request_validation.hpp"

#include <charconv>
#include <regex>

#include "crater/run_plan.hpp"
#include "crater/spec/spec_adapter.hpp"
#include "server/jobs/job_id.hpp"

namespace craterd {
namespace {

grpc::Status Invalid(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

}  // namespace

grpc::Status CheckJobId(const std::string& job_id) {
  if (job_id.empty()) return Invalid("job_id: required");
  if (!IsValidJobId(job_id)) return Invalid("job_id: must be 16 lowercase hex digits");
  return grpc::Status::OK;
}

grpc::Status CheckRequestId(const std::string& request_id) {
  static const std::regex kPattern("[A-Za-z0-9._-]{1,64}");
  if (!request_id.empty() && !std::regex_match(request_id, kPattern)) {
    return Invalid("request_id: must match [A-Za-z0-9._-]{1,64}");
  }
  return grpc::Status::OK;
}

grpc::Status CheckPageSize(std::int32_t page_size, int* effective) {
  if (page_size < 0) return Invalid("page_size: must not be negative");
  *effective = page_size == 0 ? 50 : std::min(page_size, 500);
  return grpc::Status::OK;
}

grpc::Status ParsePageToken(const std::string& token, std::int64_t* before) {
  *before = 0;
  if (token.empty()) return grpc::Status::OK;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), *before);
  if (error != std::errc() || end != token.data() + token.size() || *before <= 0) {
    return Invalid("page_token: not a token this service handed out");
  }
  return grpc::Status::OK;
}

grpc::Status CheckAfterSeq(std::uint64_t after_seq, std::uint64_t newest_seq) {
  if (after_seq <= newest_seq) return grpc::Status::OK;
  return grpc::Status(grpc::StatusCode::OUT_OF_RANGE,
                      "after_seq: " + std::to_string(after_seq) +
                          " is past the job's newest event (seq " + std::to_string(newest_seq) +
                          "); resume from a seq this job's stream sent");
}

grpc::Status AdmitSpec(const std::string& spec_json, const crater::server::User& user,
                       std::int32_t max_spec_bytes, AdmittedSpec* admitted) {
  if (spec_json.empty()) return Invalid("spec_json: required");
  if (spec_json.size() > static_cast<std::size_t>(max_spec_bytes)) {
    return Invalid("spec_json: " + std::to_string(spec_json.size()) +
                   " bytes exceed the limit of " + std::to_string(max_spec_bytes));
  }
  crater::RunPlan plan;  // the solver's own, so that a scene it would refuse is refused here
  try {
    plan = crater::resolve(crater::scene_from_json(spec_json));
  } catch (const crater::SpecError& e) {
    // what() starts with the field's path within the spec ("projectile.diameter: ..."), the
    // user's own terms; only a refusal of the text as a whole names the request's spec_json.
    return Invalid(e.field().empty() ? std::string("spec_json: ") + e.what() : e.what());
  }
  admitted->grains = crater::size_range(plan.scene.size_distribution).count;
  if (admitted->grains > user.max_grains_per_job()) {
    return Invalid("size_distribution: " + std::to_string(admitted->grains) +
                   " grains exceed the limit of " + std::to_string(user.max_grains_per_job()) +
                   " per job for user " + user.name());
  }
  admitted->bed_hash = crater::bed_spec_hash(plan.scene);
  return grpc::Status::OK;
}

}  // namespace craterd
