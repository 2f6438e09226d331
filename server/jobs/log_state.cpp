#include "server/jobs/log_state.hpp"

#include <google/protobuf/util/time_util.h>

#include <cstdint>

namespace craterd {

void ShowTerminalEvent(const crater::v1::JobEvent& terminal, crater::v1::Job& job) {
  job.set_state(terminal.state().state());
  job.set_reason(terminal.state().reason());
  if (!terminal.state().result_sha256().empty())
    job.set_result_sha256(terminal.state().result_sha256());
  *job.mutable_finish_time() = google::protobuf::util::TimeUtil::NanosecondsToTimestamp(
      static_cast<std::int64_t>(terminal.unix_time_s() * 1e9));
}

}  // namespace craterd
