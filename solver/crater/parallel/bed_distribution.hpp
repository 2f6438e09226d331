// A bed's grains split over ranks and joined back on rank 0, in global-id order, so that a bed
// (or a snapshot) saved from any number of ranks is the same file and loads on any number.
#pragma once

#include "crater/parallel/communicator.hpp"
#include "crater/parallel/domain_decomposition.hpp"
#include "crater/state/prepared_bed.hpp"
#include "crater/state/run_result.hpp"

namespace crater {

// The grains this rank owns, and the records of pairs that involve one of them.
PreparedBed select_owned(const PreparedBed& whole, const DomainDecomposition& domain);

// The whole bed on rank 0 (grains sorted by id, each pair record once); other ranks get the
// metadata only.
PreparedBed gather_bed(const Communicator& comm, const PreparedBed& part);

// Positions, velocities and radii of all owned grains on rank 0, sorted by id.
ParticleSnapshot gather_snapshot(const Communicator& comm, const Particles& grains,
                                 std::int64_t step, double time);

}  // namespace crater
