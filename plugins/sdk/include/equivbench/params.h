// Typed access to ParamMap values (YAML scalar text), with defaults from a plugin's ParamSpecs.
#pragma once

#include <cerrno>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "equivbench/plugin.h"

namespace equivbench {

class BadParam : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Returns true when `text` is a valid value of `type`; fills `why` otherwise.
inline bool param_text_valid(ParamType type, const std::string& text, std::string* why) {
  const char* s = text.c_str();
  char* end = nullptr;
  errno = 0;
  switch (type) {
    case ParamType::boolean:
      if (text == "true" || text == "false") return true;
      if (why) *why = "expected true or false, got '" + text + "'";
      return false;
    case ParamType::integer:
      (void)std::strtoll(s, &end, 10);
      if (!text.empty() && *end == '\0' && errno == 0) return true;
      if (why) *why = "expected an integer, got '" + text + "'";
      return false;
    case ParamType::number:
      (void)std::strtod(s, &end);
      if (!text.empty() && *end == '\0' && errno == 0) return true;
      if (why) *why = "expected a number, got '" + text + "'";
      return false;
    case ParamType::text:
      return true;
  }
  return false;
}

inline const char* param_type_name(ParamType type) {
  switch (type) {
    case ParamType::boolean:
      return "bool";
    case ParamType::integer:
      return "int";
    case ParamType::number:
      return "number";
    case ParamType::text:
      return "text";
  }
  return "?";
}

// A read-only view of a ParamMap that falls back to the declared defaults.
class Params {
 public:
  Params(ParamMap values, std::vector<ParamSpec> specs) : values_(std::move(values)), specs_(std::move(specs)) {}

  const std::string& text(const std::string& key) const {
    auto it = values_.find(key);
    if (it != values_.end()) return it->second;
    for (const auto& spec : specs_)
      if (spec.key == key) {
        if (spec.required) throw BadParam("required parameter '" + key + "' is not set");
        return spec.default_value;
      }
    throw BadParam("parameter '" + key + "' is not declared");
  }
  double number(const std::string& key) const { return parse<double>(key, ParamType::number); }
  long long integer(const std::string& key) const { return parse<long long>(key, ParamType::integer); }
  bool boolean(const std::string& key) const { return text(key) == "true"; }

 private:
  template <typename T>
  T parse(const std::string& key, ParamType type) const {
    const std::string& t = text(key);
    std::string why;
    if (!param_text_valid(type, t, &why)) throw BadParam("parameter '" + key + "': " + why);
    if constexpr (std::is_same_v<T, double>)
      return std::strtod(t.c_str(), nullptr);
    else
      return std::strtoll(t.c_str(), nullptr, 10);
  }
  // copies: a view of temporaries would dangle, and these maps are small
  ParamMap values_;
  std::vector<ParamSpec> specs_;
};

}  // namespace equivbench
