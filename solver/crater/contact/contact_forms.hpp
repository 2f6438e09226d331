// The registered forms of the contact sub-models as the code that does not evaluate contacts
// sees them: the spec adapter, the validation, the results' names, the tests. Defined from the
// registry's lists (sub_model_registry.hpp) in contact_forms.cpp, so the registry's kernels are
// compiled only where contacts are evaluated.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "crater/contact/contact_sub_models.hpp"

namespace crater {

// One registered form, as the code outside the force loops sees it.
template <typename Model>
struct ContactForm {
  Model model;
  std::string_view name;  // in the spec JSON and the summaries ("epsd2", "liggghts", ...)
  HistoryQuantity history;
  std::span<const ContactLawParameter* const> parameters;  // those it reads
};

// The registered forms, in the registry's order (the default first).
template <typename Model>
std::span<const ContactForm<Model>> contact_forms();
template <>
std::span<const ContactForm<RollingModel>> contact_forms<RollingModel>();
template <>
std::span<const ContactForm<TangentialModel>> contact_forms<TangentialModel>();

// Every parameter of any form, once, in the spec's order. Each is validated whichever form runs.
std::span<const ContactLawParameter* const> contact_law_parameters();

// The form registered under a name, if any.
template <typename Model>
std::optional<Model> contact_form_named(std::string_view name) {
  for (const ContactForm<Model>& form : contact_forms<Model>()) {
    if (form.name == name) return form.model;
  }
  return std::nullopt;
}

// "epsd2, epsd, epsd3, angle_spring, none": for error messages.
template <typename Model>
std::string contact_form_names() {
  std::string out;
  for (const ContactForm<Model>& form : contact_forms<Model>()) {
    if (!out.empty()) out += ", ";
    out += form.name;
  }
  return out;
}

const ContactForm<RollingModel>& rolling_form(RollingModel m);
const ContactForm<TangentialModel>& tangential_form(TangentialModel m);
std::string_view rolling_model_name(RollingModel m);
std::string_view tangential_model_name(TangentialModel m);
// "epsd and epsd3's eta_r": what a parameter is, for its range's message.
std::string parameter_note(const ContactLawParameter& parameter);

}  // namespace crater
