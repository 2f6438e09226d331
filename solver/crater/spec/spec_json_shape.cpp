#include "crater/spec/spec_json_shape.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <string_view>

#include "crater/admission/scene_validation.hpp"
#include "crater/spec/field_suggestion.hpp"

namespace crater {
namespace {

namespace pb = ::google::protobuf;
using Field = pb::FieldDescriptor;

constexpr int kMaxDepth = 64;  // the spec nests 4 deep; deeper is an attack or an accident

// A JSON scalar as read: its kind and its text (a string's decoded value, a number's literal).
struct Scalar {
  enum Kind { kString, kNumber, kTrue, kFalse, kNull } kind;
  std::string text;
};

std::string shown(const Scalar& v) {
  switch (v.kind) {
    case Scalar::kString: {
      std::string quoted(1, '"');  // appended, not `"\"" + ...`: GCC 12's -Wrestrict misfires
      quoted += printable(v.text);
      return quoted += '"';
    }
    case Scalar::kNumber:
      return v.text;
    case Scalar::kTrue:
      return "true";
    case Scalar::kFalse:
      return "false";
    case Scalar::kNull:
      return "null";
  }
  return "";
}

[[noreturn]] void refuse(const std::string& path, const std::string& problem) {
  throw SpecError(path, path + ": " + problem);
}

bool is_integer_literal(std::string_view text) {
  if (!text.empty() && text.front() == '-') text.remove_prefix(1);
  return !text.empty() && text.find_first_not_of("0123456789") == std::string_view::npos;
}

// An integer field's value: a JSON integer, or (64-bit types) a decimal string, in range.
void check_integer(const Field& f, const std::string& path, const Scalar& v) {
  const bool wide = f.cpp_type() == Field::CPPTYPE_INT64 || f.cpp_type() == Field::CPPTYPE_UINT64;
  const bool is_unsigned =
      f.cpp_type() == Field::CPPTYPE_UINT32 || f.cpp_type() == Field::CPPTYPE_UINT64;
  const bool literal = v.kind == Scalar::kNumber || (wide && v.kind == Scalar::kString);
  const char* what = is_unsigned ? "a non-negative integer" : "an integer";
  if (!literal || !is_integer_literal(v.text))
    refuse(path, std::string("must be ") + what + ", got " + shown(v));
  if (is_unsigned && v.text.front() == '-')
    refuse(path, std::string("must be ") + what + ", got " + shown(v));
  std::int64_t lo = std::numeric_limits<std::int32_t>::min(),
               hi = std::numeric_limits<std::int32_t>::max();
  if (f.cpp_type() == Field::CPPTYPE_INT64) {
    lo = std::numeric_limits<std::int64_t>::min();
    hi = std::numeric_limits<std::int64_t>::max();
  }
  if (f.cpp_type() == Field::CPPTYPE_UINT32) lo = 0, hi = std::numeric_limits<std::uint32_t>::max();
  const char* begin = v.text.data();
  const char* end = begin + v.text.size();
  bool fits = false;
  if (f.cpp_type() == Field::CPPTYPE_UINT64) {
    std::uint64_t value = 0;
    fits = std::from_chars(begin, end, value).ec == std::errc();
  } else {
    std::int64_t value = 0;
    fits = std::from_chars(begin, end, value).ec == std::errc() && value >= lo && value <= hi;
  }
  if (!fits)
    refuse(path, "integer " + v.text + " is out of range for " + std::string(f.type_name()));
}

void check_scalar(const Field& f, const std::string& path, const Scalar& v) {
  if (v.kind == Scalar::kNull) return;  // absent
  switch (f.cpp_type()) {
    case Field::CPPTYPE_BOOL:
      if (v.kind != Scalar::kTrue && v.kind != Scalar::kFalse)
        refuse(path, "must be true or false, got " + shown(v));
      return;
    case Field::CPPTYPE_STRING:
      if (v.kind != Scalar::kString) refuse(path, "must be a string, got " + shown(v));
      return;
    case Field::CPPTYPE_DOUBLE:
    case Field::CPPTYPE_FLOAT:
      if (v.kind == Scalar::kNumber && std::isinf(std::strtod(v.text.c_str(), nullptr))) {
        refuse(path, "must be a finite number, got " + v.text + " (beyond the range of a double)");
      }
      if (v.kind == Scalar::kNumber) return;
      if (v.kind == Scalar::kString &&
          (v.text == "NaN" || v.text == "Infinity" || v.text == "-Infinity"))
        return;
      refuse(path, "must be a number, got " + shown(v));
    case Field::CPPTYPE_ENUM:
      if (v.kind == Scalar::kString && f.enum_type()->FindValueByName(v.text)) return;
      if (v.kind == Scalar::kNumber && is_integer_literal(v.text)) return;
      refuse(path,
             "must be one of the names of " + f.enum_type()->full_name() + ", got " + shown(v));
    case Field::CPPTYPE_MESSAGE:
      refuse(path, "must be an object, got " + shown(v));
    default:
      check_integer(f, path, v);
  }
}

// A field by its proto name ("drop_height") or its JSON name ("dropHeight"), as protobuf's
// parser accepts both.
const Field* field_named(const pb::Descriptor& message, const std::string& key) {
  if (const Field* f = message.FindFieldByName(key)) return f;
  for (int i = 0; i < message.field_count(); ++i) {
    if (message.field(i)->json_name() == key) return message.field(i);
  }
  return nullptr;
}

// A recursive-descent JSON reader that checks each value against the field it fills.
class ShapeReader {
 public:
  explicit ShapeReader(std::string_view text) : text_(text) {}

  void document(const pb::Descriptor& root) {
    skip_space();
    if (peek() != '{') syntax("the spec must be a JSON object");
    object(root, "", 0);
    skip_space();
    if (at_ < text_.size()) syntax("unexpected text after the spec object");
  }

 private:
  [[noreturn]] void syntax(const std::string& problem) const {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < at_ && i < text_.size(); ++i) {
      column = text_[i] == '\n' ? 1 : column + 1;
      line += text_[i] == '\n' ? 1 : 0;
    }
    throw SpecError("", "not valid JSON at line " + std::to_string(line) + ", column " +
                            std::to_string(column) + ": " + problem);
  }

  char peek() const { return at_ < text_.size() ? text_[at_] : '\0'; }
  void skip_space() {
    while (at_ < text_.size() &&
           (text_[at_] == ' ' || text_[at_] == '\t' || text_[at_] == '\n' || text_[at_] == '\r')) {
      ++at_;
    }
  }
  void expect(char c, const char* what) {
    skip_space();
    if (peek() != c) syntax(std::string("expected ") + what);
    ++at_;
  }

  static std::string join(const std::string& path, const std::string& name) {
    return path.empty() ? name : path + "." + name;
  }

  void object(const pb::Descriptor& message, const std::string& path, int depth) {
    if (depth > kMaxDepth) syntax("nested too deeply");
    expect('{', "'{'");
    std::map<int, std::string> seen;  // field number → the key that gave it
    skip_space();
    if (peek() == '}') return void(++at_);
    for (;;) {
      skip_space();
      if (peek() != '"') syntax("expected a key in double quotes");
      const std::string key = string_literal();
      expect(':', "':' after a key");
      const Field* f = field_named(message, key);
      if (!f) refuse(join(path, printable(key)), "unknown field" + did_you_mean(message, key));
      const std::string field_path = join(path, f->name());
      if (auto [it, added] = seen.emplace(f->number(), key); !added) {
        refuse(field_path, "given twice (as \"" + it->second + "\" and \"" + key + "\")");
      }
      value(*f, field_path, depth + 1, f->is_repeated());
      skip_space();
      if (peek() == ',') {
        ++at_;
        continue;
      }
      expect('}', "',' or '}'");
      return;
    }
  }

  void array(const Field& f, const std::string& path, int depth) {
    expect('[', "'['");
    skip_space();
    if (peek() == ']') return void(++at_);
    for (int i = 0;; ++i) {
      value(f, path + "[" + std::to_string(i) + "]", depth + 1, false);
      skip_space();
      if (peek() == ',') {
        ++at_;
        continue;
      }
      expect(']', "',' or ']'");
      return;
    }
  }

  // `list`: the field is repeated and this is the whole value (an array), not one element.
  void value(const Field& f, const std::string& path, int depth, bool list) {
    if (depth > kMaxDepth) syntax("nested too deeply");
    skip_space();
    const char c = peek();
    if (list && c == '[') return array(f, path, depth);
    if (c == '{' && !list && f.cpp_type() == Field::CPPTYPE_MESSAGE)
      return object(*f.message_type(), path, depth);
    if (c == '{' || c == '[') {
      refuse(path, list       ? "must be an array"
                   : c == '{' ? "must not be an object"
                              : "must not be an array");
    }
    const Scalar v = scalar();
    if (list && v.kind != Scalar::kNull) refuse(path, "must be an array, got " + shown(v));
    if (!list) check_scalar(f, path, v);
  }

  Scalar scalar() {
    const char c = peek();
    if (c == '"') return {Scalar::kString, string_literal()};
    if (c == '-' || (c >= '0' && c <= '9')) return {Scalar::kNumber, number_literal()};
    for (const auto& [word, kind] :
         {std::pair{"true", Scalar::kTrue}, std::pair{"false", Scalar::kFalse},
          std::pair{"null", Scalar::kNull}}) {
      if (text_.substr(at_, std::string_view(word).size()) == word) {
        at_ += std::string_view(word).size();
        return {kind, word};
      }
    }
    syntax("expected a value");
  }

  std::string number_literal() {
    const std::size_t start = at_;
    const auto digits = [&] {
      const std::size_t from = at_;
      while (peek() >= '0' && peek() <= '9') ++at_;
      return at_ > from;
    };
    if (peek() == '-') ++at_;
    if (peek() == '0') {
      ++at_;
    } else if (!digits()) {
      syntax("expected digits");
    }
    if (peek() == '.' && (++at_, !digits())) syntax("expected digits after '.'");
    if (peek() == 'e' || peek() == 'E') {
      ++at_;
      if (peek() == '+' || peek() == '-') ++at_;
      if (!digits()) syntax("expected digits in the exponent");
    }
    return std::string(text_.substr(start, at_ - start));
  }

  std::string string_literal();
  void append_escape(std::string& out);
  void append_utf8(std::string& out);

  std::string_view text_;
  std::size_t at_ = 0;
};

void append_code_point(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

std::string ShapeReader::string_literal() {
  ++at_;  // the opening quote
  std::string out;
  for (;;) {
    if (at_ >= text_.size()) syntax("unterminated string");
    const auto c = static_cast<unsigned char>(text_[at_]);
    if (c == '"') {
      ++at_;
      return out;
    }
    if (c < 0x20) syntax("control character in a string (escape it)");
    if (c == '\\') {
      append_escape(out);
    } else if (c >= 0x80) {
      append_utf8(out);
    } else {
      out += static_cast<char>(c);
      ++at_;
    }
  }
}

void ShapeReader::append_escape(std::string& out) {
  ++at_;
  const char e = peek();
  const std::string_view simple = "\"\\/bfnrt", meaning = "\"\\/\b\f\n\r\t";
  if (const auto k = simple.find(e); e != '\0' && k != std::string_view::npos) {
    out += meaning[k];
    ++at_;
    return;
  }
  if (e != 'u') syntax("unknown escape in a string");
  const auto hex4 = [&] {
    std::uint32_t v = 0;
    const auto r = std::from_chars(text_.data() + at_ + 1,
                                   text_.data() + std::min(at_ + 5, text_.size()), v, 16);
    if (r.ptr != text_.data() + at_ + 5) syntax("expected four hex digits after \\u");
    at_ += 5;
    return v;
  };
  std::uint32_t cp = hex4();
  if (cp >= 0xD800 && cp < 0xDC00) {  // a high surrogate needs its low half
    if (text_.substr(at_, 2) != "\\u") syntax("unpaired surrogate in \\u escape");
    ++at_;
    const std::uint32_t low = hex4();
    if (low < 0xDC00 || low >= 0xE000) syntax("unpaired surrogate in \\u escape");
    cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
  } else if (cp >= 0xDC00 && cp < 0xE000) {
    syntax("unpaired surrogate in \\u escape");
  }
  append_code_point(out, cp);
}

// One UTF-8 sequence (RFC 3629: no overlong forms, no surrogates, at most U+10FFFF).
void ShapeReader::append_utf8(std::string& out) {
  const auto byte = [&](std::size_t k) -> std::uint32_t {
    return at_ + k < text_.size() ? static_cast<unsigned char>(text_[at_ + k]) : 0u;
  };
  const std::uint32_t b0 = byte(0);
  const int length = b0 >= 0xF0 ? 4 : b0 >= 0xE0 ? 3 : b0 >= 0xC0 ? 2 : 0;
  std::uint32_t cp = length == 4 ? b0 & 0x07u : length == 3 ? b0 & 0x0Fu : b0 & 0x1Fu;
  for (int k = 1; k < length; ++k) {
    if ((byte(static_cast<std::size_t>(k)) & 0xC0) != 0x80)
      syntax("not UTF-8 (a broken multi-byte sequence)");
    cp = (cp << 6) | (byte(static_cast<std::size_t>(k)) & 0x3Fu);
  }
  const std::uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};
  if (length == 0 || b0 > 0xF4 || cp < least[length] || cp > 0x10FFFF ||
      (cp >= 0xD800 && cp < 0xE000)) {
    syntax("not UTF-8 (a byte that is not a valid UTF-8 sequence)");
  }
  out.append(text_.substr(at_, static_cast<std::size_t>(length)));
  at_ += static_cast<std::size_t>(length);
}

}  // namespace

void check_spec_json_shape(const std::string& json, const pb::Descriptor& message) {
  ShapeReader(json).document(message);
}

std::string printable(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte != 0x7f) {
      out += c;
      continue;
    }
    char escaped[8];
    std::snprintf(escaped, sizeof escaped, "\\u%04x", byte);
    out += escaped;
  }
  return out;
}

}  // namespace crater
