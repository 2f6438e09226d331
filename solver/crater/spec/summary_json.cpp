#include "crater/spec/summary_json.hpp"

#include <google/protobuf/util/json_util.h>

#include <stdexcept>
#include <type_traits>

#include "crater/files/run_summary.hpp"

namespace crater {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

// Puts one entry's value into the field of that name. A name or a type that does not match the
// proto is a programming error in summary_entries (tests/test_run_summary.cpp finds it).
void set_scalar(Message& message, const FieldDescriptor& field, const SummaryValue& value) {
  const google::protobuf::Reflection& r = *message.GetReflection();
  const auto mismatch = [&] {
    return std::logic_error("summary entry " + field.full_name() + " does not match its type");
  };
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          if (field.cpp_type() != FieldDescriptor::CPPTYPE_DOUBLE) throw mismatch();
          r.SetDouble(&message, &field, v);
        } else if constexpr (std::is_same_v<T, std::int64_t>) {
          if (field.cpp_type() != FieldDescriptor::CPPTYPE_INT32) throw mismatch();
          r.SetInt32(&message, &field, static_cast<std::int32_t>(v));
        } else if constexpr (std::is_same_v<T, bool>) {
          if (field.cpp_type() != FieldDescriptor::CPPTYPE_BOOL) throw mismatch();
          r.SetBool(&message, &field, v);
        } else if constexpr (std::is_same_v<T, std::string>) {
          if (field.cpp_type() != FieldDescriptor::CPPTYPE_STRING) throw mismatch();
          r.SetString(&message, &field, v);
        } else if constexpr (std::is_same_v<T, std::vector<double>>) {
          if (!field.is_repeated() || field.cpp_type() != FieldDescriptor::CPPTYPE_DOUBLE) {
            throw mismatch();
          }
          for (double x : v) r.AddDouble(&message, &field, x);
        } else {
          if (!field.is_repeated() || field.cpp_type() != FieldDescriptor::CPPTYPE_STRING) {
            throw mismatch();
          }
          for (const std::string& s : v) r.AddString(&message, &field, s);
        }
      },
      value);
}

void set_entry(Message& message, const std::string& name, const SummaryValue& value) {
  const auto dot = name.find('.');
  const FieldDescriptor* field = message.GetDescriptor()->FindFieldByName(name.substr(0, dot));
  if (field == nullptr) {
    throw std::logic_error("summary entry " + name + " is not a field of " +
                           message.GetDescriptor()->full_name());
  }
  if (dot == std::string::npos) return set_scalar(message, *field, value);
  if (field->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) {
    throw std::logic_error("summary entry " + name + ": " + field->name() + " is not a message");
  }
  set_entry(*message.GetReflection()->MutableMessage(&message, field), name.substr(dot + 1), value);
}

}  // namespace

v1::RunSummary summary_message(const RunResult& result) {
  v1::RunSummary summary;
  for (const SummaryEntry& entry : summary_entries(result)) {
    set_entry(summary, entry.name, entry.value);
  }
  return summary;
}

std::string summary_json(const RunResult& result) {
  const v1::RunSummary summary = summary_message(result);

  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  // Printing a plain message without Any fields cannot fail.
  (void)google::protobuf::util::MessageToJsonString(summary, &json, options);
  return json;
}

}  // namespace crater
