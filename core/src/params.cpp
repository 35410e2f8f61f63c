#include "scene_input.hpp"

#include <meniscus/error.hpp>
#include <meniscus/params.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>

namespace meniscus {

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Number: return "number";
    case ParamType::Integer: return "integer";
    case ParamType::Boolean: return "boolean";
    case ParamType::String: return "string";
    case ParamType::Vector: return "array of numbers";
    case ParamType::Any: return "any JSON value";
  }
  return "?";
}

// A key as one JSON pointer token (RFC 6901: "~" is "~0", "/" is "~1").
static std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

static bool type_ok(ParamType t, const json& v) {
  switch (t) {
    case ParamType::Number: return v.is_number();
    case ParamType::Integer: return v.is_number_integer() || (v.is_number() && std::floor(v.get<double>()) == v.get<double>());
    case ParamType::Boolean: return v.is_boolean();
    case ParamType::String: return v.is_string();
    case ParamType::Vector:
      return v.is_array() && std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_number(); });
    case ParamType::Any: return true;
  }
  return false;
}

Params validate_params(const std::vector<ParamSpec>& specs, const json& given, const std::string& file,
                       const std::string& pointer, const std::vector<std::string>& passthrough) {
  if (!given.is_object()) throw InputError(file, pointer, "an object of parameters", detail::dump_short(given));
  std::vector<std::string> names;
  for (auto& s : specs) names.push_back(s.name);
  for (auto it = given.begin(); it != given.end(); ++it) {
    const auto& k = it.key();
    if (std::find(names.begin(), names.end(), k) != names.end()) continue;
    if (std::find(passthrough.begin(), passthrough.end(), k) != passthrough.end()) continue;
    auto all = names;
    all.insert(all.end(), passthrough.begin(), passthrough.end());
    throw InputError(file, pointer + "/" + pointer_token(k), all.empty() ? std::string("no parameters") : "one of the known parameters",
                     "unknown key '" + k + "'", nearest_names(k, all));
  }
  json out = json::object();
  for (auto& s : specs) {
    const std::string ptr = pointer + "/" + s.name;
    if (!given.contains(s.name) || (s.optional && given.at(s.name).is_null())) {
      if (s.optional && s.default_value.is_null()) { out[s.name] = nullptr; continue; }
      if (s.default_value.is_null()) throw InputError(file, ptr, "required parameter '" + s.name + "' (" + s.doc + ")", "nothing");
      out[s.name] = s.default_value;
      continue;
    }
    const json& v = given.at(s.name);
    if (!type_ok(s.type, v)) throw InputError(file, ptr, to_string(s.type), detail::dump_short(v));
    if (s.type == ParamType::Number || s.type == ParamType::Integer) {
      const double x = v.get<double>();
      if (!std::isfinite(x)) throw InputError(file, ptr, "a finite number", detail::dump_short(v));
      // Integers are read as int: a larger magnitude would not convert.
      if (s.type == ParamType::Integer && (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()))
        throw InputError(file, ptr, fmt::format("an integer between {} and {}", std::numeric_limits<int>::min(),
                                                std::numeric_limits<int>::max()), detail::dump_short(v));
      if (s.min && (s.min_exclusive ? x <= *s.min : x < *s.min))
        throw InputError(file, ptr, fmt::format("a value {} {}", s.min_exclusive ? ">" : ">=", *s.min), fmt::format("{}", x));
      if (s.max && x > *s.max) throw InputError(file, ptr, fmt::format("a value <= {}", *s.max), fmt::format("{}", x));
    }
    if (s.type == ParamType::String && !s.choices.empty()) {
      const auto str = v.get<std::string>();
      if (std::find(s.choices.begin(), s.choices.end(), str) == s.choices.end()) {
        std::string list;
        for (auto& c : s.choices) list += (list.empty() ? "" : ", ") + c;
        throw InputError(file, ptr, "one of " + list, "'" + str + "'", nearest_names(str, s.choices));
      }
    }
    out[s.name] = v;
  }
  for (auto& k : passthrough)
    if (given.contains(k)) out[k] = given.at(k);
  return Params(std::move(out));
}

json params_schema(const std::vector<ParamSpec>& specs) {
  json props = json::object();
  json required = json::array();
  for (auto& s : specs) {
    json p;
    switch (s.type) {
      case ParamType::Number: p["type"] = "number"; break;
      case ParamType::Integer: p["type"] = "integer"; break;
      case ParamType::Boolean: p["type"] = "boolean"; break;
      case ParamType::String: p["type"] = "string"; break;
      case ParamType::Vector: p["type"] = "array"; p["items"] = {{"type", "number"}}; break;
      case ParamType::Any: break;
    }
    p["description"] = s.doc + (s.unit.empty() ? "" : " [" + s.unit + "]");
    if (!s.default_value.is_null()) p["default"] = s.default_value;
    else if (!s.optional) required.push_back(s.name);
    if (s.min) p[s.min_exclusive ? "exclusiveMinimum" : "minimum"] = *s.min;
    if (s.max) p["maximum"] = *s.max;
    if (!s.choices.empty()) p["enum"] = s.choices;
    props[s.name] = p;
  }
  json out = {{"type", "object"}, {"properties", props}};
  if (!required.empty()) out["required"] = required;
  return out;
}

}  // namespace meniscus
