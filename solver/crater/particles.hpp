// Grains owned by this domain, stored field by field (structure of arrays).
// Each grain also carries the histories of its contacts with the walls and the projectile,
// since it has at most one contact with each of them; grain–grain histories live in the
// neighbour list, keyed by the grains' global ids.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "crater/contact/contact_history.hpp"
#include "crater/vec3.hpp"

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
  // the steps an awake grain has stayed slow. Ghost and newly arrived entries are awake.
  std::vector<std::uint8_t> asleep;
  std::vector<std::int32_t> quiet_steps;
  // A sleeper's share of the force and torque from its contacts with other sleeping owned
  // grains, which are not evaluated while both sleep (they cannot change).
  std::vector<Vec3> frozen_force;
  std::vector<Vec3> frozen_torque;

  std::size_t size() const { return id.size(); }
  std::size_t owned() const { return id.size() - ghost_count; }
  void drop_ghosts() {
    resize(owned());
    ghost_count = 0;
  }

  void add(std::int64_t global_id, const Vec3& x, double r, double density) {
    const double m = density * (4.0 / 3.0) * 3.14159265358979323846 * r * r * r;
    id.push_back(global_id);
    position.push_back(x);
    velocity.push_back(Vec3::Zero());
    angular_velocity.push_back(Vec3::Zero());
    force.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    radius.push_back(r);
    mass.push_back(m);
    inverse_mass.push_back(1.0 / m);
    inverse_inertia.push_back(1.0 / (0.4 * m * r * r));
    bottom_history.emplace_back();
    side_history.emplace_back();
    projectile_history.emplace_back();
    asleep.push_back(0);
    quiet_steps.push_back(0);
    frozen_force.push_back(Vec3::Zero());
    frozen_torque.push_back(Vec3::Zero());
  }

  // Every grain awake, with no frozen contacts: for grains read field by field (a bed file).
  void wake_all() {
    asleep.assign(size(), 0);
    quiet_steps.assign(size(), 0);
    frozen_force.assign(size(), Vec3::Zero());
    frozen_torque.assign(size(), Vec3::Zero());
  }

  // Keeps the grains whose flag is true, in order (used by trimming and migration).
  // Ghosts must have been dropped first.
  void keep_if(const std::vector<bool>& keep) {
    std::size_t out = 0;
    for (std::size_t i = 0; i < size(); ++i) {
      if (!keep[i]) continue;
      if (out != i) move_entry(i, out);
      ++out;
    }
    resize(out);
  }

  // Reorders grains so that new index k holds old index order[k] (spatial sorting).
  // Ghosts must have been dropped first.
  void permute(const std::vector<std::size_t>& order) {
    Particles sorted;
    sorted.resize(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) sorted.copy_entry_from(*this, order[k], k);
    *this = std::move(sorted);
  }

  // Appends grain `from` of `src` (an owned grain, or a ghost when called for ghosts).
  void append_from(const Particles& src, std::size_t from) {
    resize(size() + 1);
    copy_entry_from(src, from, size() - 1);
  }

 private:
  void resize(std::size_t n) {
    id.resize(n);
    position.resize(n);
    velocity.resize(n);
    angular_velocity.resize(n);
    force.resize(n);
    torque.resize(n);
    radius.resize(n);
    mass.resize(n);
    inverse_mass.resize(n);
    inverse_inertia.resize(n);
    bottom_history.resize(n);
    side_history.resize(n);
    projectile_history.resize(n);
    asleep.resize(n);
    quiet_steps.resize(n);
    frozen_force.resize(n, Vec3::Zero());
    frozen_torque.resize(n, Vec3::Zero());
  }
  void move_entry(std::size_t from, std::size_t to) { copy_entry_from(*this, from, to); }
  void copy_entry_from(const Particles& src, std::size_t from, std::size_t to) {
    id[to] = src.id[from];
    position[to] = src.position[from];
    velocity[to] = src.velocity[from];
    angular_velocity[to] = src.angular_velocity[from];
    force[to] = src.force[from];
    torque[to] = src.torque[from];
    radius[to] = src.radius[from];
    mass[to] = src.mass[from];
    inverse_mass[to] = src.inverse_mass[from];
    inverse_inertia[to] = src.inverse_inertia[from];
    bottom_history[to] = src.bottom_history[from];
    side_history[to] = src.side_history[from];
    projectile_history[to] = src.projectile_history[from];
    asleep[to] = src.asleep[from];
    quiet_steps[to] = src.quiet_steps[from];
    frozen_force[to] = src.frozen_force[from];
    frozen_torque[to] = src.frozen_torque[from];
  }
};

}  // namespace crater
