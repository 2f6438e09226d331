#include "crater/files/file_sha256.hpp"

#include <fstream>
#include <stdexcept>

#include "crater/files/sha256.hpp"

namespace crater::io {

std::string file_sha256(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot read " + path.string() + " to checksum it");
  Sha256 hash;
  std::string buffer(1u << 20, '\0');
  while (file.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) ||
         file.gcount() > 0) {
    hash.update(std::string_view(buffer.data(), static_cast<std::size_t>(file.gcount())));
  }
  if (file.bad()) throw std::runtime_error("cannot read " + path.string() + " to checksum it");
  return hash.hex_digest();
}

}  // namespace crater::io
