// SHA-256 of a stream of bytes (OpenSSL's EVP), for the digest DownloadResult sends so that a
// client can check the file it reassembled.
#pragma once

#include <memory>
#include <string>
#include <string_view>

struct evp_md_ctx_st;

namespace craterd {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(std::string_view bytes);
  std::string HexDigest();  // ends the computation

 private:
  evp_md_ctx_st* context_;
};

}  // namespace craterd
