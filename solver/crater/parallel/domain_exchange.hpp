// Moving grains between the ranks of a DomainDecomposition: migration of owned grains (with
// every contact history they carry) when lists are rebuilt, and ghost copies of the grains near
// each boundary, refreshed every step. Both go in two stages, along x then along z, the second
// forwarding what the first received, so diagonal neighbours are reached with four messages.
#pragma once

#include <cstdint>
#include <vector>

#include "crater/neighbor/neighbor_list.hpp"
#include "crater/parallel/communicator.hpp"
#include "crater/parallel/domain_decomposition.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/prepared_bed.hpp"

namespace crater {

class DomainExchange {
 public:
  DomainExchange(const Communicator& comm, const DomainDecomposition& domain)
      : comm_(comm), domain_(domain) {}

  // Sends the owned grains that left this domain to their new owners together with the pair
  // records involving them, and takes in the grains and records that arrive. No ghosts allowed.
  // With the decomposition's rebalancing on and the list of the last build (rows = the owned
  // grains), the cuts are first moved by the work counted in it (column_balance.hpp).
  void migrate(Particles& grains, std::vector<PairContactRecord>& records,
               const NeighborList* last_list = nullptr);
  // The rebalancing step of migrate alone (moves the cuts when it is due): for a caller that
  // gathers the leaving grains' records itself, against the cuts they will leave by, and then
  // calls migrate without a list.
  void rebalance_if_due(const Particles& grains, const NeighborList& last_list) {
    if (domain_.ranks() > 1) rebalance(grains, last_list);
  }

  // Appends ghost copies of the neighbours' grains within `cutoff` of this domain and remembers
  // the plan for update_ghosts(). Replaces any previous ghosts.
  void build_ghosts(Particles& grains, double cutoff);

  // Refreshes the ghosts' positions, velocities and spins from their owners.
  void update_ghosts(Particles& grains) const;

  const DomainDecomposition& domain() const { return domain_; }
  // Migrations so far (they time the rebalancing) and a checkpoint's cuts and count.
  std::int64_t migrations() const { return migrations_; }
  void restore(const std::vector<double>& x_cuts, const std::vector<double>& z_cuts,
               std::int64_t migrations) {
    domain_.set_interior_cuts(0, x_cuts);
    domain_.set_interior_cuts(2, z_cuts);
    migrations_ = migrations;
  }

 private:
  // One message of the ghost plan: which local entries go to `to`, and where the entries
  // received from `from` are stored.
  struct Leg {
    int axis = 0, direction = 0;  // the stage (0: x, 2: z) and the way the sends go (−1, +1)
    int to = -1, from = -1;
    std::vector<std::uint32_t> send;
    std::size_t receive_begin = 0, receive_count = 0;
    // The refresh's message buffers, kept from step to step until the next build_ghosts.
    mutable std::vector<double> send_values, receive_values;
  };

  // Refreshes the ghosts of legs_[first, last), the legs of one stage, in one exchange.
  void refresh_stage(Particles& grains, std::size_t first, std::size_t last) const;
  // Moves the cuts when the work is out of balance (every rebalance_every() calls).
  void rebalance(const Particles& grains, const NeighborList& last_list);

  const Communicator& comm_;
  DomainDecomposition domain_;
  std::vector<Leg> legs_;
  double ghost_cutoff_ = 0.0;  // of the last build_ghosts: the narrowest column allowed
  std::int64_t migrations_ = 0;
};

}  // namespace crater
