#include "crater/io/result_layout.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace crater::io {
namespace {

bool snapshot_consistent(const ParticleSnapshot& s) {
  const std::size_t n = s.id.size();
  return s.position.size() == n && s.velocity.size() == n && s.radius.size() == n;
}

// Positions of the reference grains keyed by id; empty when ids repeat (then only frames
// with exactly the reference id sequence can be matched).
std::unordered_map<std::int64_t, std::size_t> index_by_id(const std::vector<std::int64_t>& ids) {
  std::unordered_map<std::int64_t, std::size_t> index;
  index.reserve(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (!index.emplace(ids[k], k).second) return {};
  }
  return index;
}

// The permutation that lists `frame`'s grains in reference order, or nullopt when the frame
// does not hold exactly the reference grains.
std::optional<std::vector<std::size_t>> order_like_reference(
    const std::vector<std::int64_t>& reference,
    const std::unordered_map<std::int64_t, std::size_t>& reference_index,
    const std::vector<std::int64_t>& frame) {
  if (frame.size() != reference.size()) return std::nullopt;
  if (frame == reference) return std::vector<std::size_t>{};
  if (reference_index.empty() && !reference.empty()) return std::nullopt;
  std::vector<std::size_t> order(frame.size(), frame.size());
  for (std::size_t i = 0; i < frame.size(); ++i) {
    const auto found = reference_index.find(frame[i]);
    if (found == reference_index.end() || order[found->second] != frame.size()) {
      return std::nullopt;
    }
    order[found->second] = i;
  }
  return order;
}

void plan_snapshots(const RunResult& result, ResultLayout& layout) {
  const std::vector<ParticleSnapshot>& snapshots = result.snapshots;
  std::optional<std::size_t> reference;
  for (std::size_t s = 0; s < snapshots.size() && !reference; ++s) {
    if (snapshot_consistent(snapshots[s])) reference = s;
  }
  if (!reference) {
    if (!snapshots.empty())
      layout.snapshot_warnings.push_back(
          "particles/bed: no snapshot has id, position, velocity and radius of equal length; "
          "no grain frames written");
    return;
  }
  const std::vector<std::int64_t>& ids = snapshots[*reference].id;
  const auto index = index_by_id(ids);
  layout.grains = ids.size();
  for (std::size_t s = 0; s < snapshots.size(); ++s) {
    const ParticleSnapshot& snapshot = snapshots[s];
    std::optional<std::vector<std::size_t>> order;
    if (snapshot_consistent(snapshot)) order = order_like_reference(ids, index, snapshot.id);
    if (order) {
      layout.grain_frames.push_back({s, std::move(*order)});
    } else {
      layout.snapshot_warnings.push_back(
          "particles/bed: snapshot " + std::to_string(s) + " (step " +
          std::to_string(snapshot.step) + ") has " + std::to_string(snapshot.id.size()) +
          " grains that differ from the " + std::to_string(ids.size()) +
          " of the first frame; not written");
    }
  }
}

bool plan_kinematics(const KinematicsSeries& k, std::vector<std::string>& warnings) {
  const std::size_t n = k.step.size();
  const bool ok = k.time.size() == n && k.position.size() == n && k.velocity.size() == n &&
                  k.acceleration.size() == n && k.angular_velocity.size() == n &&
                  k.contact_force.size() == n;
  if (!ok) warnings.push_back("observables/projectile: series of unequal length; not written");
  return ok;
}

bool frames_fit(const auto& frames, std::size_t cells) {
  for (const auto& frame : frames) {
    if (frame.size() != cells) return false;
  }
  return true;
}

void plan_temperature(const TemperatureSlices& t, ResultLayout& layout) {
  const std::size_t frames = t.step.size();
  const std::size_t cells =
      static_cast<std::size_t>(t.grid.nx) * static_cast<std::size_t>(t.grid.ny);
  const bool grid_ok = t.grid.nx >= 0 && t.grid.ny >= 0;
  layout.temperature =
      grid_ok && t.time.size() == frames && t.theta.size() == frames && frames_fit(t.theta, cells);
  if (!layout.temperature) {
    layout.warnings.push_back(
        "observables/granular_temperature_slice: frames do not match the grid or the "
        "step/time series; not written");
    return;
  }
  layout.temperature_counts = t.grain_count.size() == frames && frames_fit(t.grain_count, cells);
  if (!layout.temperature_counts) {
    layout.warnings.push_back(
        "observables/granular_temperature_slice/grain_count: frames do not match theta; "
        "not written");
  }
}

bool plan_height_map(const Grid2D& grid, const std::vector<double>& values, const char* name,
                     std::vector<std::string>& warnings) {
  const bool ok =
      grid.nx >= 0 && grid.ny >= 0 &&
      values.size() == static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny);
  if (!ok) {
    warnings.push_back(std::string("observables/height_map/") + name + ": " +
                       std::to_string(values.size()) + " values for a " + std::to_string(grid.nx) +
                       " x " + std::to_string(grid.ny) + " grid; not written");
  }
  return ok;
}

}  // namespace

ResultLayout plan_result_layout(const RunResult& result) {
  ResultLayout layout;
  plan_snapshots(result, layout);
  layout.warnings = layout.snapshot_warnings;
  layout.kinematics = plan_kinematics(result.kinematics, layout.warnings);
  plan_temperature(result.temperature, layout);
  const HeightMaps& maps = result.height_maps;
  layout.height_initial = plan_height_map(maps.grid, maps.initial, "initial", layout.warnings);
  layout.height_final = plan_height_map(maps.grid, maps.final, "final", layout.warnings);
  layout.crater_profile =
      result.crater_profile.radius.size() == result.crater_profile.height_change.size();
  if (!layout.crater_profile) {
    layout.warnings.push_back(
        "observables/crater_profile: radius and height_change differ in "
        "length; not written");
  }
  return layout;
}

}  // namespace crater::io
