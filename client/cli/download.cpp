#include "download.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "crater/files/file_sha256.hpp"

namespace crater_cli {
namespace {

namespace fs = std::filesystem;
namespace v1 = crater::v1;

// One attempt from `offset`: appends what arrives to `partial`; returns the stream's status.
grpc::Status receive_from(Session& s, v1::DownloadResultRequest request, const fs::path& partial,
                          Downloaded& got) {
  auto context = s.stream_context();
  auto reader = s.stub().DownloadResult(context.get(), request);
  std::ofstream file(partial, std::ios::binary | std::ios::app);
  v1::ResultChunk chunk;
  std::uint64_t at = request.offset();
  while (reader->Read(&chunk)) {
    if (chunk.offset() != at) {
      context->TryCancel();
      reader->Finish();
      throw CliError{1, "download: the server sent bytes from " + std::to_string(chunk.offset()) +
                            ", expected " + std::to_string(at)};
    }
    file.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    at += chunk.data().size();
    got.bytes = chunk.total_size();
    if (!chunk.sha256().empty()) got.sha256 = chunk.sha256();
  }
  file.close();
  if (!file) throw CliError{1, "cannot write " + partial.string()};
  return reader->Finish();
}

}  // namespace

Downloaded download(Session& s, const std::string& job_id, v1::DownloadResultRequest::File which,
                    const std::string& out) {
  const fs::path partial = out + ".part";
  std::error_code error;
  Downloaded got;
  got.resumed = fs::exists(partial, error) ? fs::file_size(partial, error) : 0;
  v1::DownloadResultRequest request;
  request.set_job_id(job_id);
  request.set_file(which);
  request.set_offset(got.resumed);
  grpc::Status status = receive_from(s, request, partial, got);
  if (status.error_code() ==
      grpc::StatusCode::OUT_OF_RANGE) {  // a stale .part longer than the file
    fs::remove(partial, error);
    got.resumed = 0;
    request.set_offset(0);
    status = receive_from(s, request, partial, got);
  }
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
    throw CliError{7, "server unreachable during the download (" + unreachable_message(status) +
                          "); " + partial.string() + " is kept: run the same command to resume"};
  }
  if (!status.ok()) fs::remove(partial, error);
  check(status);
  std::string digest;
  try {
    digest = crater::io::file_sha256(partial);
  } catch (const std::runtime_error& unreadable) {
    throw CliError{1, "download of job " + job_id + ": " + unreadable.what()};
  }
  if (got.sha256.empty() || digest != got.sha256) {
    fs::remove(partial, error);
    throw CliError{1, "download of job " + job_id + ": SHA-256 mismatch (got " + digest +
                          ", the server says " + (got.sha256.empty() ? "nothing" : got.sha256) +
                          "); " + partial.string() + " removed"};
  }
  fs::rename(partial, out, error);
  if (error) throw CliError{1, "cannot write " + out + ": " + error.message()};
  return got;
}

}  // namespace crater_cli
