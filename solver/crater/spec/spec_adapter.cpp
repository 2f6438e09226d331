#include "crater/spec/spec_adapter.hpp"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numeric>
#include <regex>
#include <stdexcept>
#include <vector>

#include "crater/contact/contact_forms.hpp"
#include "crater/spec/spec_json_shape.hpp"
#include "crater/v1/scene.pb.h"

namespace crater {
namespace {

namespace pb = ::google::protobuf;

constexpr double kFractionTolerance = 1e-6;

[[noreturn]] void fail(const std::string& field, const std::string& problem) {
  throw SpecError(field, field + ": " + problem);
}

// ---------------------------------------------------------------------------------------------
// JSON → SceneSpec

// The field a failed typed parse complains about, as a dotted path ("" if none), read from
// protobuf 3.21's wording: "(projectile) diamter: Cannot find field.", "dropHeight: Cannot find
// field." (top level) or "(bed.seed): invalid value -1 for type TYPE_UINT64". The tests pin it.
std::string failing_field(const std::string& message) {
  static const std::regex located(R"(^\(([A-Za-z0-9_.\[\]]+)\)(?: ([A-Za-z0-9_]+))?:)");
  static const std::regex top_level(R"(^([A-Za-z0-9_]+): Cannot find field)");
  std::smatch match;
  if (std::regex_search(message, match, located)) {
    return match[2].matched ? match[1].str() + "." + match[2].str() : match[1].str();
  }
  if (std::regex_search(message, match, top_level)) return match[1].str();
  return "";  // malformed JSON, or not an object
}

// protobuf's complaint with its "(projectile) diamter:" locator replaced by the field's path.
std::string without_locator(const std::string& message) {
  static const std::regex locator(R"(^(\([A-Za-z0-9_.\[\]]+\))?(?: ?[A-Za-z0-9_]+)?: ?)");
  return std::regex_replace(message, locator, "", std::regex_constants::format_first_only);
}

v1::SceneSpec parse_spec(const std::string& json) {
  // Duplicate keys, loose bools, wrong types and bad UTF-8 are refused here, naming the field.
  check_spec_json_shape(json, *v1::SceneSpec::descriptor());
  v1::SceneSpec spec;
  pb::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = pb::util::JsonStringToMessage(json, &spec, options);
  if (status.ok()) return spec;
  // Whatever the strict reading let through and protobuf still refuses.
  const std::string message(status.message().data(), status.message().size());
  const std::string field = failing_field(message);
  if (field.empty()) throw SpecError("", "not a valid spec: " + message);
  throw SpecError(field, field + ": " + without_locator(message));
}

// ---------------------------------------------------------------------------------------------
// SceneSpec → SceneConfig: an absent optional field keeps SceneConfig's default.

template <typename T, typename U>
void take(bool present, const U& value, T& target) {
  if (present) target = static_cast<T>(value);
}

void read_material(const v1::Material& in, Material& out) {
  take(in.has_youngs_modulus(), in.youngs_modulus(), out.youngs_modulus);
  take(in.has_poisson_ratio(), in.poisson_ratio(), out.poisson_ratio);
  take(in.has_density(), in.density(), out.density);
}

void read_coefficients(const v1::PairCoefficients& in, PairCoefficients& out) {
  take(in.has_restitution(), in.restitution(), out.restitution);
  take(in.has_friction(), in.friction(), out.friction);
  take(in.has_rolling_friction(), in.rolling_friction(), out.rolling_friction);
}

// A form's name, looked up in the registry (contact/sub_model_registry.hpp).
template <typename Model>
void read_form(bool present, const std::string& name, const char* field, Model& out) {
  if (!present) return;
  const std::optional<Model> model = contact_form_named<Model>(name);
  if (!model) {
    fail(field,
         "must be one of " + contact_form_names<Model>() + ", got \"" + printable(name) + "\"");
  }
  out = *model;
}

// ContactLaw's field of a registered parameter (a double, by its name).
const pb::FieldDescriptor& parameter_field(const ContactLawParameter& parameter) {
  const pb::FieldDescriptor* field =
      v1::ContactLaw::descriptor()->FindFieldByName(std::string(parameter.field));
  if (field == nullptr || field->cpp_type() != pb::FieldDescriptor::CPPTYPE_DOUBLE) {
    throw std::logic_error("contact_law." + std::string(parameter.field) +
                           ": registered but not a double field of scene.proto's ContactLaw");
  }
  return *field;
}

void read_contact_law(const v1::ContactLaw& in, ContactSubModels& out) {
  read_form(in.has_rolling(), in.rolling(), "contact_law.rolling", out.rolling);
  read_form(in.has_tangential(), in.tangential(), "contact_law.tangential", out.tangential);
  const pb::Reflection& reflection = *in.GetReflection();
  for (const ContactLawParameter* parameter : contact_law_parameters()) {
    const pb::FieldDescriptor& field = parameter_field(*parameter);
    take(reflection.HasField(in, &field), reflection.GetDouble(in, &field), out.*parameter->value);
  }
}

std::string class_field(int index, const char* name) {
  return "size_distribution[" + std::to_string(index) + "]." + name;
}

// Checks the fractions form a distribution and returns total_count.
std::int64_t check_fractions(const v1::SceneSpec& spec) {
  double sum = 0.0;
  for (int i = 0; i < spec.size_distribution_size(); ++i) {
    const v1::SizeClass& c = spec.size_distribution(i);
    if (c.has_count()) {
      fail(class_field(i, "count"),
           "give either a count for every class or a fraction for every class (with "
           "total_count), not both");
    }
    if (!c.has_fraction()) fail(class_field(i, "fraction"), "missing (other classes have one)");
    if (!(c.fraction() > 0.0 && c.fraction() <= 1.0)) {
      fail(class_field(i, "fraction"),
           "must be in (0, 1], got " + format_spec_number(c.fraction()));
    }
    sum += c.fraction();
  }
  if (std::abs(sum - 1.0) > kFractionTolerance) {
    fail("size_distribution",
         "fractions must sum to 1 (within 1e-6), got " + format_spec_number(sum));
  }
  if (!spec.has_total_count()) fail("total_count", "required when size classes give fractions");
  if (spec.total_count() < 1 || spec.total_count() > kMaxSceneGrains) {
    fail("total_count", "must be in [1, " + std::to_string(kMaxSceneGrains) + "], got " +
                            std::to_string(spec.total_count()));
  }
  return spec.total_count();
}

// Largest-remainder rounding: counts are within one of fraction × total and sum to total.
std::vector<std::int64_t> apportion(const v1::SceneSpec& spec, std::int64_t total) {
  const int n = spec.size_distribution_size();
  double sum = 0.0;
  for (const v1::SizeClass& c : spec.size_distribution()) sum += c.fraction();
  std::vector<std::int64_t> counts(static_cast<std::size_t>(n));
  std::vector<double> remainder(counts.size());
  std::int64_t assigned = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double exact =
        spec.size_distribution(static_cast<int>(i)).fraction() / sum * static_cast<double>(total);
    counts[i] = static_cast<std::int64_t>(std::floor(exact));
    remainder[i] = exact - static_cast<double>(counts[i]);
    assigned += counts[i];
  }
  std::vector<std::size_t> order(counts.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return remainder[a] > remainder[b]; });
  // Σ floor(exact) is within n of total, so at most one extra grain per class.
  for (std::size_t k = 0; assigned < total; ++k, ++assigned) ++counts[order[k % order.size()]];
  return counts;
}

std::vector<SizeClass> read_size_distribution(const v1::SceneSpec& spec) {
  std::vector<SizeClass> classes(static_cast<std::size_t>(spec.size_distribution_size()));
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const v1::SizeClass& c = spec.size_distribution(static_cast<int>(i));
    take(c.has_diameter(), c.diameter(), classes[i].diameter);
    take(c.has_count(), c.count(), classes[i].count);
  }
  const bool fractions =
      std::any_of(spec.size_distribution().begin(), spec.size_distribution().end(),
                  [](const v1::SizeClass& c) { return c.has_fraction(); });
  if (!fractions) {
    if (spec.has_total_count()) {
      fail("total_count", "only with fractions: with counts the total is their sum");
    }
    return classes;  // missing counts stay 0 and are refused by validate_scene
  }
  const std::vector<std::int64_t> counts = apportion(spec, check_fractions(spec));
  for (std::size_t i = 0; i < classes.size(); ++i) {
    classes[i].count = counts[i];
    if (counts[i] == 0) {
      fail(class_field(static_cast<int>(i), "fraction"),
           "gives no grain of total_count " + std::to_string(spec.total_count()));
    }
  }
  return classes;
}

void read_container(const v1::Container& in, Container& out) {
  take(in.has_diameter(), in.diameter(), out.diameter);
  take(in.has_height(), in.height(), out.height);
}

// The trim rule's spec name: "centres" or "whole_grains" (scene.proto, BedPreparation).
TrimRule trim_rule_named(const std::string& name) {
  if (name == "centres") return TrimRule::kCentres;
  if (name == "whole_grains") return TrimRule::kWholeGrains;
  fail("bed.trim_rule",
       "must be one of \"centres\", \"whole_grains\", got \"" + printable(name) + "\"");
}

void read_bed(const v1::BedPreparation& in, BedPreparation& out) {
  take(in.has_seed(), in.seed(), out.seed);
  take(in.has_insertion_packing_fraction(), in.insertion_packing_fraction(),
       out.insertion_packing_fraction);
  take(in.has_settling_friction(), in.settling_friction(), out.settling_friction);
  take(in.has_settle_energy_ratio(), in.settle_energy_ratio(), out.settle_energy_ratio);
  take(in.has_max_settle_time(), in.max_settle_time(), out.max_settle_time);
  take(in.has_relax_time(), in.relax_time(), out.relax_time);
  take(in.has_trim(), in.trim(), out.trim);
  take(in.has_target_packing_fraction(), in.target_packing_fraction(), out.target_packing_fraction);
  take(in.has_settling_stiffness_scale(), in.settling_stiffness_scale(),
       out.settling_stiffness_scale);
  take(in.has_insertion_diameter(), in.insertion_diameter(), out.insertion_diameter);
  take(in.has_rayleigh_fraction(), in.rayleigh_fraction(), out.rayleigh_fraction);
  if (in.has_trim_rule()) out.trim_rule = trim_rule_named(in.trim_rule());
  take(in.has_trim_depth(), in.trim_depth(), out.trim_depth);
}

void read_projectile(const v1::Projectile& in, Projectile& out) {
  take(in.has_diameter(), in.diameter(), out.diameter);
  take(in.has_drop_height(), in.drop_height(), out.drop_height);
  take(in.has_impact_speed(), in.impact_speed(), out.impact_speed);
  if (in.has_spin()) out.spin = Vec3(in.spin().x(), in.spin().y(), in.spin().z());
  take(in.impact_point().has_x(), in.impact_point().x(), out.impact_x);
  take(in.impact_point().has_z(), in.impact_point().z(), out.impact_z);
}

void read_numerics(const v1::Numerics& in, Numerics& out) {
  take(in.has_time_step(), in.time_step(), out.time_step);
  take(in.has_rayleigh_fraction(), in.rayleigh_fraction(), out.rayleigh_fraction);
  take(in.has_skin_fraction(), in.skin_fraction(), out.skin_fraction);
  take(in.has_gravity(), in.gravity(), out.gravity);
  take(in.has_max_overlap_fraction(), in.max_overlap_fraction(), out.max_overlap_fraction);
  take(in.has_checkpoint_interval(), in.checkpoint_interval(), out.checkpoint_interval);
  // Unset, the default is capped at the cells' reach (validate_numerics), so that a thick skin
  // alone does not make a spec invalid through a field its author never wrote.
  if (in.has_hot_skin_factor()) {
    out.hot_skin_factor = in.hot_skin_factor();
  } else {
    out.hot_skin_factor = std::min(Numerics::kDefaultHotSkinFactor, 1.0 + 1.0 / out.skin_fraction);
  }
}

void read_outputs(const v1::Outputs& in, Outputs& out) {
  take(in.has_kinematics_interval(), in.kinematics_interval(), out.kinematics_interval);
  take(in.has_field_interval(), in.field_interval(), out.field_interval);
  take(in.has_field_cell_size(), in.field_cell_size(), out.field_cell_size);
  take(in.has_height_map_cell_size(), in.height_map_cell_size(), out.height_map_cell_size);
  take(in.has_acceleration_window(), in.acceleration_window(), out.acceleration_window);
  take(in.has_progress_interval(), in.progress_interval(), out.progress_interval);
  take(in.has_frame_interval(), in.frame_interval(), out.frame_interval);
}

void read_stop(const v1::StopCriteria& in, StopCriteria& out) {
  take(in.has_max_time(), in.max_time(), out.max_time);
  take(in.has_rest_speed(), in.rest_speed(), out.rest_speed);
  take(in.has_rest_duration(), in.rest_duration(), out.rest_duration);
  take(in.has_bed_energy_ratio(), in.bed_energy_ratio(), out.bed_energy_ratio);
}

void read_model(const v1::ModelReduction& in, ModelReduction& out) {
  take(in.has_stiffness_scale(), in.stiffness_scale(), out.stiffness_scale);
  const v1::Quiescence& q = in.quiescence();
  take(q.has_enabled(), q.enabled(), out.quiescence.enabled);
  take(q.has_speed_fraction(), q.speed_fraction(), out.quiescence.speed_fraction);
  take(q.has_quiet_steps(), q.quiet_steps(), out.quiescence.quiet_steps);
  take(q.has_force_fraction(), q.force_fraction(), out.quiescence.force_fraction);
  const v1::AutoSize& a = in.auto_size();
  take(a.has_enabled(), a.enabled(), out.auto_size.enabled);
  take(a.has_diameter_margin(), a.diameter_margin(), out.auto_size.diameter_margin);
  take(a.has_depth_margin(), a.depth_margin(), out.auto_size.depth_margin);
  take(a.has_repose_friction(), a.repose_friction(), out.auto_size.repose_friction);
  take(in.has_error_bound(), in.error_bound(), out.error_bound);
  // A model chosen by its error bound replaces the knobs: both at once would be ambiguous.
  const bool knobs = in.has_stiffness_scale() || in.has_quiescence() || in.has_auto_size();
  if (in.error_bound() > 0.0 && knobs) {
    fail("model.error_bound",
         "with error_bound > 0 the model is chosen from the measured catalogue; remove "
         "model.stiffness_scale, model.quiescence and model.auto_size");
  }
}

// scene.proto: "The projectile has no default material": every field of it must be given.
void read_projectile_material(const v1::Materials& in, Material& out) {
  const char* kExample = " (steel: youngs_modulus 2e11, poisson_ratio 0.3, density 7865)";
  if (!in.has_projectile()) {
    fail("materials.projectile",
         std::string("required: the projectile has no default material; give "
                     "youngs_modulus, poisson_ratio and density") +
             kExample);
  }
  const v1::Material& m = in.projectile();
  if (!m.has_youngs_modulus())
    fail("materials.projectile.youngs_modulus", std::string("required") + kExample);
  if (!m.has_poisson_ratio())
    fail("materials.projectile.poisson_ratio", std::string("required") + kExample);
  if (!m.has_density()) fail("materials.projectile.density", std::string("required") + kExample);
  read_material(m, out);
}

SceneConfig scene_from_spec(const v1::SceneSpec& spec) {
  SceneConfig config;
  take(spec.has_name(), spec.name(), config.name);
  read_material(spec.materials().grain(), config.grain_material);
  read_projectile_material(spec.materials(), config.projectile.material);
  read_material(spec.materials().wall(), config.wall_material);
  read_coefficients(spec.coefficients().grain_grain(), config.grain_grain);
  read_coefficients(spec.coefficients().grain_projectile(), config.grain_projectile);
  read_coefficients(spec.coefficients().grain_wall(), config.grain_wall);
  read_contact_law(spec.contact_law(), config.contact_law);
  config.size_distribution = read_size_distribution(spec);
  read_container(spec.container(), config.container);
  read_bed(spec.bed(), config.bed);
  read_projectile(spec.projectile(), config.projectile);
  read_numerics(spec.numerics(), config.numerics);
  read_outputs(spec.outputs(), config.outputs);
  read_stop(spec.stop(), config.stop);
  read_model(spec.model(), config.model);
  return config;
}

// ---------------------------------------------------------------------------------------------
// SceneConfig → the bed-defining part of a SceneSpec (every field set, so the key does not
// change when a default does).

void write_material(const Material& in, v1::Material& out) {
  out.set_youngs_modulus(in.youngs_modulus);
  out.set_poisson_ratio(in.poisson_ratio);
  out.set_density(in.density);
}

void write_coefficients(const PairCoefficients& in, v1::PairCoefficients& out) {
  out.set_restitution(in.restitution);
  out.set_friction(in.friction);
  out.set_rolling_friction(in.rolling_friction);
}

void write_contact_law(const ContactSubModels& in, v1::ContactLaw& out) {
  out.set_rolling(std::string(rolling_model_name(in.rolling)));
  out.set_tangential(std::string(tangential_model_name(in.tangential)));
  const pb::Reflection& reflection = *out.GetReflection();
  for (const ContactLawParameter* parameter : contact_law_parameters()) {
    reflection.SetDouble(&out, &parameter_field(*parameter), in.*parameter->value);
  }
}

void write_bed(const BedPreparation& in, v1::BedPreparation& out) {
  out.set_seed(in.seed);
  out.set_insertion_packing_fraction(in.insertion_packing_fraction);
  out.set_settling_friction(in.settling_friction);
  out.set_settle_energy_ratio(in.settle_energy_ratio);
  out.set_max_settle_time(in.max_settle_time);
  out.set_relax_time(in.relax_time);
  out.set_trim(in.trim);
  out.set_target_packing_fraction(in.target_packing_fraction);
  out.set_settling_stiffness_scale(in.settling_stiffness_scale);
  // Only when set: 0 is no default that could change (it means the container's column), and
  // leaving it out keeps the hashes of every bed prepared before the field existed.
  if (in.insertion_diameter > 0.0) out.set_insertion_diameter(in.insertion_diameter);
  if (in.rayleigh_fraction > 0.0) out.set_rayleigh_fraction(in.rayleigh_fraction);
  // The same for the trim's rule and depth: their defaults are every earlier bed's trim, and
  // an untrimmed bed is the same bed whatever they say.
  if (in.trim && in.trim_rule == TrimRule::kWholeGrains) out.set_trim_rule("whole_grains");
  if (in.trim && in.trim_depth > 0.0) out.set_trim_depth(in.trim_depth);
}

v1::SceneSpec bed_spec(const SceneConfig& config) {
  v1::SceneSpec spec;
  write_material(config.grain_material, *spec.mutable_materials()->mutable_grain());
  write_material(config.wall_material, *spec.mutable_materials()->mutable_wall());
  write_coefficients(config.grain_grain, *spec.mutable_coefficients()->mutable_grain_grain());
  write_coefficients(config.grain_wall, *spec.mutable_coefficients()->mutable_grain_wall());
  write_contact_law(config.contact_law, *spec.mutable_contact_law());
  for (const SizeClass& c : config.size_distribution) {
    v1::SizeClass* out = spec.add_size_distribution();
    out->set_diameter(c.diameter);
    out->set_count(c.count);
  }
  spec.mutable_container()->set_diameter(config.container.diameter);
  spec.mutable_container()->set_height(config.container.height);
  write_bed(config.bed, *spec.mutable_bed());
  v1::Numerics* numerics = spec.mutable_numerics();
  numerics->set_time_step(config.numerics.time_step);
  numerics->set_rayleigh_fraction(config.numerics.rayleigh_fraction);
  numerics->set_skin_fraction(config.numerics.skin_fraction);
  numerics->set_gravity(config.numerics.gravity);
  return spec;
}

// Throws std::ios_base::failure (errno tells why) when the file cannot be opened or read;
// libstdc++'s filebuf throws it on a read error such as reading a directory.
std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw std::ios_base::failure("cannot open");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

SceneConfig scene_from_json(const std::string& json) {
  SceneConfig config = scene_from_spec(parse_spec(json));
  config.spec_json = json;
  validate_scene(config);
  return config;
}

SceneConfig load_scene_file(const std::string& path) {
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const std::ios_base::failure&) {
    throw SpecError("", "spec: cannot read scene file " + path + ": " + std::strerror(errno));
  }
  try {
    return scene_from_json(text);
  } catch (const SpecError& error) {
    throw SpecError(error.field(), path + ": " + error.what());
  }
}

std::string bed_spec_key(const SceneConfig& config) {
  pb::util::JsonPrintOptions options;
  options.add_whitespace = false;
  options.preserve_proto_field_names = true;
  std::string key;
  // Printing a fully built message cannot fail.
  (void)pb::util::MessageToJsonString(bed_spec(config), &key, options);
  return key;
}

double bed_grain_youngs_modulus(const std::string& bed_spec_json) {
  v1::SceneSpec spec;
  pb::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;
  if (!pb::util::JsonStringToMessage(bed_spec_json, &spec, options).ok()) return 0.0;
  return spec.materials().grain().youngs_modulus();
}

ContactSubModels bed_contact_law(const std::string& bed_spec_json) {
  v1::SceneSpec spec;
  pb::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;
  ContactSubModels law;
  if (!pb::util::JsonStringToMessage(bed_spec_json, &spec, options).ok()) return law;
  if (!spec.has_contact_law()) {
    law.rolling = RollingModel::kAngleSpring;
    law.tangential = TangentialModel::kCappedSpringDashpot;
    return law;
  }
  try {
    read_contact_law(spec.contact_law(), law);
  } catch (const SpecError&) {
  }
  return law;
}

std::string bed_spec_hash(const SceneConfig& config) {
  std::uint64_t hash = 14695981039346656037ULL;  // FNV-1a 64 offset basis
  std::string key = bed_spec_key(config);
  // Beds settled softer are stiffened in stages since December 2026: one stiffened before, in a
  // single jump of the moduli, must not come from a cache for one of today's.
  if (config.bed.settling_stiffness_scale < 1.0) key += "|stiffened in stages";
  for (const char c : key) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;  // FNV prime
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text(16, '0');
  for (int i = 15; i >= 0; --i, hash >>= 4) text[static_cast<std::size_t>(i)] = kHex[hash & 0xf];
  return text;
}

}  // namespace crater
