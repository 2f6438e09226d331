// SHA-256 (OpenSSL's EVP) of bytes given piece by piece: a prepared bed's and a result's checksum
// (file_sha256.hpp), and the digest craterd's DownloadResult sends so that a client can check
// the file it reassembled from the chunks.
#pragma once

#include <string>
#include <string_view>

struct evp_md_ctx_st;

namespace crater::io {

class Sha256 {
 public:
  Sha256();  // throws std::runtime_error when OpenSSL cannot start a digest
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void update(std::string_view bytes);
  // 64 lowercase hex digits; ends the computation (call once).
  std::string hex_digest();

 private:
  evp_md_ctx_st* context_;
};

}  // namespace crater::io
