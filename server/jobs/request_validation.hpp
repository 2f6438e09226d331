// Checks of everything a client sends, each failing with INVALID_ARGUMENT and a message that
// starts with the offending field ("projectile.diameter: ..." within the spec, "job_id: ...").
#pragma once

#include <grpcpp/support/status.h>

#include <cstdint>
#include <string>

#include "server/config/craterd_config.pb.h"

namespace craterd {

grpc::Status CheckJobId(const std::string& job_id);
grpc::Status CheckRequestId(const std::string& request_id);

// page_size 0 means 50; larger than 500 is coerced down (AIP-158).
grpc::Status CheckPageSize(std::int32_t page_size, int* effective);
// "" = first page; otherwise the decimal row number a previous page handed out.
grpc::Status ParsePageToken(const std::string& token, std::int64_t* before);

// WatchJob's after_seq may be at most the seq of the job's newest event (a client can only
// have seen those); beyond it is OUT_OF_RANGE, as DownloadResult's offset past the end.
grpc::Status CheckAfterSeq(std::uint64_t after_seq, std::uint64_t newest_seq);

struct AdmittedSpec {
  std::int64_t grains = 0;
  std::string bed_hash;
};

// The solver's own parser and admission rules (crater::scene_from_json, crater::resolve), plus the
// service's limits: the size of the text and the user's grains per job.
grpc::Status AdmitSpec(const std::string& spec_json, const crater::server::User& user,
                       std::int32_t max_spec_bytes, AdmittedSpec* admitted);

}  // namespace craterd
