#pragma once
// Strict reading of JSON settings: unknown keys and mistyped values are
// errors that name where they are (every parameter file of rvbench).
#include <nlohmann/json.hpp>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <type_traits>

#include "metrics/core/errors.h"

namespace rvbench {

/// Throws InvalidInputError when `j` is not an object or holds a key outside `known`.
inline void require_known_keys(const nlohmann::json& j, const std::set<std::string>& known, const std::string& where) {
  if (!j.is_object()) throw InvalidInputError(where + " must be a JSON object");
  for (const auto& [k, v] : j.items())
    if (!known.count(k)) throw InvalidInputError(where + ": unknown key '" + k + "'");
}

/// Reads j[key] into `out` when present; a value of the wrong type is an
/// error, and so is a non-integer or out-of-range value for an integer field
/// (nlohmann's get<int> would truncate 2.5 or 1e12 without a word).
template <class T>
void read_field(const nlohmann::json& j, const char* key, T& out, const std::string& where) {
  if (!j.contains(key)) return;
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    const auto& v = j.at(key);
    if (!v.is_number_integer()) throw InvalidInputError(where + ": '" + key + "' must be an integer");
    const bool fits = v.is_number_unsigned()
                          ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                          : (v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                             (v.get<std::int64_t>() < 0 ||
                              static_cast<std::uint64_t>(v.get<std::int64_t>()) <=
                                  static_cast<std::uint64_t>(std::numeric_limits<T>::max())));
    if (!fits) throw InvalidInputError(where + ": '" + key + "' = " + v.dump() + " is out of range");
    out = v.get<T>();
    return;
  }
  try {
    out = j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InvalidInputError(where + ": '" + key + "' has the wrong type");
  }
}

/// j[key] or `fallback` when absent; a value of the wrong type is an error.
template <class T>
T field_or(const nlohmann::json& j, const char* key, T fallback, const std::string& where) {
  read_field(j, key, fallback, where);
  return fallback;
}

}  // namespace rvbench
