#include "crater/spec/field_suggestion.hpp"

#include <algorithm>
#include <cctype>
#include <vector>

namespace crater {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::size_t edit_distance(const std::string& a, const std::string& b) {
  // Optimal string alignment: three rows of the Levenshtein table plus transpositions.
  const std::size_t n = b.size();
  std::vector<std::size_t> before(n + 1), previous(n + 1), current(n + 1);
  for (std::size_t j = 0; j <= n; ++j) previous[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= n; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        current[j] = std::min(current[j], before[j - 2] + 1);
      }
    }
    before.swap(previous);
    previous.swap(current);
  }
  return previous[n];
}

std::string did_you_mean(const google::protobuf::Descriptor& message, const std::string& key) {
  // A typo: a few edits, fewer for short names (so "x" does not suggest "z").
  const std::size_t limit = 1 + key.size() / 4;
  const std::string wanted = lower(key);
  std::size_t best = limit + 1;
  std::string suggestion;
  for (int k = 0; k < message.field_count(); ++k) {
    const auto* f = message.field(k);
    const std::size_t d = std::min(edit_distance(wanted, lower(f->name())),
                                   edit_distance(wanted, lower(f->json_name())));
    if (d < best) {
      best = d;
      suggestion = f->name();
    }
  }
  return suggestion.empty() ? "" : " (did you mean " + suggestion + "?)";
}

}  // namespace crater
