// "did you mean drop_height?" for a mistyped field name: the message's field nearest to the
// unknown key by edit distance, when it is near enough to be a typo.
#pragma once

#include <google/protobuf/descriptor.h>

#include <string>

namespace crater {

// Edit distance with adjacent transpositions counted as one edit ("heigth" → "height": 1).
std::size_t edit_distance(const std::string& a, const std::string& b);

// " (did you mean drop_height?)" naming the field of `message` (by its proto name; lowerCamel
// names count too) nearest to `key`, or "" when none is within a typo's distance.
std::string did_you_mean(const google::protobuf::Descriptor& message, const std::string& key);

}  // namespace crater
