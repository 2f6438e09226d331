#include "crater/parallel/domain_exchange.hpp"

#include <array>
#include <cstring>
#include <unordered_set>

#include "crater/parallel/byte_buffer.hpp"
#include "crater/parallel/column_balance.hpp"
#include "crater/parallel/grain_packing.hpp"

namespace crater {

namespace {

// The two stages of every exchange: along x (axis 0), then along z (axis 2).
constexpr std::array<int, 2> kAxes{0, 2};

int neighbor_along(const DomainDecomposition& d, int axis, int direction) {
  return axis == 0 ? d.neighbor(direction, 0) : d.neighbor(0, direction);
}
double lower_bound(const DomainDecomposition& d, int axis) {
  return axis == 0 ? d.lo_x() : d.lo_z();
}
double upper_bound(const DomainDecomposition& d, int axis) {
  return axis == 0 ? d.hi_x() : d.hi_z();
}

// A ghost refresh carries, per grain, its position, velocity and angular velocity.
constexpr std::size_t kRefreshValues = 9;

double* put_three(double* out, const Vec3& v) {
  std::memcpy(out, v.data(), 3 * sizeof(double));
  return out + 3;
}
const double* get_three(const double* in, Vec3& v) {
  std::memcpy(v.data(), in, 3 * sizeof(double));
  return in + 3;
}

// A migration message: the leaving grains, then the pair records that involve them.
// Few grains leave at a time, so the records are scanned once against the leavers' ids rather
// than indexed by every id.
std::vector<char> pack_migrants(const Particles& g, const std::vector<std::size_t>& leaving,
                                const std::vector<PairContactRecord>& records) {
  ByteWriter w;
  w.put(static_cast<std::uint64_t>(leaving.size()));
  for (std::size_t i : leaving) pack_grain(w, g, i);
  std::unordered_set<std::int64_t> ids;
  for (std::size_t i : leaving) ids.insert(g.id[i]);
  std::vector<std::size_t> carried;
  if (!ids.empty()) {
    for (std::size_t k = 0; k < records.size(); ++k) {
      if (ids.count(records[k].id_a) || ids.count(records[k].id_b)) carried.push_back(k);
    }
  }
  w.put(static_cast<std::uint64_t>(carried.size()));
  for (std::size_t k : carried) pack_record(w, records[k]);
  return std::move(w.bytes());
}

void unpack_migrants(const std::vector<char>& bytes, Particles& g,
                     std::vector<PairContactRecord>& records) {
  if (bytes.empty()) return;
  ByteReader r(bytes);
  const auto grains = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < grains; ++k) unpack_grain(r, g);
  const auto count = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < count; ++k) records.push_back(unpack_record(r));
}

}  // namespace

void DomainExchange::rebalance(const Particles& grains, const NeighborList& last_list) {
  const int every = domain_.rebalance_every();
  if (every <= 0 || ghost_cutoff_ <= 0.0 || migrations_++ % every != 0) return;
  const std::vector<std::int64_t> work = grain_work(grains, last_list);
  if (work_imbalance(work, comm_) <= domain_.rebalance_threshold()) return;
  for (int axis : kAxes) {
    domain_.set_interior_cuts(axis,
                              balanced_cuts(domain_, axis, grains, work, ghost_cutoff_, comm_));
  }
}

void DomainExchange::migrate(Particles& grains, std::vector<PairContactRecord>& records,
                             const NeighborList* last_list) {
  if (domain_.ranks() == 1) return;
  if (last_list) rebalance(grains, *last_list);
  for (int axis : kAxes) {
    const int lower = neighbor_along(domain_, axis, -1), upper = neighbor_along(domain_, axis, +1);
    if (lower < 0 && upper < 0) continue;
    std::vector<std::size_t> to_lower, to_upper;
    std::vector<bool> keep(grains.owned(), true);
    for (std::size_t i = 0; i < grains.owned(); ++i) {
      const double c = grains.position[i][axis];
      if (lower >= 0 && c < lower_bound(domain_, axis)) {
        to_lower.push_back(i);
        keep[i] = false;
      } else if (upper >= 0 && c >= upper_bound(domain_, axis)) {
        to_upper.push_back(i);
        keep[i] = false;
      }
    }
    const std::vector<char> down = pack_migrants(grains, to_lower, records);
    const std::vector<char> up = pack_migrants(grains, to_upper, records);
    grains.keep_if(keep);
    const std::vector<char> from_upper = comm_.send_receive(down, lower, upper);
    const std::vector<char> from_lower = comm_.send_receive(up, upper, lower);
    unpack_migrants(from_upper, grains, records);
    unpack_migrants(from_lower, grains, records);
  }
}

void DomainExchange::build_ghosts(Particles& grains, double cutoff) {
  ghost_cutoff_ = cutoff;
  grains.drop_ghosts();
  legs_.clear();
  if (domain_.ranks() == 1) return;
  for (int axis : kAxes) {
    // Entries present before this stage: owned grains, plus the ghosts of the x stage.
    const std::size_t stage_entries = grains.size();
    for (int direction : {-1, +1}) {
      Leg leg;
      leg.axis = axis;
      leg.direction = direction;
      leg.to = neighbor_along(domain_, axis, direction);
      leg.from = neighbor_along(domain_, axis, -direction);
      if (leg.to < 0 && leg.from < 0) continue;
      ByteWriter w;
      if (leg.to >= 0) {
        for (std::size_t i = 0; i < stage_entries; ++i) {
          const double c = grains.position[i][axis];
          const bool near = direction < 0 ? c < lower_bound(domain_, axis) + cutoff
                                          : c >= upper_bound(domain_, axis) - cutoff;
          if (near) leg.send.push_back(static_cast<std::uint32_t>(i));
        }
      }
      for (std::uint32_t i : leg.send) {
        w.put(grains.id[i]);
        put_vec(w, grains.position[i]);
        put_vec(w, grains.velocity[i]);
        put_vec(w, grains.angular_velocity[i]);
        w.put(grains.radius[i]);
        w.put(grains.mass[i]);
        w.put(grains.hot_skin[i]);  // the owner's choice (Simulation::choose_hot_grains)
      }
      const std::vector<char> received = comm_.send_receive(w.bytes(), leg.to, leg.from);
      leg.receive_begin = grains.size();
      ByteReader r(received);
      while (!r.done()) {
        const auto id = r.get<std::int64_t>();
        const Vec3 x = get_vec(r), v = get_vec(r), om = get_vec(r);
        const double radius = r.get<double>(), mass = r.get<double>();
        const auto hot = r.get<std::uint8_t>();
        grains.add(id, x, radius, 1.0);
        grains.velocity.back() = v;
        grains.angular_velocity.back() = om;
        grains.mass.back() = mass;
        grains.hot_skin.back() = hot;
        ++grains.ghost_count;
      }
      leg.receive_count = grains.size() - leg.receive_begin;
      legs_.push_back(std::move(leg));
    }
  }
}

// The legs of one stage are independent (each sends entries from before the stage), so they go
// in one exchange; the z stage forwards ghosts of the x stage, so it waits for it.
void DomainExchange::update_ghosts(Particles& grains) const {
  for (std::size_t first = 0; first < legs_.size();) {
    std::size_t last = first;
    while (last < legs_.size() && legs_[last].axis == legs_[first].axis) ++last;
    refresh_stage(grains, first, last);
    first = last;
  }
}

void DomainExchange::refresh_stage(Particles& grains, std::size_t first, std::size_t last) const {
  std::vector<KnownSizeTransfer> transfers;
  for (std::size_t l = first; l < last; ++l) {
    const Leg& leg = legs_[l];
    leg.send_values.resize(kRefreshValues * leg.send.size());
    double* out = leg.send_values.data();
    for (std::uint32_t i : leg.send) {
      out = put_three(out, grains.position[i]);
      out = put_three(out, grains.velocity[i]);
      out = put_three(out, grains.angular_velocity[i]);
    }
    leg.receive_values.resize(kRefreshValues * leg.receive_count);
    // A message sent in direction d is received in the neighbour's leg of direction d.
    const int tag = leg.axis + (leg.direction > 0 ? 1 : 0);
    transfers.push_back({leg.send_values.data(), sizeof(double) * leg.send_values.size(), leg.to,
                         leg.receive_values.data(), sizeof(double) * leg.receive_values.size(),
                         leg.from, tag});
  }
  comm_.exchange(transfers);
  for (std::size_t l = first; l < last; ++l) {
    const Leg& leg = legs_[l];
    const double* in = leg.receive_values.data();
    for (std::size_t k = 0; k < leg.receive_count; ++k) {
      const std::size_t i = leg.receive_begin + k;
      in = get_three(in, grains.position[i]);
      in = get_three(in, grains.velocity[i]);
      in = get_three(in, grains.angular_velocity[i]);
    }
  }
}

}  // namespace crater
