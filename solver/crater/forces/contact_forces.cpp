#include "crater/forces/contact_forces.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "crater/contact/contact_law.hpp"

namespace crater {

namespace {

// Grains i and j touching (s.touching()). The effective radius and mass of the paper's Appendix
// (r_c = r_i r_j/(r_i + r_j), m_c = m_i m_j/(m_i + m_j)) are computed here, for touching pairs
// only, rather than stored for every listed pair (16 bytes of each of the ≈ 3.6 listed pairs per
// grain, 59 B/grain at 10^6 grains; the A/B is in docs/performance.md, "Where the bytes go"),
// with the same arithmetic, so the forces are bit-identical. I_r only for a rolling dashpot
// (a form that has one, with η_r > 0).
template <typename Rolling>
inline ContactGeometry grain_pair_geometry(const Particles& g, std::size_t i, std::size_t j,
                                           const SpherePair& s, const ContactParameters& p) {
  const double ri = g.radius[i], rj = g.radius[j];
  const double inertia = Rolling::kDashpot && p.forms.rolling_viscous_damping > 0.0
                             ? rolling_inertia(g.mass[i], ri, g.mass[j], rj)
                             : 0.0;
  return sphere_contact_geometry(s, ri, rj, effective_radius(ri, rj),
                                 effective_mass(g.mass[i], g.mass[j]), inertia);
}

// A touching pair of the current row, its geometry computed before any force.
struct TouchingPair {
  std::size_t k;  // index in the list
  std::uint32_t j;
  ContactGeometry geometry;
};

// Rows are the owned grains. A ghost partner's owner computes the same pair from its side (with
// exactly negated arithmetic), so the reaction is applied only to owned partners.
// Each row goes in two passes: first the touching test and the geometry of every partner (their
// square roots and division are independent, so they overlap in the pipeline), then the contact
// law, pair after pair in list order (so the forces add up in the same order as in one pass).
// With kSkipSleepers, sleepers is not null (add_grain_grain_forces). Forms: the contact law's
// forms (sub_model_registry.hpp), one instance of the loop per combination. flatten: with ten
// combinations in this file GCC runs out of its inlining budget for the unit and leaves the
// kernels (the tangential force, the rolling torque, Eigen's assignments) out of line, which
// made a step take 7-18 % longer on paper_k3 (docs/performance.md, "The contact-law registry").
template <bool kSkipSleepers, typename Forms>
[[gnu::flatten]] void grain_grain_loop(Particles& grains, NeighborList& list,
                                       const ContactParameters& p, double dt,
                                       ContactStatistics& stats, SleeperWake* sleepers) {
  static thread_local std::vector<TouchingPair> row;
  const std::size_t n = grains.owned();
  for (std::size_t i = 0; i < n; ++i) {
    const bool i_asleep = kSkipSleepers && grains.asleep[i];
    const bool i_fast = kSkipSleepers && sleepers->fast[i];
    const Vec3 xi = grains.position[i];
    const double ri = grains.radius[i];
    row.clear();
    for (std::size_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const std::uint32_t j = list.partner[k];
      if constexpr (kSkipSleepers) {
        const bool j_asleep = j < n && grains.asleep[j];
        if (i_asleep && j_asleep) continue;
        // A sleeper is at rest, so at most the other member of the pair is fast.
        if (i_asleep && sleepers->fast[j]) sleepers->wake[i] = 1;
        if (j_asleep && i_fast) sleepers->wake[j] = 1;
      }
      const SpherePair s = sphere_pair(xi, ri, grains.position[j], grains.radius[j]);
      if (!s.touching()) {
        if (list.touching(k)) list.end_contact(k);  // the contact ended: its springs go
        continue;
      }
      if (!list.touching(k)) list.start_contact(k);
      row.push_back({k, j, grain_pair_geometry<typename Forms::Rolling>(grains, i, j, s, p)});
    }
    const BodyMotion mi{grains.velocity[i], grains.angular_velocity[i]};
    Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
    for (const TouchingPair& pair : row) {
      const std::uint32_t j = pair.j;
      const BodyMotion mj{grains.velocity[j], grains.angular_velocity[j]};
      const ContactOutcome out =
          evaluate_contact<Forms>(pair.geometry, mi, mj, p, list.history(pair.k), dt);
      fi += out.force_on_i;
      ti += out.torque_on_i;
      if (j < n) {
        grains.force[j] -= out.force_on_i;
        grains.torque[j] += out.torque_on_j;
      }
      stats.record(pair.geometry.overlap, std::min(ri, grains.radius[j]));
    }
    grains.force[i] += fi;
    grains.torque[i] += ti;
  }
}

// One grain against one wall: the wall is body j, at rest.
template <typename Forms>
inline void apply_wall(Particles& grains, std::size_t i, const std::optional<ContactGeometry>& g,
                       ContactHistory& history, const ContactParameters& p, double dt,
                       ContactStatistics& stats) {
  if (!g) {
    if (history.is_active()) history.reset();
    return;
  }
  static const BodyMotion kWall{Vec3::Zero(), Vec3::Zero()};
  const ContactOutcome out = evaluate_contact<Forms, Partner::kWall>(
      *g, {grains.velocity[i], grains.angular_velocity[i]}, kWall, p, history, dt);
  grains.force[i] += out.force_on_i;
  grains.torque[i] += out.torque_on_i;
  stats.record(g->overlap, grains.radius[i]);
}

// Each grain near the walls against the bottom, the side wall and the lid; Forms as the pairs'.
template <typename Forms>
[[gnu::flatten]] void wall_loop(Particles& grains, const ContainerWalls& walls,
                                const WallNeighbors& near, const ContactParameters& p, double dt,
                                ContactStatistics& stats) {
  for (const std::uint32_t i : near.grains) {
    const Vec3& x = grains.position[i];
    const double r = grains.radius[i], m = grains.mass[i];
    apply_wall<Forms>(grains, i, walls.bottom_contact(x, r, m), grains.bottom_history[i], p, dt,
                      stats);
    apply_wall<Forms>(grains, i, walls.side_contact(x, r, m), grains.side_history[i], p, dt, stats);
    // The lid only closes test boxes; its history shares the bottom's slot (a grain cannot
    // touch both in a box taller than a grain).
    if (walls.lid) {
      apply_wall<Forms>(grains, i, walls.lid_contact(x, r, m), grains.bottom_history[i], p, dt,
                        stats);
    }
  }
}

// Each grain near the projectile against it (the projectile is body j); Forms as the pairs'.
template <typename Forms>
[[gnu::flatten]] void projectile_loop(Particles& grains, ProjectileState& projectile,
                                      const ProjectileNeighbors& near, const ContactParameters& p,
                                      double dt, ContactStatistics& stats) {
  const BodyMotion mp{projectile.velocity, projectile.angular_velocity};
  for (const std::uint32_t i : near.grains) {
    ContactHistory& history = grains.projectile_history[i];
    const double ri = grains.radius[i], mi = grains.mass[i], rp = projectile.radius;
    const SpherePair s = sphere_pair(grains.position[i], ri, projectile.position, rp);  // grain: i
    if (!s.touching()) {
      if (history.is_active()) history.reset();
      continue;
    }
    // d / dist here against the pairs' d * (1 / dist): the two differ in the last bit, and
    // results are kept bit-identical until that change is made on purpose (docs/decisions.md).
    const double dist = std::sqrt(s.dist_sq);
    const ContactGeometry g = contact_geometry(s.d / dist, s.reach - dist, effective_radius(ri, rp),
                                               effective_mass(mi, projectile.mass), ri, rp,
                                               rolling_inertia(mi, ri, projectile.mass, rp));
    const ContactOutcome out = evaluate_contact<Forms>(
        g, {grains.velocity[i], grains.angular_velocity[i]}, mp, p, history, dt);
    grains.force[i] += out.force_on_i;
    grains.torque[i] += out.torque_on_i;
    projectile.contact_force -= out.force_on_i;
    projectile.contact_torque += out.torque_on_j;
    stats.record(g.overlap, ri);
  }
}

}  // namespace

void add_grain_grain_forces(Particles& grains, NeighborList& list, const ContactParameters& p,
                            double dt, ContactStatistics& stats, SleeperWake* sleepers) {
  with_contact_forms(p.forms, [&]<typename Forms>() {
    if (sleepers) {
      grain_grain_loop<true, Forms>(grains, list, p, dt, stats, sleepers);
    } else {
      grain_grain_loop<false, Forms>(grains, list, p, dt, stats, nullptr);
    }
  });
}

std::optional<ContactOutcome> evaluate_pair_now(const Particles& grains, std::size_t i,
                                                std::size_t j, const ContactParameters& p,
                                                ContactHistory history) {
  const SpherePair s =
      sphere_pair(grains.position[i], grains.radius[i], grains.position[j], grains.radius[j]);
  if (!s.touching()) return std::nullopt;
  ContactOutcome out;
  with_contact_forms(p.forms, [&]<typename Forms>() {
    out =
        evaluate_contact<Forms>(grain_pair_geometry<typename Forms::Rolling>(grains, i, j, s, p),
                                {grains.velocity[i], grains.angular_velocity[i]},
                                {grains.velocity[j], grains.angular_velocity[j]}, p, history, 0.0);
  });
  return out;
}

void WallNeighbors::rebuild(Particles& g, const ContainerWalls& walls, const NeighborList& list) {
  grains.clear();
  for (std::size_t i = 0; i < g.owned(); ++i) {
    const Vec3& x = g.position[i];
    const double reach = g.radius[i] + list.skin_of(i);
    const double axial = std::sqrt(x.x() * x.x() + x.z() * x.z());
    const bool near = x.y() - walls.bottom < reach || walls.radius - axial < reach ||
                      (walls.lid && *walls.lid - x.y() < reach);
    if (near) {
      grains.push_back(static_cast<std::uint32_t>(i));
    } else {
      g.bottom_history[i].reset();
      g.side_history[i].reset();
    }
  }
}

void add_wall_forces(Particles& grains, const ContainerWalls& walls, const WallNeighbors& near,
                     const ContactParameters& p, double dt, ContactStatistics& stats) {
  with_contact_forms(
      p.forms, [&]<typename Forms>() { wall_loop<Forms>(grains, walls, near, p, dt, stats); });
}

void ProjectileNeighbors::rebuild(Particles& g, const ProjectileState& projectile, double new_skin,
                                  double grain_move) {
  grains.clear();
  reference_position = projectile.position;
  skin = new_skin;
  grain_move_at_build = grain_move;
  for (std::size_t i = 0; i < g.owned(); ++i) {
    const double reach = projectile.radius + g.radius[i] + skin;
    if (projectile.active && (g.position[i] - projectile.position).squaredNorm() < reach * reach) {
      grains.push_back(static_cast<std::uint32_t>(i));
    } else {
      g.projectile_history[i].reset();
    }
  }
}

bool ProjectileNeighbors::is_stale(const ProjectileState& projectile, double grain_move) const {
  const double projectile_move = (projectile.position - reference_position).norm();
  return projectile_move + grain_move + grain_move_at_build > skin;
}

void add_projectile_forces(Particles& grains, ProjectileState& projectile,
                           const ProjectileNeighbors& near, const ContactParameters& p, double dt,
                           ContactStatistics& stats) {
  projectile.contact_force.setZero();
  projectile.contact_torque.setZero();
  if (!projectile.active) return;
  with_contact_forms(p.forms, [&]<typename Forms>() {
    projectile_loop<Forms>(grains, projectile, near, p, dt, stats);
  });
}

}  // namespace crater
