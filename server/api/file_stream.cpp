#include "server/api/file_stream.hpp"

#include <fstream>
#include <stdexcept>
#include <string>

#include "crater/files/file_sha256.hpp"

namespace craterd {
namespace {

namespace fs = std::filesystem;
constexpr std::size_t kChunkBytes = 1u << 20;

}  // namespace

grpc::Status StreamFileChunks(grpc::ServerContext& context, const fs::path& path,
                              std::uint64_t offset,
                              grpc::ServerWriter<crater::v1::ResultChunk>& writer,
                              const DigestCheck& check) {
  std::error_code error;
  const std::uint64_t size = fs::file_size(path, error);
  if (error)
    return grpc::Status(grpc::StatusCode::DATA_LOSS, path.filename().string() + " is missing");
  if (offset > size) {
    return grpc::Status(grpc::StatusCode::OUT_OF_RANGE, "offset: " + std::to_string(offset) +
                                                            " is past the end (" +
                                                            std::to_string(size) + " bytes)");
  }
  // The file is complete and never rewritten once streamed (a finished result or study file),
  // so hashing first and streaming second see the same bytes.
  std::string digest;
  try {
    digest = crater::io::file_sha256(path);
  } catch (const std::runtime_error& unreadable) {
    return grpc::Status(grpc::StatusCode::DATA_LOSS, unreadable.what());
  }
  if (check) {
    if (grpc::Status refused = check(digest); !refused.ok()) return refused;
  }
  std::ifstream file(path, std::ios::binary);
  file.seekg(static_cast<std::streamoff>(offset));
  std::string buffer(kChunkBytes, '\0');
  do {
    file.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto n = static_cast<std::uint64_t>(file.gcount());
    crater::v1::ResultChunk chunk;
    chunk.set_offset(offset);
    chunk.set_data(buffer.data(), n);
    chunk.set_total_size(size);
    offset += n;
    if (offset >= size) chunk.set_sha256(digest);
    if (context.IsCancelled() || !writer.Write(chunk)) {
      return grpc::Status(grpc::StatusCode::CANCELLED, "download abandoned");
    }
  } while (offset < size);
  return grpc::Status::OK;
}

}  // namespace craterd
