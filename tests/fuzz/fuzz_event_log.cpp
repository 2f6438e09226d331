// libFuzzer harness on the event-log reader (issue 32): the input is written as a job's
// events.log and read the ways craterd reads one (read_event_log in 1 MiB and in 16-byte chunks,
// last_event, and EventLogWriter's opening, which cuts off a torn last record). A damaged log
// may throw EventLogError; anything else escaping, a crash, a sanitizer finding or a reader
// that disagrees with another is a bug.
#include <google/protobuf/stubs/logging.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "crater/spec/event_log.hpp"

namespace {

// On tmpfs when there is one: the writer's fdatasync per record would otherwise bound the run
// to a few dozen inputs a second.
const std::filesystem::path& LogPath() {
  static const std::filesystem::path path =
      (std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                 : std::filesystem::temp_directory_path()) /
      ("crater-fuzz-events-" + std::to_string(::getpid()) + ".log");
  return path;
}

void Write(const std::uint8_t* data, std::size_t size) {
  std::ofstream out(LogPath(), std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace

// protobuf logs every string that is not UTF-8; the harness needs no such noise.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Write(data, size);
  std::size_t whole = 0;
  bool whole_ok = true;
  try {
    whole = crater::read_event_log(LogPath()).size();
  } catch (const crater::EventLogError&) {
    whole_ok = false;
  }
  try {
    crater::EventLogReader reader(LogPath());
    std::size_t chunked = 0;
    for (auto events = reader.read_new(16); !events.empty(); events = reader.read_new(16))
      chunked += events.size();
    if (whole_ok && chunked != whole)
      __builtin_trap();  // the chunk size must not change the events
  } catch (const crater::EventLogError&) {
  }
  try {
    const auto last = crater::last_event(LogPath());
    if (whole_ok && (whole == 0) != !last.has_value()) __builtin_trap();
  } catch (const crater::EventLogError&) {
  }
  try {
    crater::EventLogWriter writer(LogPath());
    writer.state(crater::v1::FAILED, "fuzz");
    const auto after = crater::read_event_log(LogPath());
    if (after.empty() || !crater::is_terminal(after.back())) __builtin_trap();
  } catch (const crater::EventLogError&) {
  }
  return 0;
}
