#include "crater/run/bed_source.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <utility>

#include "crater/files/file_sha256.hpp"
#include "crater/io/bed_file.hpp"
#include "crater/io/checkpoint_file.hpp"
#include "crater/parallel/bed_distribution.hpp"
#include "crater/spec/bed_cache.hpp"
#include "crater/spec/bed_cache_files.hpp"
#include "crater/spec/spec_adapter.hpp"

namespace crater {
namespace {

namespace fs = std::filesystem;

// A bed must sit in the spec's container; a bed made from other bed settings is used as given,
// with a warning (a sweep may reuse one bed on purpose).
void check_bed_matches(const fs::path& path, const PreparedBed& bed, const SceneConfig& scene,
                       const Communicator& comm) {
  const double d = scene.container.diameter;
  if (std::abs(bed.container.diameter - d) > 1e-9 * d) {
    throw SpecError("container.diameter",
                    "container.diameter: the bed " + path.string() + " was prepared in a " +
                        std::to_string(bed.container.diameter) + " m container, the spec has " +
                        std::to_string(d) + " m");
  }
  if (comm.is_root() && !bed.bed_spec_json.empty() && bed.bed_spec_json != bed_spec_key(scene)) {
    std::printf(
        "warning: the bed %s was prepared from other bed settings than this spec's; using it "
        "as it is\n",
        path.string().c_str());
  }
}

PreparedBed load_bed_part(const fs::path& path, const SceneConfig& scene,
                          const Communicator& comm) {
  if (comm.is_root()) std::printf("loading bed %s\n", path.string().c_str());
  PreparedBed whole = io::load_prepared_bed(path);
  whole.grain_youngs_modulus = bed_grain_youngs_modulus(whole.bed_spec_json);
  whole.contact_law = bed_contact_law(whole.bed_spec_json);
  check_bed_matches(path, whole, scene, comm);
  return select_owned(whole, scene_decomposition(scene, comm));
}

// Said in the job's log and on stdout: a cached bed found damaged is prepared again.
BedAnnouncer announcer(const RunReporter& reporter) {
  return [&reporter](const std::string& message) {
    Progress warning;
    warning.phase = "bed";
    warning.message = message;
    reporter.progress(warning);
  };
}

// A bed without a recorded checksum that cannot be loaded may be damaged or of another build:
// the job fails, saying how to have it prepared again.
[[noreturn]] void unloadable_cached_bed(const fs::path& cached, const std::exception& error) {
  fs::path info = cached;
  info.replace_extension(".json");
  throw std::runtime_error(std::string(error.what()) +
                           "; it has no recorded checksum to tell damage by. Remove it (" +
                           cached.string() + " and " + info.string() +
                           ") and the next job with this bed prepares it again");
}

// A cached bed checked against its recorded checksum, then loaded; nullopt when it was damaged
// and set aside, for the caller to prepare it again (bed_cache_files.hpp).
std::optional<PreparedBed> load_cached_bed(const fs::path& cache, const fs::path& cached,
                                           const SceneConfig& scene, const RunReporter& reporter) {
  const Communicator& comm = reporter.comm();
  if (!cached_bed_usable(cache, bed_spec_hash(scene), comm, announcer(reporter))) {
    return std::nullopt;
  }
  if (comm.is_root()) std::printf("reusing the prepared bed %s\n", cached.string().c_str());
  try {
    return load_bed_part(cached, scene, comm);
  } catch (const SpecError&) {
    throw;  // a bed that does not fit the spec is the spec's error
  } catch (const std::exception& error) {
    unloadable_cached_bed(cached, error);
  }
}

}  // namespace

fs::path bed_destination(const BedSource& source, const SceneConfig& scene) {
  return source.cache ? cached_bed_file(*source.cache, bed_spec_hash(scene))
                      : source.out / "bed.h5";
}

BedCheckpoints bed_checkpoints(const BedSource& source, const SceneConfig& scene) {
  BedCheckpoints c;
  c.sink = io::checkpoint_sink(source.out, scene.numerics.checkpoint_interval);
  c.label.bed_hash = bed_spec_hash(scene);
  c.label.bed_file = bed_destination(source, scene).string();
  c.label.bed_only = source.bed_only;
  return c;
}

void save_bed(const PreparedBed& part, const BedPreparationReport& report, const SceneConfig& scene,
              const fs::path& path, const BedSource& source, const Communicator& comm) {
  const PreparedBed whole = gather_bed(comm, part);
  if (!comm.is_root()) return;
  std::printf(
      "bed prepared: %zu grains (%lld inserted, %lld trimmed), phi = %.4f, height %.4f m, "
      "%.1f s wall\n",
      whole.grains.size(), static_cast<long long>(whole.inserted_grains),
      static_cast<long long>(report.trimmed_grains), whole.packing_fraction, -whole.bottom_height,
      report.wall_seconds);
  for (const auto& w : report.warnings) std::printf("warning: %s\n", w.c_str());
  fs::create_directories(path.parent_path());
  io::save_prepared_bed(path, whole);
  // After the bed itself: a listed bed exists. Its checksum is of the file as written, so that
  // the next solver to use it can tell a bed damaged since.
  write_bed_info(path, whole, scene, io::file_sha256(path));
  // An impact keeps them until its own first checkpoint: resumed before it, the run prepares
  // the bed's last stretch again (at most one checkpoint interval) and goes on to the impact.
  if (source.bed_only) io::remove_checkpoints(source.out);
}

PreparedBed obtain_bed(const BedSource& source, const SceneConfig& scene,
                       const RunReporter& reporter) {
  const Communicator& comm = reporter.comm();
  if (source.bed) return load_bed_part(*source.bed, scene, comm);
  const fs::path cached = bed_destination(source, scene);
  if (source.cache && fs::exists(cached)) {
    if (auto part = load_cached_bed(*source.cache, cached, scene, reporter)) {
      return std::move(*part);
    }
  }
  BedPreparationReport report;
  const BedCheckpoints checkpoints = bed_checkpoints(source, scene);
  PreparedBed part = prepare_bed(
      scene, [&reporter](const Progress& p) { reporter.progress(p); }, &report, comm, &checkpoints);
  part.bed_spec_json = bed_spec_key(scene);
  save_bed(part, report, scene, cached, source, comm);
  return part;
}

bool bed_already_cached(const BedSource& source, const SceneConfig& scene,
                        const RunReporter& reporter) {
  if (!source.cache) return false;  // --bed-only without a cache: the bed is prepared anew
  const Communicator& comm = reporter.comm();
  const std::string hash = bed_spec_hash(scene);
  const fs::path cached = cached_bed_file(*source.cache, hash);
  if (!fs::exists(cached) || !cached_bed_usable(*source.cache, hash, comm, announcer(reporter))) {
    return false;
  }
  if (!comm.is_root()) return true;
  std::printf("the bed is already prepared: %s\n", cached.string().c_str());
  // A bed cached before beds were described gets its description now, without a checksum: the
  // file may have been damaged before.
  if (!fs::exists(cached_bed_info_file(*source.cache, hash))) {
    try {
      write_bed_info(cached, io::load_prepared_bed(cached), scene, "");
    } catch (const std::exception& error) {
      unloadable_cached_bed(cached, error);
    }
  }
  return true;
}

}  // namespace crater
