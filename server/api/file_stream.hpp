// A finished file streamed as crater.v1.ResultChunk messages: at most 1 MiB each (a quarter of
// gRPC's message limit), from a byte offset (resume), the last chunk carrying the SHA-256 of
// the whole file. Used by DownloadResult and DownloadStudy.
#pragma once

#include <grpcpp/server_context.h>
#include <grpcpp/support/sync_stream.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "crater/v1/service.pb.h"

namespace craterd {

// DATA_LOSS when the file is missing, OUT_OF_RANGE for an offset past its end, CANCELLED when
// the client went away; check (when given) sees the whole file's SHA-256 before anything is
// sent, and a status it returns other than OK is the answer. The file must not change while it
// is streamed.
using DigestCheck = std::function<grpc::Status(const std::string& sha256)>;
grpc::Status StreamFileChunks(grpc::ServerContext& context, const std::filesystem::path& path,
                              std::uint64_t offset,
                              grpc::ServerWriter<crater::v1::ResultChunk>& writer,
                              const DigestCheck& check = {});

}  // namespace craterd
