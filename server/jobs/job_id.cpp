#include "server/jobs/job_id.hpp"

#include <cstdint>
#include <random>

namespace craterd {

constexpr std::size_t kJobIdLength = 16;

std::string NewJobId() {
  static thread_local std::random_device device;
  const std::uint64_t bits = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  static const char* kHex = "0123456789abcdef";
  std::string id(kJobIdLength, '0');
  for (std::size_t i = 0; i < kJobIdLength; ++i) id[i] = kHex[(bits >> (4 * i)) & 0xf];
  return id;
}

bool IsValidJobId(const std::string& id) {
  if (id.size() != kJobIdLength) return false;
  for (const char c : id) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

}  // namespace craterd
