// The loops that find touching pairs and apply the contact law to them: bookkeeping only
// (which pairs, whose history, Newton's third law); the physics is in contact/contact_law.hpp.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "crater/contact/contact_law.hpp"
#include "crater/contact/contact_parameters.hpp"
#include "crater/neighbor/neighbor_list.hpp"
#include "crater/state/container_walls.hpp"
#include "crater/state/particles.hpp"
#include "crater/state/projectile.hpp"

namespace crater {

// What the force loops saw this step, for numerical-safety checks.
struct ContactStatistics {
  double max_overlap_ratio = 0.0;  // largest δ_n / (smaller radius)
  std::int64_t contacts = 0;

  // Divides only when the ratio may be a new largest one: overlap/r > m implies overlap >
  // m r (1 − 1e-12) whatever the roundings, so the result is the same as dividing every time.
  void record(double overlap, double smaller_radius) {
    ++contacts;
    if (overlap <= max_overlap_ratio * smaller_radius * (1.0 - 1e-12)) return;
    const double ratio = overlap / smaller_radius;
    if (ratio > max_overlap_ratio) max_overlap_ratio = ratio;
  }
};

// Grains within r_p + r_i + skin of the projectile at the last build. Grains left out cannot
// touch it before the next build, so their projectile histories are released.
// It is rebuilt between grain-list builds too, so a grain's displacement since its own build is
// bounded by the triangle inequality: |x − x_build| ≤ (move since the grain list's build now) +
// (the same at this list's build), the latter kept as grain_move_at_build.
struct ProjectileNeighbors {
  std::vector<std::uint32_t> grains;
  Vec3 reference_position = Vec3::Zero();
  double skin = 0.0;
  double grain_move_at_build = 0.0;

  // grain_move: the grains' largest displacement since the grain list's build (0 when both are
  // built together).
  void rebuild(Particles& grains, const ProjectileState& projectile, double skin,
               double grain_move);
  // Whether a grain may have come within reach of the projectile since the last build.
  bool is_stale(const ProjectileState& projectile, double grain_move) const;
};

// Grains within skin of the bottom, the side wall or the lid at the last build; the others'
// wall histories are released.
struct WallNeighbors {
  std::vector<std::uint32_t> grains;

  // Grains within their skin (the pair list's, list.skin_of) of a wall.
  void rebuild(Particles& grains, const ContainerWalls& walls, const NeighborList& list);
};

// Far-field quiescence's share of the pair loop (quiescence.hpp). A pair of two sleeping owned
// grains is skipped: neither moves, so its force is the one frozen into both grains'
// frozen_force when they fell asleep, and its history cannot change without relative motion.
// Every other pair is visited anyway, so the loop also marks each sleeper that has a fast list
// partner (fast: flagged per grain, ghosts included, before the loop) in wake (owned grains).
struct SleeperWake {
  const std::vector<std::uint8_t>& fast;
  std::vector<std::uint8_t>& wake;
};

// sleepers: null without quiescence.
void add_grain_grain_forces(Particles& grains, NeighborList& list, const ContactParameters& p,
                            double dt, ContactStatistics& stats, SleeperWake* sleepers = nullptr);

// The contact of grains i and j (j may be a ghost) evaluated without advancing its history,
// or nothing when they do not touch: for bookkeeping outside the force loop.
std::optional<ContactOutcome> evaluate_pair_now(const Particles& grains, std::size_t i,
                                                std::size_t j, const ContactParameters& p,
                                                ContactHistory history);

void add_wall_forces(Particles& grains, const ContainerWalls& walls, const WallNeighbors& near,
                     const ContactParameters& p, double dt, ContactStatistics& stats);

void add_projectile_forces(Particles& grains, ProjectileState& projectile,
                           const ProjectileNeighbors& near, const ContactParameters& p, double dt,
                           ContactStatistics& stats);

}  // namespace crater
