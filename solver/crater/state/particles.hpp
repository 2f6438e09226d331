// Grains owned by this domain, stored field by field (structure of arrays).
// Each grain also carries the histories of its contacts with the walls and the projectile,
// since it has at most one contact with each of them; grain–grain histories live in the
// neighbour list, keyed by the grains' global ids.
//
// Every field is declared once more, in particle_fields() below; resizing, copying, the
// migration between ranks (parallel/grain_packing.hpp), memory accounting and the bed file
// (io/bed_file.cpp) walk that list, so a new field travels everywhere by construction (as
// LAMMPS' AtomVec lists its per-atom fields by name once for all its packing routines).
#pragma once

#include <cstddef>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "crater/contact/contact_history.hpp"
#include "crater/core/memory_footprint.hpp"
#include "crater/core/vec3.hpp"

namespace crater {

struct Particles {
  // Entries [0, owned()) are this domain's grains; the last ghost_count entries are copies of
  // neighbouring domains' grains near the boundary (positions and velocities only matter).
  std::size_t ghost_count = 0;
  std::vector<std::int64_t> id;  // global id, stable for a grain's whole life
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> force;
  std::vector<Vec3> torque;
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<double> inverse_mass;
  std::vector<double> inverse_inertia;  // 1 / ((2/5) m r²)
  std::vector<ContactHistory> bottom_history;
  std::vector<ContactHistory> side_history;
  std::vector<ContactHistory> projectile_history;
  // Far-field quiescence (quiescence.hpp): a sleeping grain is held at rest; quiet_steps counts
  // the steps an awake grain has stayed slow. Ghost and newly added entries are awake.
  std::vector<std::uint8_t> asleep;
  std::vector<std::int32_t> quiet_steps;
  // A sleeper's share of the force and torque from its contacts with other sleeping owned
  // grains, which are not evaluated while both sleep (they cannot change).
  std::vector<Vec3> frozen_force;
  std::vector<Vec3> frozen_torque;
  // Whether the grain got the impact's thick skin at the last list build (neighbor/
  // hot_grains.hpp), kept with the grain so that a checkpoint's resume builds the very lists of
  // the run it continues: chosen again from the stored end-of-step velocities, where the run chose
  // them from the half-step ones, a grain at the speed threshold could get the other skin.
  std::vector<std::uint8_t> hot_skin;

  std::size_t size() const { return id.size(); }
  std::size_t owned() const { return id.size() - ghost_count; }
  void drop_ghosts() {
    resize(owned());
    ghost_count = 0;
  }

  // A grain at rest with no contacts, awake.
  inline void add(std::int64_t global_id, const Vec3& x, double r, double density);
  // Appends an entry with every field zero (awake, no histories); returns its index. The
  // arrays grow by an eighth at a time, not doubled as a std::vector's would be: at 10⁶ grains
  // a doubling can leave 350 MB allocated and unused (measured on 2 ranks, docs/performance.md).
  std::size_t append_blank() {
    if (size() == id.capacity()) reserve(size() + size() / 8 + 64);
    resize(size() + 1);
    return size() - 1;
  }
  // Room for n entries in every array (exactly n when it grows).
  inline void reserve(std::size_t n);
  // Every grain awake, with no frozen contacts: the run-state fields (those a bed file does not
  // store) zeroed, for grains whose forces are recomputed from scratch or read from a bed.
  inline void wake_all();
  // Keeps the grains whose flag is true, in order (used by trimming and migration).
  // Ghosts must have been dropped first.
  inline void keep_if(const std::vector<bool>& keep);
  // Reorders grains so that new index k holds old index order[k] (spatial sorting).
  // Ghosts must have been dropped first.
  inline void permute(const std::vector<std::size_t>& order);
  // Appends grain `from` of `src` (an owned grain, or a ghost when called for ghosts).
  void append_from(const Particles& src, std::size_t from) {
    copy_entry_from(src, from, append_blank());
  }
  // Bytes of the field arrays (used by every entry, ghosts included, and allocated), and the
  // bytes one entry takes in them.
  inline MemoryFootprint footprint() const;
  static inline std::size_t entry_bytes();

 private:
  inline void resize(std::size_t n);
  inline void copy_entry_from(const Particles& src, std::size_t from, std::size_t to);
};

// Whether a field is part of the state a prepared bed stores.
enum class FieldLife {
  kSaved,     // in bed.h5 (format version 1) under /grains/<name>
  kRunState,  // one run's bookkeeping (quiescence, skins): a bed starts blank, as wake_all() sets
};

template <class T, FieldLife Life>
struct ParticleField {
  using Value = T;
  static constexpr FieldLife life = Life;
  const char* name;  // the dataset (or group, for histories) in bed.h5
  std::vector<T> Particles::*member;
  const char* unit;  // empty: none
};
template <class T>
constexpr ParticleField<T, FieldLife::kSaved> saved_field(const char* name,
                                                          std::vector<T> Particles::*member,
                                                          const char* unit = "") {
  return {name, member, unit};
}
template <class T>
constexpr ParticleField<T, FieldLife::kRunState> run_state_field(const char* name,
                                                                 std::vector<T> Particles::*member,
                                                                 const char* unit = "") {
  return {name, member, unit};
}

// The one list of per-grain fields, in the order they are packed for another rank.
constexpr auto particle_fields() {
  using P = Particles;
  return std::make_tuple(
      saved_field("id", &P::id), saved_field("position", &P::position, "m"),
      saved_field("velocity", &P::velocity, "m s-1"),
      saved_field("angular_velocity", &P::angular_velocity, "rad s-1"),
      saved_field("force", &P::force, "N"), saved_field("torque", &P::torque, "N m"),
      saved_field("radius", &P::radius, "m"), saved_field("mass", &P::mass, "kg"),
      saved_field("inverse_mass", &P::inverse_mass, "kg-1"),
      saved_field("inverse_inertia", &P::inverse_inertia, "kg-1 m-2"),
      saved_field("bottom_history", &P::bottom_history),
      saved_field("side_history", &P::side_history),
      saved_field("projectile_history", &P::projectile_history),
      run_state_field("asleep", &P::asleep), run_state_field("quiet_steps", &P::quiet_steps),
      run_state_field("frozen_force", &P::frozen_force, "N"),
      run_state_field("frozen_torque", &P::frozen_torque, "N m"),
      run_state_field("hot_skin", &P::hot_skin));
}

// Calls visit(field) for every entry of particle_fields(), in order.
template <class Visit>
void for_each_particle_field(Visit&& visit) {
  std::apply([&](const auto&... field) { (visit(field), ...); }, particle_fields());
}

// A vector member of Particles missing from the list would change its size: caught here.
static_assert(sizeof(Particles) ==
                  sizeof(std::size_t) +
                      std::tuple_size_v<decltype(particle_fields())> * sizeof(std::vector<double>),
              "every per-grain vector of Particles must be listed in particle_fields()");

// The value of a new entry: zero for numbers and vectors, an empty history.
template <class T>
T blank_value() {
  if constexpr (std::is_same_v<T, Vec3>) {
    return Vec3::Zero();
  } else {
    return T{};
  }
}

void Particles::add(std::int64_t global_id, const Vec3& x, double r, double density) {
  const double m = density * (4.0 / 3.0) * 3.14159265358979323846 * r * r * r;
  const std::size_t i = append_blank();
  id[i] = global_id;
  position[i] = x;
  radius[i] = r;
  mass[i] = m;
  inverse_mass[i] = 1.0 / m;
  inverse_inertia[i] = 1.0 / (0.4 * m * r * r);
}

void Particles::wake_all() {
  for_each_particle_field([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::Value;
    if constexpr (std::decay_t<decltype(f)>::life == FieldLife::kRunState)
      (this->*f.member).assign(size(), blank_value<T>());
  });
}

void Particles::keep_if(const std::vector<bool>& keep) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < size(); ++i) {
    if (!keep[i]) continue;
    if (out != i) copy_entry_from(*this, i, out);
    ++out;
  }
  resize(out);
}

void Particles::permute(const std::vector<std::size_t>& order) {
  Particles sorted;
  sorted.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) sorted.copy_entry_from(*this, order[k], k);
  *this = std::move(sorted);
}

MemoryFootprint Particles::footprint() const {
  MemoryFootprint bytes;
  for_each_particle_field([&](const auto& f) { bytes.add(this->*f.member); });
  return bytes;
}

std::size_t Particles::entry_bytes() {
  std::size_t bytes = 0;
  for_each_particle_field(
      [&](const auto& f) { bytes += sizeof(typename std::decay_t<decltype(f)>::Value); });
  return bytes;
}

void Particles::reserve(std::size_t n) {
  for_each_particle_field([&](const auto& f) { (this->*f.member).reserve(n); });
}

void Particles::resize(std::size_t n) {
  for_each_particle_field([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::Value;
    (this->*f.member).resize(n, blank_value<T>());
  });
}

void Particles::copy_entry_from(const Particles& src, std::size_t from, std::size_t to) {
  for_each_particle_field([&](const auto& f) { (this->*f.member)[to] = (src.*f.member)[from]; });
}

}  // namespace crater
