// JSON for the SDK and everything above it: nlohmann::json (Debian's nlohmann-json3-dev) with
// objects kept in insertion order, so the same value always serialises to the same bytes (the
// replay clock's bus log relies on it), and the few rules beckon adds on top:
//   - json::parse() is strict: a key repeated in one object, nesting deeper than kMaxDepth, or
//     text after the value is an error, and every error gives its position ("JSON column 8: ...");
//   - json::dump() writes NaN and infinities as the strings "NaN", "Infinity" and "-Infinity"
//     (JSON has no literal for them and they must not silently become null; the bus codecs read
//     them back) and never fails on bytes that are not UTF-8 (they become U+FFFD);
//   - json::to_int() and its siblings name what they expected and what they got.
// JsonError is the base of every JSON error, nlohmann's own and these.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace beckon {

using Json = nlohmann::ordered_json;
using JsonError = Json::exception;

namespace json {

inline constexpr int kMaxDepth = 64;

// An error of beckon's JSON rules (the message is the what() users see, without a prefix).
class Invalid : public JsonError {
 public:
  explicit Invalid(const std::string& message) : JsonError(0, message.c_str()) {}
};

// "null", "boolean", "integer", "real", "string", "array" or "object".
inline const char* kind_name(const Json& v) {
  switch (v.type()) {
    case Json::value_t::null: return "null";
    case Json::value_t::boolean: return "boolean";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned: return "integer";
    case Json::value_t::number_float: return "real";
    case Json::value_t::string: return "string";
    case Json::value_t::array: return "array";
    case Json::value_t::object: return "object";
    default: return "binary";
  }
}

namespace detail {

inline Invalid wrong_kind(const char* expected, const Json& v) {
  return Invalid(std::string("expected ") + expected + ", got " + kind_name(v));
}

// "[json.exception.parse_error.101] parse error at line 1, column 8: syntax error ..." ->
// "JSON column 8: syntax error ..." ("JSON line 2 column 7: ..." past the first line).
inline std::string parse_message(const std::string& what) {
  const auto at = what.find("line ");
  const auto comma = what.find(", column ", at);
  const auto colon = what.find(": ", comma);
  if (at == std::string::npos || comma == std::string::npos || colon == std::string::npos) return "JSON: " + what;
  const std::string line = what.substr(at + 5, comma - at - 5);
  const std::string column = what.substr(comma + 9, colon - comma - 9);
  return std::string("JSON ") + (line == "1" ? "" : "line " + line + " ") + "column " + column + ": " + what.substr(colon + 2);
}

inline bool all_finite(const Json& v) {
  if (v.is_number_float()) return std::isfinite(v.get<double>());
  if (v.is_structured())
    for (const Json& item : v)
      if (!all_finite(item)) return false;
  return true;
}

inline void spell_non_finite(Json& v) {
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d)) v = std::isnan(d) ? "NaN" : d > 0 ? "Infinity" : "-Infinity";
  } else if (v.is_structured()) {
    for (Json& item : v) spell_non_finite(item);
  }
}

}  // namespace detail

// Parses one JSON value; throws JsonError (json::Invalid) with the position of the problem.
inline Json parse(std::string_view text) {
  std::vector<std::set<std::string>> keys;  // the keys of every object still open
  const Json::parser_callback_t check = [&keys](int depth, Json::parse_event_t event, Json& parsed) {
    if (depth > kMaxDepth) throw Invalid("JSON nested deeper than " + std::to_string(kMaxDepth) + " levels");
    if (event == Json::parse_event_t::object_start) keys.emplace_back();
    if (event == Json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == Json::parse_event_t::key && !keys.empty()) {
      const std::string& key = parsed.get_ref<const std::string&>();
      if (!keys.back().insert(key).second) throw Invalid("JSON: key '" + key + "' appears twice in one object");
    }
    return true;
  };
  try {
    return Json::parse(text.begin(), text.end(), check);
  } catch (const Json::parse_error& e) {
    throw Invalid(detail::parse_message(e.what()));
  }
}

// Compact, in insertion order; NaN and infinities as strings, bad UTF-8 replaced.
inline std::string dump(const Json& v) {
  if (detail::all_finite(v)) return v.dump(-1, ' ', false, Json::error_handler_t::replace);
  Json spelled = v;
  detail::spell_non_finite(spelled);
  return spelled.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// Typed reads that say what was wrong. to_int also takes a real with no fractional part.
inline std::int64_t to_int(const Json& v) {
  if (v.is_number_unsigned()) {
    if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      throw Invalid("integer out of range");
    return static_cast<std::int64_t>(v.get<std::uint64_t>());
  }
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.2e18) return static_cast<std::int64_t>(d);
  }
  throw detail::wrong_kind("an integer", v);
}
inline double to_double(const Json& v) {
  if (!v.is_number()) throw detail::wrong_kind("a number", v);
  return v.get<double>();
}
inline bool to_bool(const Json& v) {
  if (!v.is_boolean()) throw detail::wrong_kind("a boolean", v);
  return v.get<bool>();
}
inline const std::string& to_string(const Json& v) {
  if (!v.is_string()) throw detail::wrong_kind("a string", v);
  return v.get_ref<const std::string&>();
}
inline const Json::array_t& to_array(const Json& v) {
  if (!v.is_array()) throw detail::wrong_kind("an array", v);
  return v.get_ref<const Json::array_t&>();
}
inline Json::array_t& to_array(Json& v) {
  if (!v.is_array()) throw detail::wrong_kind("an array", v);
  return v.get_ref<Json::array_t&>();
}
inline const Json::object_t& to_object(const Json& v) {
  if (!v.is_object()) throw detail::wrong_kind("an object", v);
  return v.get_ref<const Json::object_t&>();
}
inline Json::object_t& to_object(Json& v) {
  if (!v.is_object()) throw detail::wrong_kind("an object", v);
  return v.get_ref<Json::object_t&>();
}

// Object members: find() gives nullptr when v is no object or has no such member; at() throws.
inline const Json* find(const Json& v, std::string_view key) {
  if (!v.is_object()) return nullptr;
  const auto it = v.find(key);
  return it == v.end() ? nullptr : &*it;
}
inline Json* find(Json& v, std::string_view key) {
  if (!v.is_object()) return nullptr;
  const auto it = v.find(key);
  return it == v.end() ? nullptr : &*it;
}
inline const Json& at(const Json& v, std::string_view key) {
  if (const Json* member = find(v, key)) return *member;
  if (!v.is_object()) throw detail::wrong_kind("an object", v);
  throw Invalid("missing member '" + std::string(key) + "'");
}

}  // namespace json
}  // namespace beckon
