// Strict readers for request JSON (private to the api layer): every error names the field, as "options.timeout_ms".
#pragma once

#include <cmath>
#include <initializer_list>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "roadmap/api/error.h"

namespace roadmap {

[[noreturn]] inline void invalid(ErrorCode code, const std::string& message) { throw RequestError(code, message); }
[[noreturn]] inline void invalid(const std::string& message) { invalid(ErrorCode::InvalidField, message); }

inline const char* typeName(const nlohmann::json& j) { return j.type_name(); }

// An object whose keys must be among `allowed` (any range of names comparable with std::string).
template <class Names>
void expectObjectOf(const nlohmann::json& j, const std::string& path, const Names& allowed) {
  if (!j.is_object()) invalid(path + " must be an object, got " + typeName(j));
  for (const auto& item : j.items()) {
    bool ok = false;
    for (const auto& a : allowed) ok |= item.key() == a;
    if (!ok) invalid(ErrorCode::UnknownField, "unknown field " + (path.empty() ? "" : path + ".") + item.key());
  }
}
inline void expectObject(const nlohmann::json& j, const std::string& path, std::initializer_list<const char*> allowed) {
  expectObjectOf(j, path, allowed);
}

inline const nlohmann::json* field(const nlohmann::json& j, const char* name) {
  auto it = j.find(name);
  return it == j.end() ? nullptr : &*it;
}

inline const nlohmann::json& requireField(const nlohmann::json& j, const std::string& path, const char* name) {
  const nlohmann::json* f = field(j, name);
  if (!f) invalid(ErrorCode::MissingField, "missing field " + (path.empty() ? "" : path + ".") + name);
  return *f;
}

inline double finiteNumber(const nlohmann::json& j, const std::string& path, double min, double max) {
  if (!j.is_number()) invalid(path + " must be a number, got " + typeName(j));
  double v = j.get<double>();
  if (!std::isfinite(v)) invalid(path + " must be a finite number");
  if (v < min || v > max)
    invalid(path + " must lie in [" + nlohmann::json(min).dump() + ", " + nlohmann::json(max).dump() + "], got " +
            nlohmann::json(v).dump());
  return v;
}

// Integers only as JSON integers: 1.0 and 1e2 are refused (a reader in another language may round them).
inline int64_t integerNumber(const nlohmann::json& j, const std::string& path, int64_t min, int64_t max) {
  if (j.is_number_float())
    invalid(path + " must be an integer written without a fraction or exponent, got " + j.dump());
  if (j.is_number_unsigned()) {
    uint64_t v = j.get<uint64_t>();
    if (v > static_cast<uint64_t>(max) || static_cast<int64_t>(v) < min)
      invalid(path + " must lie in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    return static_cast<int64_t>(v);
  }
  if (!j.is_number_integer()) invalid(path + " must be an integer, got " + typeName(j));
  int64_t v = j.get<int64_t>();
  if (v < min || v > max) invalid(path + " must lie in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return v;
}

// Workspace coordinates: finite and within a kilometre (anything farther is a unit mistake).
inline Eigen::Vector3d pointField(const nlohmann::json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 3) invalid(path + " must be an array of 3 numbers");
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) p[k] = finiteNumber(j[k], path + "[" + std::to_string(k) + "]", -1000.0, 1000.0);
  return p;
}

}  // namespace roadmap
