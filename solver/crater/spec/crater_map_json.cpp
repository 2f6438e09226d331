#include "crater/spec/crater_map_json.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace crater {
namespace {

// JSON has no NaN: an empty cell becomes null. Nine digits keep a micrometre of a metre-scale
// height.
void append_number(std::ostringstream& out, double value) {
  if (!std::isfinite(value)) {
    out << "null";
    return;
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  out << text;
}

void append_array(std::ostringstream& out, const std::vector<double>& values) {
  out << '[';
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out << ',';
    append_number(out, values[i]);
  }
  out << ']';
}

std::vector<double> height_change(const HeightMaps& maps) {
  std::vector<double> change(maps.final.size(), NAN);
  if (maps.initial.size() != maps.final.size()) return change;
  for (std::size_t i = 0; i < change.size(); ++i) change[i] = maps.final[i] - maps.initial[i];
  return change;
}

}  // namespace

std::string crater_map_json(const HeightMaps& maps, const CraterProfile& profile) {
  std::ostringstream out;
  out << "{\"grid\": {\"nx\": " << maps.grid.nx << ", \"nz\": " << maps.grid.ny
      << ", \"origin_x_m\": ";
  append_number(out, maps.grid.origin_u);
  out << ", \"origin_z_m\": ";
  append_number(out, maps.grid.origin_v);
  out << ", \"cell_m\": ";
  append_number(out, maps.grid.cell);
  out << "},\n \"height_change_m\": ";
  append_array(out, height_change(maps));
  out << ",\n \"profile\": {\"radius_m\": ";
  append_array(out, profile.radius);
  out << ", \"height_change_m\": ";
  append_array(out, profile.height_change);
  out << "}}\n";
  return out.str();
}

}  // namespace crater
