#include "crater/io/checkpoint_file.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "crater/files/atomic_output.hpp"
#include "crater/io/bed_file.hpp"
#include "crater/io/hdf5_error.hpp"
#include "crater/io/hdf5_file.hpp"
#include "crater/io/hdf5_read.hpp"
#include "crater/io/hdf5_write.hpp"

namespace crater::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormatName = "crater checkpoint";
constexpr hsize_t kUserBlock = 512;
constexpr std::size_t kKept = 2;

// FNV-1a 64 of the file's bytes after the user block, and their count.
struct Digest {
  std::uint64_t hash = 14695981039346656037ull;
  std::uint64_t bytes = 0;
};

Digest digest_after_user_block(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(kUserBlock));
  Digest d;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    for (std::size_t i = 0; i < n; ++i) {
      d.hash = (d.hash ^ static_cast<unsigned char>(buffer[i])) * 1099511628211ull;
    }
    d.bytes += n;
  }
  return d;
}

std::string header_of(const Digest& d) {
  char text[96];
  std::snprintf(text, sizeof text, "%s fnv1a64 %016llx %llu\n", kFormatName,
                static_cast<unsigned long long>(d.hash), static_cast<unsigned long long>(d.bytes));
  return text;
}

void write_user_block(const fs::path& path, const std::string& header) {
  std::fstream out(path, std::ios::binary | std::ios::in | std::ios::out);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  if (!out) throw std::runtime_error("cannot write the checksum into '" + path.string() + "'");
}

void check_digest(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string header(kUserBlock, '\0');
  in.read(header.data(), static_cast<std::streamsize>(kUserBlock));
  if (!in)
    throw std::runtime_error("truncated: shorter than its " + std::to_string(kUserBlock) +
                             "-byte header");
  header.resize(header.find('\n') == std::string::npos ? 0 : header.find('\n') + 1);
  const Digest d = digest_after_user_block(path);
  if (header.rfind(kFormatName, 0) != 0) throw std::runtime_error("no checkpoint header");
  if (header != header_of(d)) {
    throw std::runtime_error("checksum mismatch (the file is truncated or corrupt): header '" +
                             header.substr(0, header.size() - 1) + "', content fnv1a64 " +
                             header_of(d).substr(std::string(kFormatName).size() + 9, 16) +
                             " over " + std::to_string(d.bytes) + " bytes");
  }
}

template <class T>
void write_ints(hid_t group, const char* name, const std::vector<T>& values) {
  write_vector(group, name, values);
}

void write_file(const fs::path& path, const ImpactCheckpoint& c) {
  Hdf5Handle file = create_file(path, kUserBlock);
  const hid_t f = file.get();
  write_fixed_string_attribute(f, "format", kFormatName);
  write_attribute(f, "format_version", kCheckpointFormatVersion);
  write_grains_group(f, c.grains, true);
  write_contacts_group(f, c.contacts);
  Hdf5Handle layout = create_group(f, "layout");
  write_ints(layout.get(), "rank_grains", c.rank_grains);
  write_ints(layout.get(), "rank_contacts", c.rank_contacts);
  write_ints(layout.get(), "rank_grain_steps", c.rank_grain_steps);
  write_ints(layout.get(), "rank_awake_steps", c.rank_awake_steps);
  write_scalar(f, "ranks", c.ranks);
  write_scalar(f, "step", c.step);
  set_unit(write_scalar(f, "time", c.time).get(), "s");
  write_string(f, "spec_json", c.spec_json);
  write_string(f, "phase", c.phase);
  std::vector<std::uint8_t> state(c.run_state.begin(), c.run_state.end());
  write_vector(f, "run_state", state);
  check_status(file.close(), "cannot close (flush) '" + path.string() + "'");
}

std::vector<std::int64_t> read_per_rank(hid_t f, const std::string& path, int ranks) {
  Hdf5Array<std::int64_t> a = read_array<std::int64_t>(f, path);
  if (a.values.size() != static_cast<std::size_t>(ranks)) {
    throw std::runtime_error("dataset '" + path + "' has " + std::to_string(a.values.size()) +
                             " entries, expected one per rank (" + std::to_string(ranks) + ")");
  }
  return std::move(a.values);
}

std::int64_t sum_of(const std::vector<std::int64_t>& v) {
  std::int64_t s = 0;
  for (std::int64_t x : v) s += x;
  return s;
}

ImpactCheckpoint read_file(const fs::path& path) {
  Hdf5Handle file = open_file_read_only(path);
  const hid_t f = file.get();
  if (H5Aexists(f, "format") <= 0 || read_string_attribute(f, "format") != kFormatName) {
    throw std::runtime_error("not a checkpoint file (no 'format' = '" + std::string(kFormatName) +
                             "')");
  }
  const int version = read_scalar_attribute<int>(f, "format_version");
  if (version != kCheckpointFormatVersion) {
    throw std::runtime_error("format_version " + std::to_string(version) +
                             " is not supported (this build reads version " +
                             std::to_string(kCheckpointFormatVersion) + ")");
  }
  ImpactCheckpoint c;
  c.ranks = read_scalar<int>(f, "/ranks");
  if (c.ranks < 1) throw std::runtime_error("dataset '/ranks' is below 1");
  c.step = read_scalar<std::int64_t>(f, "/step");
  c.time = read_scalar<double>(f, "/time");
  c.spec_json = read_string(f, "/spec_json");
  // Written since bed preparations checkpoint; an older file is an impact's.
  if (H5Lexists(f, "phase", H5P_DEFAULT) > 0) c.phase = read_string(f, "/phase");
  c.grains = read_grains_group(f, true);
  c.contacts = read_contacts_group(f);
  c.rank_grains = read_per_rank(f, "/layout/rank_grains", c.ranks);
  c.rank_contacts = read_per_rank(f, "/layout/rank_contacts", c.ranks);
  c.rank_grain_steps = read_per_rank(f, "/layout/rank_grain_steps", c.ranks);
  c.rank_awake_steps = read_per_rank(f, "/layout/rank_awake_steps", c.ranks);
  if (sum_of(c.rank_grains) != static_cast<std::int64_t>(c.grains.size()) ||
      sum_of(c.rank_contacts) != static_cast<std::int64_t>(c.contacts.size())) {
    throw std::runtime_error(
        "the per-rank counts in /layout do not add up to the grains and "
        "contacts stored");
  }
  const std::vector<std::uint8_t> state = read_array<std::uint8_t>(f, "/run_state").values;
  c.run_state.assign(state.begin(), state.end());
  return c;
}

bool is_bed(const ImpactCheckpoint& c) { return c.phase != "impact"; }

LoadedCheckpoint load_newest(const fs::path& directory, const std::vector<fs::path>& files,
                             const char* prefix) {
  LoadedCheckpoint loaded;
  for (const fs::path& path : files) {
    try {
      loaded.checkpoint = load_checkpoint(path);
      loaded.path = path;
      return loaded;
    } catch (const std::exception& error) {
      loaded.skipped.push_back(error.what());
    }
  }
  std::ostringstream message;
  message << "no good checkpoint in '" << directory.string() << "'";
  if (loaded.skipped.empty()) message << " (no " << prefix << "*.h5 file there)";
  for (const std::string& why : loaded.skipped) message << "; " << why;
  throw std::runtime_error(message.str());
}

}  // namespace

fs::path save_checkpoint(const fs::path& directory, const ImpactCheckpoint& checkpoint) {
  const fs::path path = directory / checkpoint_file_name(checkpoint.step, is_bed(checkpoint));
  try {
    AtomicOutput output(path);
    {
      Hdf5ErrorSilencer silence;
      write_file(output.temporary_path(), checkpoint);
    }
    write_user_block(output.temporary_path(),
                     header_of(digest_after_user_block(output.temporary_path())));
    output.commit();
  } catch (const std::exception& error) {
    throw std::runtime_error("cannot save checkpoint '" + path.string() + "': " + error.what());
  }
  if (is_bed(checkpoint)) {
    remove_files(bed_checkpoint_files(directory), kKept);
  } else {
    remove_files(checkpoint_files(directory), kKept);
    // The impact has a checkpoint of its own: its bed's are done with.
    remove_files(bed_checkpoint_files(directory));
  }
  return path;
}

ImpactCheckpoint load_checkpoint(const fs::path& path) {
  try {
    check_digest(path);
    Hdf5ErrorSilencer silence;
    return read_file(path);
  } catch (const std::exception& error) {
    throw std::runtime_error("cannot load checkpoint '" + path.string() + "': " + error.what());
  }
}

LoadedCheckpoint load_newest_checkpoint(const fs::path& directory) {
  return load_newest(directory, checkpoint_files(directory), kCheckpointPrefix);
}

LoadedCheckpoint load_newest_bed_checkpoint(const fs::path& directory) {
  return load_newest(directory, bed_checkpoint_files(directory), kBedCheckpointPrefix);
}

CheckpointSink checkpoint_sink(const fs::path& directory, double interval) {
  CheckpointSink sink;
  sink.interval = interval;
  // One line per checkpoint in the solver's log: what it costs (docs/performance.md).
  sink.save = [directory](const ImpactCheckpoint& c, double gather_seconds) {
    const auto start = std::chrono::steady_clock::now();
    const fs::path path = save_checkpoint(directory, c);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::error_code ignored;
    std::printf(
        "checkpoint %s (%s): step %lld, %.2f MB for %zu grains, gathered in %.3f s, written in "
        "%.3f s\n",
        path.filename().c_str(), c.phase.c_str(), static_cast<long long>(c.step),
        1e-6 * static_cast<double>(fs::file_size(path, ignored)), c.grains.size(), gather_seconds,
        seconds);
    std::fflush(stdout);
  };
  return sink;
}

}  // namespace crater::io
