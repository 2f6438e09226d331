// Checkpoint files (checkpoint.hpp; docs/engine.md, "Checkpoints"): one HDF5 file per
// checkpoint in the job's output directory, checkpoint-<step, 12 digits>.h5 for an impact and
// bed-checkpoint-<step>.h5 for a bed preparation (bed_checkpoint.hpp; its step counts the
// preparation's steps), of which the two newest good ones of each kind are kept; an impact's
// first checkpoint removes the bed's:
//
//   user block (512 B)   "crater checkpoint fnv1a64 <16 hex digits> <bytes>\n": the FNV-1a 64
//                        checksum and length of everything after the user block
//   /                    format = "crater checkpoint", format_version = 2 (1 before
//                        0.4.0: no /grains/hot_skin)
//   /grains/, /contacts/ as in a prepared-bed file (io/bed_file.hpp), the grains with their
//                        run-state fields too, rank 0's first, each rank's in its own order
//   /layout/             rank_grains, rank_contacts, rank_grain_steps, rank_awake_steps [ranks]
//   /ranks, /step, /time, /spec_json
//   /phase               "impact", or the bed preparation's stage ("settle", "relax", ...;
//                        absent in files written before bed checkpoints: an impact's)
//   /run_state           uint8 [bytes]: counters, projectile, observers, the result so far (a
//                        bed's: its stage, the stage's loop, the report so far)
//
// Written atomically (write to "<name>.tmp", sync, rename), so a file under its real name is
// complete unless the disk itself corrupted it, which the checksum catches.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "crater/files/checkpoint_names.hpp"  // the files' names, listing and removal
#include "crater/state/checkpoint.hpp"

namespace crater::io {

inline constexpr int kCheckpointFormatVersion = 2;

// Writes the checkpoint into `directory` and removes all but the two newest checkpoint files of
// its kind there (and, for an impact's, every bed checkpoint). Throws std::runtime_error naming the
// file when writing fails (the older ones stay).
std::filesystem::path save_checkpoint(const std::filesystem::path& directory,
                                      const crater::ImpactCheckpoint& checkpoint);

// Reads one checkpoint file, checking its checksum first. Throws std::runtime_error naming the
// file and what is wrong (truncated, checksum mismatch, a bad dataset).
crater::ImpactCheckpoint load_checkpoint(const std::filesystem::path& path);

struct LoadedCheckpoint {
  crater::ImpactCheckpoint checkpoint;
  std::filesystem::path path;
  std::vector<std::string> skipped;  // newer files that were not good, and why
};

// The newest good checkpoint in `directory`, falling back to older ones. Throws
// std::runtime_error saying what each file's fault was when none is good (or there is none).
LoadedCheckpoint load_newest_checkpoint(const std::filesystem::path& directory);
// The same among the bed preparation's checkpoint files.
LoadedCheckpoint load_newest_bed_checkpoint(const std::filesystem::path& directory);

// A sink (checkpoint.hpp) that saves into `directory` every `interval` wall seconds.
crater::CheckpointSink checkpoint_sink(const std::filesystem::path& directory, double interval);

}  // namespace crater::io
