// The contact sub-models' registry (contact/sub_model_registry.hpp) is the one list of forms:
// every registered form is read from and written to the spec under its name, every parameter a
// form reads is refused outside its registered range with a message naming the field and the
// range, and docs/engine.md's tables of forms list exactly the registered ones.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include "crater/contact/contact_forms.hpp"
#include "crater/contact/sub_model_registry.hpp"
#include "crater/spec/spec_adapter.hpp"

namespace crater {
namespace {

// A small valid spec with the given contact_law object.
std::string spec_with_contact_law(const std::string& contact_law) {
  return R"({"materials": {"projectile": {"youngs_modulus": 2e10, "poisson_ratio": 0.3,
                                          "density": 7865}},
             "size_distribution": [{"diameter": 0.001, "count": 100}],
             "projectile": {"diameter": 0.015, "drop_height": 0.1},
             "contact_law": )" +
         contact_law + "}";
}

std::string json_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

// The spec's key for a form of this sub-model.
std::string form_key(RollingModel) { return "rolling"; }
std::string form_key(TangentialModel) { return "tangential"; }

template <typename Model>
Model model_of(const ContactSubModels& law);
template <>
RollingModel model_of(const ContactSubModels& law) {
  return law.rolling;
}
template <>
TangentialModel model_of(const ContactSubModels& law) {
  return law.tangential;
}

// Each form's name, and each of its parameters at a value inside its range, read into the scene
// and back out of the bed spec written from it (the bed hash's key).
template <typename Model>
void expect_round_trips() {
  ASSERT_FALSE(contact_forms<Model>().empty());
  for (const ContactForm<Model>& form : contact_forms<Model>()) {
    std::string law = "{\"" + form_key(form.model) + "\": \"" + std::string(form.name) + "\"";
    std::vector<double> values;
    for (const ContactLawParameter* q : form.parameters) {
      values.push_back(q->range.hi_closed ? q->range.hi : 0.5 * (q->range.lo + q->range.hi));
      law += ", \"" + std::string(q->field) + "\": " + json_number(values.back());
    }
    const SceneConfig scene = scene_from_json(spec_with_contact_law(law + "}"));
    EXPECT_EQ(model_of<Model>(scene.contact_law), form.model) << form.name;
    const ContactSubModels back = bed_contact_law(bed_spec_key(scene));
    EXPECT_EQ(model_of<Model>(back), form.model) << form.name;
    EXPECT_TRUE(back == scene.contact_law) << form.name;
    for (std::size_t k = 0; k < values.size(); ++k) {
      EXPECT_EQ(scene.contact_law.*form.parameters[k]->value, values[k]) << form.name;
    }
  }
}

TEST(ContactRegistry, EachFormRoundTripsItsNameThroughTheSpec) {
  expect_round_trips<TangentialModel>();
  expect_round_trips<RollingModel>();
}

TEST(ContactRegistry, AnUnknownNameIsRefusedListingTheRegisteredOnes) {
  try {
    scene_from_json(spec_with_contact_law(R"({"rolling": "epsd4"})"));
    FAIL() << "accepted";
  } catch (const SpecError& error) {
    EXPECT_EQ(error.field(), "contact_law.rolling");
    for (const ContactForm<RollingModel>& form : contact_forms<RollingModel>()) {
      EXPECT_NE(std::string(error.what()).find(form.name), std::string::npos) << error.what();
    }
  }
}

// Values just outside an interval: at an open end the bound itself, past a closed one a little.
std::vector<double> outside(const Interval& range) {
  std::vector<double> out;
  auto past = [](double bound, double direction) {
    return bound + direction * 1e-6 * std::max(1.0, std::abs(bound));
  };
  if (std::isfinite(range.lo)) out.push_back(range.lo_closed ? past(range.lo, -1) : range.lo);
  if (std::isfinite(range.hi)) out.push_back(range.hi_closed ? past(range.hi, 1) : range.hi);
  return out;
}

template <typename Model>
void expect_ranges_enforced() {
  for (const ContactForm<Model>& form : contact_forms<Model>()) {
    for (const ContactLawParameter* q : form.parameters) {
      const std::string field = "contact_law." + std::string(q->field);
      ASSERT_FALSE(outside(q->range).empty()) << field;
      for (double value : outside(q->range)) {
        const std::string law = "{\"" + form_key(form.model) + "\": \"" + std::string(form.name) +
                                "\", \"" + std::string(q->field) + "\": " + json_number(value) +
                                "}";
        try {
          scene_from_json(spec_with_contact_law(law));
          ADD_FAILURE() << field << " = " << value << " accepted for " << form.name;
        } catch (const SpecError& error) {
          const std::string message = error.what();
          EXPECT_EQ(error.field(), field) << message;
          EXPECT_NE(message.find(field + ": must be in " + interval_text(q->range)),
                    std::string::npos)
              << message;
          EXPECT_NE(message.find(form.name), std::string::npos) << message;
        }
      }
    }
  }
}

TEST(ContactRegistry, AValueOutsideEachParametersRangeIsRefusedNamingFieldAndRange) {
  expect_ranges_enforced<TangentialModel>();
  expect_ranges_enforced<RollingModel>();
}

// The rows of the markdown table whose header's first cell is `header` (the first backquoted
// word of each row's first cell, and the whole row).
struct TableRow {
  std::string name;
  std::string text;
};

std::vector<TableRow> docs_table(const std::string& header) {
  std::ifstream in(std::filesystem::path(CRATER_SOURCE_DIR) / "docs" / "engine.md");
  std::vector<TableRow> rows;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside) {
      inside = line.rfind("| `" + header + "` |", 0) == 0;
      continue;
    }
    if (line.rfind("|", 0) != 0) break;
    if (line.rfind("|---", 0) == 0) continue;
    const std::size_t open = line.find('`'), close = line.find('`', open + 1);
    const std::size_t cell_end = line.find(" |", 1);
    if (open == std::string::npos || close == std::string::npos || close > cell_end) {
      rows.push_back({"", line});  // a row without a name fails the comparison below
    } else {
      rows.push_back({line.substr(open + 1, close - open - 1), line});
    }
  }
  return rows;
}

// In the registry's order, the default (first) marked so; each row names the parameters its form
// reads.
template <typename Model>
void expect_docs_table(const std::string& header) {
  const std::vector<TableRow> rows = docs_table(header);
  std::vector<std::string> documented, registered;
  for (const TableRow& row : rows) documented.push_back(row.name);
  for (const ContactForm<Model>& form : contact_forms<Model>()) {
    registered.emplace_back(form.name);
  }
  ASSERT_EQ(documented, registered) << "docs/engine.md's table of " << header;
  EXPECT_NE(rows.front().text.find("(default)"), std::string::npos) << rows.front().text;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    for (const ContactLawParameter* q : contact_forms<Model>()[k].parameters) {
      // Appended rather than `"literal" + std::string`, which trips GCC 12's false -Wrestrict.
      std::string quoted(1, '`');
      quoted.append(q->field).push_back('`');
      EXPECT_NE(rows[k].text.find(quoted), std::string::npos) << rows[k].text;
    }
  }
}

TEST(ContactRegistry, TheDocsTablesListExactlyTheRegisteredForms) {
  expect_docs_table<TangentialModel>("contact_law.tangential");
  expect_docs_table<RollingModel>("contact_law.rolling");
}

// The loops' instances: one per combination of forms, each found by with_contact_forms.
TEST(ContactRegistry, EveryCombinationOfFormsDispatchesToItsOwnInstance) {
  int combinations = 0;
  for_each_form(TangentialForms{}, [&]<typename T>() {
    for_each_form(RollingForms{}, [&]<typename R>() {
      ContactSubModels forms;
      forms.tangential = T::kModel;
      forms.rolling = R::kModel;
      bool reached = false;
      with_contact_forms(
          forms, [&]<typename Forms>() { reached = std::is_same_v<Forms, ContactForms<T, R>>; });
      EXPECT_TRUE(reached) << T::kName << " + " << R::kName;
      ++combinations;
    });
  });
  EXPECT_EQ(combinations, static_cast<int>(contact_forms<TangentialModel>().size() *
                                           contact_forms<RollingModel>().size()));
}

}  // namespace
}  // namespace crater
