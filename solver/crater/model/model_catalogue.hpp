// The measured speed/accuracy catalogue (docs/model/model_catalogue.csv, written by
// deploy/bench/model_error.py and compiled in): one row per reduced model, with its speed-up
// over the finest model and its errors against it, so that a spec can ask for an error bound
// instead of naming knobs.
#pragma once

#include <string>
#include <vector>

namespace crater {

struct CatalogueModel {
  std::string name;
  double stiffness_scale = 1.0;
  double rayleigh_fraction = 0.1;
  double quiescence_speed_fraction = 0.0;  // 0: quiescence off
  double quiescence_force_fraction = 0.0;
  int quiescence_quiet_steps = 50;
  bool auto_size = false;
  double bed_energy_ratio = 0.0;  // > 0: stop.bed_energy_ratio of the model (an earlier stop)
  double speedup = 1.0;           // CPU time of the finest model over this one's
  double error = 0.0;             // largest relative error of δ, D_c and a_y,peak (mean over beds)
};

// Parses the catalogue CSV (header row, then one model per row). Throws std::runtime_error
// naming the line on a malformed row.
std::vector<CatalogueModel> parse_model_catalogue(const std::string& csv);

// The compiled-in catalogue.
const std::vector<CatalogueModel>& measured_models();

// The fastest model whose error is within the bound; the finest (the row with speedup 1 and
// error 0, always present) when none is.
CatalogueModel cheapest_within(const std::vector<CatalogueModel>& models, double error_bound);

}  // namespace crater
