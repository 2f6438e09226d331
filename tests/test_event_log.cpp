// The event log: contiguous sequence numbers across writers, and a reader that skips a record
// still being written (the server tails the log while the solver appends).
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>

#include "crater/spec/event_log.hpp"

namespace crater {
namespace {

std::filesystem::path fresh_log(const std::string& name) {
  const auto dir = std::filesystem::path(CRATER_BINARY_DIR) / "tests" / "event_log";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::filesystem::remove(path);
  return path;
}

TEST(EventLog, SequenceContinuesAcrossWriters) {
  const auto path = fresh_log("continues.log");
  {
    EventLogWriter daemon(path);
    daemon.state(v1::QUEUED);
  }
  {
    EventLogWriter solver(path);
    solver.state(v1::RUNNING, "", "bed");
    solver.progress(Progress{"settle", 100, 0.01, 2.0, 0.25, "calm soon"});
    EXPECT_EQ(solver.last_seq(), 3u);
  }
  const auto events = read_event_log(path);
  ASSERT_EQ(events.size(), 3u);
  for (std::size_t k = 0; k < events.size(); ++k) EXPECT_EQ(events[k].seq(), k + 1);
  EXPECT_EQ(events[0].state().state(), v1::QUEUED);
  EXPECT_EQ(events[2].progress().phase(), "settle");
  EXPECT_DOUBLE_EQ(events[2].progress().eta_seconds(), 6.0);  // 2 s for a quarter: 6 s to go
}

TEST(EventLog, ATruncatedLastRecordIsLeftForLater) {
  const auto path = fresh_log("truncated.log");
  {
    EventLogWriter w(path);
    w.state(v1::RUNNING);
    w.state(v1::SUCCEEDED);
  }
  const auto whole_size = std::filesystem::file_size(path);
  const auto events = read_event_log(path);
  ASSERT_EQ(events.size(), 2u);
  // Cut the last record short at every possible byte: only the first event is complete.
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t first_size = bytes.size() - (events[1].ByteSizeLong() + 1);
  for (std::size_t cut = first_size + 1; cut < whole_size; ++cut) {
    const auto partial = fresh_log("partial.log");
    std::ofstream(partial, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    const auto seen = read_event_log(partial);
    ASSERT_EQ(seen.size(), 1u) << "cut at byte " << cut;
    EXPECT_EQ(seen[0].seq(), 1u);
  }
  EXPECT_TRUE(read_event_log(fresh_log("missing.log")).empty());
}

// A writer whose append fails part way (a full disk; here the file-size limit, which fails the
// write the same way once it is reached) leaves no torn record behind it: once there is room the
// next record follows the last whole one, and the log reads back whole (issue 32).
TEST(EventLog, AnAppendThatFailsPartWayLeavesNoTornRecord) {
  const auto path = fresh_log("full.log");
  EventLogWriter w(path);
  w.state(v1::RUNNING, "", "impact");
  const auto size = std::filesystem::file_size(path);
  v1::JobEvent big;
  big.mutable_progress()->set_message(std::string(4000, 'x'));
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of the signal
  rlimit small = old;
  small.rlim_cur = size + 1000;  // room for part of the record
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  EXPECT_THROW(w.append(big), EventLogError);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);
  std::signal(SIGXFSZ, previous);
  EXPECT_EQ(std::filesystem::file_size(path), size) << "the partial record was cut off";
  EXPECT_EQ(w.last_seq(), 1u);
  w.append(big);
  w.state(v1::FAILED, "no room");
  const auto events = read_event_log(path);
  ASSERT_EQ(events.size(), 3u);
  for (std::size_t k = 0; k < events.size(); ++k) EXPECT_EQ(events[k].seq(), k + 1);
  EXPECT_EQ(events[1].progress().message().size(), 4000u);
}

// A reader returns at most one chunk per call (or the one record there when it is longer), so
// a replay of a large log never holds all of it; last_event finds the last record from the
// length prefixes alone, also with a record still being written after it.
TEST(EventLog, ReadsInBoundedChunksAndFindsTheLastEvent) {
  const auto path = fresh_log("chunks.log");
  {
    EventLogWriter w(path);
    v1::JobEvent big;
    big.mutable_temperature()->mutable_theta_m2_s2()->Resize(40000, 1.0);  // 320 kB a record
    for (int i = 0; i < 6; ++i) {
      w.state(v1::RUNNING);
      w.append(big);
    }
    w.state(v1::SUCCEEDED);
  }
  EventLogReader reader(path);
  std::vector<std::uint64_t> seqs;
  std::size_t largest_batch = 0;
  for (auto batch = reader.read_new(100'000); !batch.empty(); batch = reader.read_new(100'000)) {
    largest_batch = std::max(largest_batch, batch.size());
    for (const auto& e : batch) seqs.push_back(e.seq());
  }
  ASSERT_EQ(seqs.size(), 13u);
  for (std::size_t k = 0; k < seqs.size(); ++k) EXPECT_EQ(seqs[k], k + 1);
  EXPECT_LE(largest_batch, 2u) << "a 100 kB chunk holds one big record, or a few small ones";
  EXPECT_EQ(reader.offset(), std::filesystem::file_size(path));
  ASSERT_TRUE(last_event(path).has_value());
  EXPECT_EQ(last_event(path)->seq(), 13u);
  EXPECT_EQ(last_event(path)->state().state(), v1::SUCCEEDED);
  std::ofstream(path, std::ios::binary | std::ios::app) << '\x85';  // a length prefix, cut short
  EXPECT_EQ(last_event(path)->seq(), 13u);
  EXPECT_FALSE(last_event(fresh_log("none.log")).has_value());
}

// A record damaged on disk between good ones (issue 32, py_fault_corrupt_files): the events
// before it are delivered; the next read throws naming its byte in the file, so a watcher gets
// every good event and then a clear error, never an event after the damage.
TEST(EventLog, EventsBeforeADamagedRecordAreDeliveredThenItIsNamed) {
  const auto path = fresh_log("damaged.log");
  {
    EventLogWriter w(path);
    w.state(v1::QUEUED);
    w.state(v1::RUNNING);
    w.state(v1::SUCCEEDED);
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto events = read_event_log(path);
  const std::size_t first = events[0].ByteSizeLong() + 1;
  const std::size_t second = events[1].ByteSizeLong() + 1;
  std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(first + 1),
            bytes.begin() + static_cast<std::ptrdiff_t>(first + second), '\xff');
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EventLogReader reader(path);
  const auto good = reader.read_new();
  ASSERT_EQ(good.size(), 1u);
  EXPECT_EQ(good[0].seq(), 1u);
  try {
    reader.read_new();
    FAIL() << "the damaged record is reported";
  } catch (const EventLogError& e) {
    EXPECT_NE(std::string(e.what()).find("at byte " + std::to_string(first)), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(last_event(path)->seq(), 3u) << "the last record is intact";
}

}  // namespace
}  // namespace crater
