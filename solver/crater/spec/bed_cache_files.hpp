// The prepared-bed cache's files beyond their names (bed_cache.hpp): the description written
// beside a bed, with the bed file's SHA-256, and the check of a cached bed against it before a
// solver uses the bed again. A bed damaged on disk (a bit flip, a cut-off copy) is never used:
// the solver moves it aside, keeping it for inspection, and prepares the bed again.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "crater/parallel/communicator.hpp"
#include "crater/state/prepared_bed.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

// <bed>.json beside <bed>.h5 (crater.v1.BedInfo): what the bed is, for listings that do not
// read HDF5, and `sha256` (of the file at bed_path as it is now; "" leaves it unrecorded).
void write_bed_info(const std::filesystem::path& bed_path, const PreparedBed& whole,
                    const SceneConfig& scene, const std::string& sha256);

enum class CachedBedState {
  kVerified,    // its SHA-256 is the one its description recorded
  kUnverified,  // no recorded checksum (a bed from before checksums, or without a description)
  kDamaged,     // another SHA-256, or unreadable
};

struct CachedBedCheck {
  CachedBedState state = CachedBedState::kUnverified;
  std::string message;  // what was found, naming the file
};

CachedBedCheck check_cached_bed(const std::filesystem::path& cache, const std::string& bed_hash);

// Moves <hash>.json, then <hash>.h5, to <hash>.json.damaged and <hash>.h5.damaged (replacing
// older ones), and returns where the bed went. The description goes first so that a solver
// looking meanwhile sees a bed without one (unverified), never a new bed beside the old
// checksum.
std::filesystem::path set_aside_damaged_bed(const std::filesystem::path& cache,
                                            const std::string& bed_hash);

// What rank 0 says in the job's log (and on stdout) when it sets a bed aside.
using BedAnnouncer = std::function<void(const std::string& message)>;

// Collective: rank 0 checks the cached bed against its recorded checksum; false when it was
// damaged (and set aside). A bed without a checksum is usable, with a warning on stdout.
bool cached_bed_usable(const std::filesystem::path& cache, const std::string& bed_hash,
                       const Communicator& comm, const BedAnnouncer& announce);

}  // namespace crater
