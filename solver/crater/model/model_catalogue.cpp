#include "crater/model/model_catalogue.hpp"

#include <map>
#include <sstream>
#include <stdexcept>

namespace crater {

extern const char* const kModelCatalogueCsv;  // generated from docs/model/model_catalogue.csv

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  return cells;
}

}  // namespace

std::vector<CatalogueModel> parse_model_catalogue(const std::string& csv) {
  std::stringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> column;
  const std::vector<std::string> header = split(line);
  for (std::size_t k = 0; k < header.size(); ++k) column[header[k]] = k;
  for (const char* needed :
       {"name", "stiffness_scale", "rayleigh_fraction", "quiescence_speed_fraction",
        "quiescence_force_fraction", "quiescence_quiet_steps", "auto_size", "bed_energy_ratio",
        "speedup", "err_max"}) {
    if (!column.count(needed))
      throw std::runtime_error(std::string("model catalogue: no column ") + needed);
  }
  std::vector<CatalogueModel> models;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size()) {
      throw std::runtime_error("model catalogue line " + std::to_string(number) + ": " +
                               std::to_string(cells.size()) + " cells, header has " +
                               std::to_string(header.size()));
    }
    auto at = [&](const char* name) { return cells[column.at(name)]; };
    CatalogueModel m;
    m.name = at("name");
    m.stiffness_scale = std::stod(at("stiffness_scale"));
    m.rayleigh_fraction = std::stod(at("rayleigh_fraction"));
    m.quiescence_speed_fraction = std::stod(at("quiescence_speed_fraction"));
    m.quiescence_force_fraction = std::stod(at("quiescence_force_fraction"));
    m.quiescence_quiet_steps = std::stoi(at("quiescence_quiet_steps"));
    m.auto_size = at("auto_size") == "1";
    m.bed_energy_ratio = std::stod(at("bed_energy_ratio"));
    m.speedup = std::stod(at("speedup"));
    m.error = std::stod(at("err_max"));
    models.push_back(m);
  }
  return models;
}

const std::vector<CatalogueModel>& measured_models() {
  static const std::vector<CatalogueModel> models = parse_model_catalogue(kModelCatalogueCsv);
  return models;
}

CatalogueModel cheapest_within(const std::vector<CatalogueModel>& models, double error_bound) {
  CatalogueModel best;  // the finest model: no reduction (the catalogue's own row when it has one)
  best.name = "finest";
  for (const CatalogueModel& m : models) {
    if (m.name == "finest") best = m;
  }
  for (const CatalogueModel& m : models) {
    if (m.error <= error_bound && m.speedup > best.speedup) best = m;
  }
  return best;
}

}  // namespace crater
