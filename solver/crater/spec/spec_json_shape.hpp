// A strict first reading of a spec's JSON text, before protobuf's parser sees it, so that every
// refusal names its field in the spec's own terms ("projectile.drop_height: ...") and nothing
// is read loosely. Protobuf 3.21's parser lets the last of two equal keys win silently, reads
// the string "yes" as true, and words its errors "(projectile) diamter: Cannot find field.";
// this check refuses:
//   - text that is not JSON (RFC 8259) or not UTF-8 (field "", with line and column),
//   - a key given twice in one object (also as its lowerCamel name),
//   - an unknown field,
//   - a value of the wrong JSON type: a bool that is not true/false, a string field that is not
//     a string, a number field that is not a number ("NaN", "Infinity" and "-Infinity" are
//     allowed for doubles and then refused by the range checks, which name the field), an
//     integer that is fractional, negative where unsigned, or out of its type's range
//     (int64/uint64 may be decimal strings, as protobuf's JSON printers write them), an
//     unknown enum name, a message that is not an object, a repeated field that is not an array.
// null stands for an absent field, as in protobuf's JSON mapping.
#pragma once

#include <google/protobuf/descriptor.h>

#include <string>

namespace crater {

// Throws SpecError (scene_validation.hpp) naming the dotted path of the offending field
// ("size_distribution[1].count"), or "" for text that is not JSON.
void check_spec_json_shape(const std::string& json, const google::protobuf::Descriptor& message);

// text with its control characters as \uXXXX, for messages: an exception's what() would end at
// a NUL a key or a value held (found by fuzz_spec_json, issue 32), and a message should show it.
std::string printable(const std::string& text);

}  // namespace crater
