// Where a run's bed comes from, and where a bed it prepares goes (crater-solve's --bed,
// --bed-cache, --out, --bed-only): a given bed file is loaded; else a bed in the cache under the
// scene's bed hash is checked against its recorded checksum and loaded (a damaged one is set
// aside and prepared again, spec/bed_cache_files.hpp); else the bed is prepared, with bed
// checkpoints in the run's directory, and saved to the cache or to DIR/bed.h5 with its
// description (crater.v1.BedInfo) beside it.
#pragma once

#include <filesystem>
#include <optional>

#include "crater/bed_checkpoint.hpp"
#include "crater/bed_preparation.hpp"
#include "crater/parallel/communicator.hpp"
#include "crater/run/run_reporter.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

struct BedSource {
  std::optional<std::filesystem::path> bed;    // a prepared bed file to use as it is
  std::optional<std::filesystem::path> cache;  // beds kept by bed hash
  std::filesystem::path out;                   // the run's directory (its bed checkpoints)
  bool bed_only = false;                       // the run ends at the bed
};

// Where a bed prepared for `scene` is saved: the cache by bed hash, or out/bed.h5.
std::filesystem::path bed_destination(const BedSource& source, const SceneConfig& scene);

// The preparation's checkpoints: into out/, labelled with what a resume needs to go on.
BedCheckpoints bed_checkpoints(const BedSource& source, const SceneConfig& scene);

// Collective. This rank's part of the bed: loaded (every rank reads the file and keeps its
// grains) or prepared, then saved (save_bed).
PreparedBed obtain_bed(const BedSource& source, const SceneConfig& scene,
                       const RunReporter& reporter);

// Collective. The prepared bed gathered on rank 0 and saved at `path` with its description, so
// that any number of ranks can load it later; a --bed-only run's bed checkpoints are then done
// with (an impact keeps them until its own first checkpoint).
void save_bed(const PreparedBed& part, const BedPreparationReport& report, const SceneConfig& scene,
              const std::filesystem::path& path, const BedSource& source, const Communicator& comm);

// Collective. For --bed-only: true when the scene's bed is already in the cache (the root then
// describes it if it has no description yet).
bool bed_already_cached(const BedSource& source, const SceneConfig& scene,
                        const RunReporter& reporter);

}  // namespace crater
