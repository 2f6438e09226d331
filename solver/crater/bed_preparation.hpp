// Bed preparation as in the paper: random insertion, settling under gravity with the settling
// friction until the kinetic energy is low, the true friction restored and a relaxation,
// trimming above the lowest flat height, a final relaxation, and φ measured in a central region.
// The returned bed has its free surface (half-bulk solid fraction) at y = 0.
#pragma once

#include "crater/bed_checkpoint.hpp"
#include "crater/bed_preparation_report.hpp"
#include "crater/run_plan.hpp"
#include "crater/simulation/run_accounting.hpp"
#include "crater/simulation/simulation.hpp"
#include "crater/state/prepared_bed.hpp"
#include "crater/state/progress.hpp"
#include "crater/state/scene_config.hpp"

namespace crater {

// Returns this rank's part of the bed (select_owned / gather_bed convert to and from the whole).
// `scene` is a scene as run (RunPlan::scene: its model reductions already applied).
// With `checkpoints` (and its sink enabled) it checkpoints as bed_checkpoint.hpp says; the bed
// is the same with or without them.
PreparedBed prepare_bed(const SceneConfig& scene, const ProgressCallback& progress,
                        BedPreparationReport* report = nullptr,
                        const Communicator& comm = serial_communicator(),
                        const BedCheckpoints* checkpoints = nullptr);

// The preparation continued from one of its checkpoints (`scene` as run, from the checkpoint's
// spec): on the rank count it was taken on, the very bed prepare_bed makes; the report is the
// whole preparation's. Throws std::runtime_error for an impact's checkpoint or another build's.
PreparedBed resume_bed(const SceneConfig& scene, const ImpactCheckpoint& checkpoint,
                       const ProgressCallback& progress, BedPreparationReport* report = nullptr,
                       const Communicator& comm = serial_communicator(),
                       const BedCheckpoints* checkpoints = nullptr);

// The preparation's state in a bed checkpoint (its label for the caller); throws as resume_bed.
BedRunState bed_checkpoint_state(const ImpactCheckpoint& checkpoint);

// The bed relaxed with the scene's moduli and contact law for bed.relax_time (without the
// projectile), so that its static overlaps and springs belong to the model that strikes it: for
// a bed settled softer (bed.settling_stiffness_scale) or prepared for another model. Its
// structure (φ, contacts) is set by settling and barely changes.
PreparedBed relaxed_with(const SceneConfig& scene, const PreparedBed& bed, double dt,
                         const Communicator& comm = serial_communicator());

// The decomposition every phase of a scene uses on `comm`.
DomainDecomposition scene_decomposition(const SceneConfig& scene, const Communicator& comm);
// The impact's: the same columns, their cuts moved by the work every kImpactRebalanceEvery list
// builds (an off-centre impact loads one side; column_balance.hpp). Preparation keeps fixed
// cuts: its work is spread evenly and its beds stay the same on every rank count.
constexpr int kImpactRebalanceEvery = 10;
DomainDecomposition impact_decomposition(const SceneConfig& scene, const Communicator& comm);

// Surface level and φ of a bed whose bottom is at `bottom` (central region: half the radius).
struct BedLevels {
  double surface = 0.0;
  double packing_fraction = 0.0;
};
BedLevels measure_bed_levels(const Particles& grains, double bottom, double container_radius,
                             double top_guess, const GrainStatistics& sizes,
                             const Communicator& comm = serial_communicator());

}  // namespace crater
