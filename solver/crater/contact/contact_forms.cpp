#include "crater/contact/contact_forms.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <vector>

#include "crater/contact/sub_model_registry.hpp"

namespace crater {
namespace {

// The registry's lists as tables of ContactForm, built at compile time.
template <typename Model, typename... Forms>
constexpr std::array<ContactForm<Model>, sizeof...(Forms)> form_table(FormList<Forms...>) {
  return {ContactForm<Model>{Forms::kModel, Forms::kName, Forms::kHistory, Forms::kParameters}...};
}

constexpr auto kTangential = form_table<TangentialModel>(TangentialForms{});
constexpr auto kRolling = form_table<RollingModel>(RollingForms{});

// A name read from a spec must find one form, and each parameter a form reads must be one the
// spec reads and validates.
template <typename Table>
constexpr bool consistent(const Table& table) {
  for (std::size_t a = 0; a < table.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (table[a].name == table[b].name || table[a].model == table[b].model) return false;
    }
    for (const ContactLawParameter* q : table[a].parameters) {
      if (std::find(kContactLawParameters.begin(), kContactLawParameters.end(), q) ==
          kContactLawParameters.end()) {
        return false;
      }
    }
  }
  return true;
}
static_assert(consistent(kTangential), "tangential forms: a name twice or an unlisted parameter");
static_assert(consistent(kRolling), "rolling forms: a name twice or an unlisted parameter");

template <typename Table>
constexpr bool reads(const Table& table, const ContactLawParameter* q) {
  for (const auto& form : table) {
    for (const ContactLawParameter* r : form.parameters) {
      if (r == q) return true;
    }
  }
  return false;
}

// And each parameter the spec reads is read by some form.
constexpr bool every_parameter_read() {
  for (const ContactLawParameter* q : kContactLawParameters) {
    if (!reads(kTangential, q) && !reads(kRolling, q)) return false;
  }
  return true;
}
static_assert(every_parameter_read(), "a contact_law parameter that no form reads");

template <typename Model>
const ContactForm<Model>& form_of(Model m) {
  for (const ContactForm<Model>& form : contact_forms<Model>()) {
    if (form.model == m) return form;
  }
  throw std::logic_error("a contact sub-model form missing from the registry");
}

}  // namespace

template <>
std::span<const ContactForm<RollingModel>> contact_forms<RollingModel>() {
  return kRolling;
}

template <>
std::span<const ContactForm<TangentialModel>> contact_forms<TangentialModel>() {
  return kTangential;
}

std::span<const ContactLawParameter* const> contact_law_parameters() {
  return kContactLawParameters;
}

const ContactForm<RollingModel>& rolling_form(RollingModel m) { return form_of(m); }
const ContactForm<TangentialModel>& tangential_form(TangentialModel m) { return form_of(m); }
std::string_view rolling_model_name(RollingModel m) { return form_of(m).name; }
std::string_view tangential_model_name(TangentialModel m) { return form_of(m).name; }

// The forms that read it, "a", "a and b" or "a, b and c", then its symbol.
std::string parameter_note(const ContactLawParameter& parameter) {
  std::vector<std::string_view> readers;
  auto collect = [&](const auto& forms) {
    for (const auto& form : forms) {
      if (std::ranges::find(form.parameters, &parameter) != form.parameters.end()) {
        readers.push_back(form.name);
      }
    }
  };
  collect(kTangential);
  collect(kRolling);
  std::string note;
  for (std::size_t k = 0; k < readers.size(); ++k) {
    if (k > 0) note += k + 1 == readers.size() ? " and " : ", ";
    note += readers[k];
  }
  return note + "'s " + std::string(parameter.symbol);
}

}  // namespace crater
