#include "crater/impact_checkpoint.hpp"

#include <stdexcept>
#include <type_traits>
#include <unordered_set>

#include "crater/parallel/grain_packing.hpp"
#include "crater/state_packing.hpp"

namespace crater {

namespace {

using state_packing::counter_fields;
using state_packing::Packer;
using state_packing::Unpacker;

template <class Io, class G>
void grid_fields(Io& io, G& g) {
  io(g.nx), io(g.ny), io(g.origin_u), io(g.origin_v), io(g.cell);
}

template <class Io, class K>
void series_fields(Io& io, K& k) {
  io(k.step), io(k.time), io(k.position), io(k.velocity), io(k.acceleration);
  io(k.angular_velocity), io(k.contact_force);
}

template <class Io, class M>
void model_fields(Io& io, M& m) {
  io(m.stiffness_scale), io(m.grain_youngs_modulus), io(m.projectile_youngs_modulus);
  io(m.rayleigh_fraction), io(m.quiescence), io(m.awake_fraction), io(m.auto_sized);
  io(m.recommended_container_diameter), io(m.recommended_bed_depth), io(m.chosen_model);
  io(m.bed_relaxed_to_model), io(m.rolling_model), io(m.tangential_model);
}

// What a result holds before its final records (impact_run.cpp, record_initial_state).
template <class Io, class R>
void partial_result_fields(Io& io, R& r) {
  io(r.engine_version), io(r.spec_json), io(r.packing_fraction), io(r.packing_fraction_surface);
  io(r.bed_height);
  io(r.container_diameter), io(r.projectile_diameter), io(r.projectile_mass);
  grid_fields(io, r.temperature.grid);
  io(r.temperature.plane_z), io(r.temperature.step), io(r.temperature.time);
  io(r.temperature.theta), io(r.temperature.grain_count);
  grid_fields(io, r.height_maps.grid);
  io(r.height_maps.initial), io(r.snapshots);
  model_fields(io, r.model);
  io(r.warnings);
}

template <class Io, class P>
void projectile_fields(Io& io, P& p) {
  io(p.active), io(p.radius), io(p.mass), io(p.inertia), io(p.position), io(p.velocity);
  io(p.angular_velocity), io(p.contact_force), io(p.contact_torque);
}

template <class Io, class S>
void state_fields(Io& io, S& s) {
  counter_fields(io, s.counters);
  projectile_fields(io, s.projectile);
  io(s.bottom_height), io(s.impact_speed), io(s.map_radius), io(s.grain_count);
  io(s.wall_seconds), io(s.cpu_seconds);
  partial_result_fields(io, s.result);
  io(s.probe.next_sample), io(s.probe.last_time);
  series_fields(io, s.probe.samples);
  io(s.probe.time), io(s.probe.bottom), io(s.probe.vy), io(s.probe.ay), io(s.probe.speed);
  io(s.probe.angle), io(s.probe.angle_total);
  io(s.below_since), io(s.reported_samples), io(s.before_triggers), io(s.after_triggers);
}

}  // namespace

std::vector<char> pack_run_state(const ImpactRunState& state) {
  Packer p;
  state_fields(p, state);
  return std::move(p.bytes());
}

ImpactRunState unpack_run_state(const std::vector<char>& bytes) {
  ImpactRunState state;
  Unpacker u(bytes);
  state_fields(u, state);
  if (!u.done()) throw std::runtime_error("the run state has bytes beyond its last field");
  return state;
}

ImpactCheckpoint gather_simulation_state(const Simulation& sim, const std::string& spec_json) {
  const Communicator& comm = sim.comm();
  const Particles& g = sim.grains();
  const std::vector<PairContactRecord> records = sim.active_contacts();
  const SimulationCounters mine = sim.counters();
  ByteWriter w;
  w.put(static_cast<std::uint64_t>(g.owned()));
  for (std::size_t i = 0; i < g.owned(); ++i) pack_grain(w, g, i);
  w.put(static_cast<std::uint64_t>(records.size()));
  for (const auto& r : records) pack_record(w, r);
  w.put(mine.grain_steps);
  w.put(mine.awake_grain_steps);
  const std::vector<std::vector<char>> parts = comm.gather(w.bytes());
  ImpactCheckpoint c;
  if (!comm.is_root()) return c;
  c.spec_json = spec_json;
  c.ranks = comm.size();
  c.step = sim.step_count();
  c.time = sim.time();
  for (const auto& bytes : parts) {
    ByteReader r(bytes);
    const auto grains = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < grains; ++k) unpack_grain(r, c.grains);
    c.rank_grains.push_back(static_cast<std::int64_t>(grains));
    const auto count = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < count; ++k) c.contacts.push_back(unpack_record(r));
    c.rank_contacts.push_back(static_cast<std::int64_t>(count));
    c.rank_grain_steps.push_back(r.get<std::int64_t>());
    c.rank_awake_steps.push_back(r.get<std::int64_t>());
  }
  return c;
}

ImpactCheckpoint gather_checkpoint(const Simulation& sim, const ImpactRunState& state,
                                   const std::string& spec_json) {
  ImpactCheckpoint c = gather_simulation_state(sim, spec_json);
  if (sim.comm().is_root()) c.run_state = pack_run_state(state);
  return c;
}

namespace {

std::int64_t sum_of(const std::vector<std::int64_t>& v) {
  std::int64_t s = 0;
  for (std::int64_t x : v) s += x;
  return s;
}

// Rank `rank`'s own grains and records, as it held them.
CheckpointPart own_slice(const ImpactCheckpoint& c, int rank) {
  CheckpointPart part;
  std::size_t first = 0, first_record = 0;
  for (int r = 0; r < rank; ++r) {
    first += static_cast<std::size_t>(c.rank_grains[r]);
    first_record += static_cast<std::size_t>(c.rank_contacts[r]);
  }
  const auto n = static_cast<std::size_t>(c.rank_grains[rank]);
  for (std::size_t i = first; i < first + n; ++i) part.grains.append_from(c.grains, i);
  const auto m = static_cast<std::size_t>(c.rank_contacts[rank]);
  part.contacts.assign(c.contacts.begin() + static_cast<std::ptrdiff_t>(first_record),
                       c.contacts.begin() + static_cast<std::ptrdiff_t>(first_record + m));
  part.grain_steps = c.rank_grain_steps[rank];
  part.awake_grain_steps = c.rank_awake_steps[rank];
  return part;
}

}  // namespace

CheckpointPart checkpoint_part(const ImpactCheckpoint& c, const Communicator& comm,
                               const DomainDecomposition& domain) {
  if (c.ranks == comm.size()) return own_slice(c, comm.rank());
  CheckpointPart part;
  std::unordered_set<std::int64_t> mine;
  for (std::size_t i = 0; i < c.grains.owned(); ++i) {
    if (!domain.owns(c.grains.position[i])) continue;
    part.grains.append_from(c.grains, i);
    mine.insert(c.grains.id[i]);
  }
  // A pair across an old boundary was held by both its ranks, with the same history.
  for (const auto& r : c.contacts) {
    if (mine.count(r.id_a) || mine.count(r.id_b)) part.contacts.push_back(r);
  }
  if (comm.is_root()) {
    part.grain_steps = sum_of(c.rank_grain_steps);
    part.awake_grain_steps = sum_of(c.rank_awake_steps);
  }
  return part;
}

}  // namespace crater
