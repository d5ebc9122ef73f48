#pragma once
// Strict reading of JSON settings: unknown keys and mistyped values are
// errors that name where they are (every parameter file of rvbench).
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <type_traits>

#include "rvbench/errors.h"

namespace rvbench {

/// Throws InvalidInputError when `j` is not an object or holds a key outside `known`.
inline void require_known_keys(const nlohmann::json& j, const std::set<std::string>& known,
                               const std::string& where) {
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
    if (!v.is_number_integer())
      throw InvalidInputError(where + ": '" + key + "' must be an integer");
    const bool fits =
        v.is_number_unsigned()
            ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
            : (v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
               (v.get<std::int64_t>() < 0 ||
                static_cast<std::uint64_t>(v.get<std::int64_t>()) <=
                    static_cast<std::uint64_t>(std::numeric_limits<T>::max())));
    if (!fits)
      throw InvalidInputError(where + ": '" + key + "' = " + v.dump() + " is out of range");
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

/// Checks `given` against `defaults` (the JSON of a settings struct with its
/// current values): every key of `given` is one of `defaults`, of the same
/// kind (an integer where the default is an integer and within 32 bits, a
/// number where it is a number, a boolean, a string, an array of the same
/// kind of elements), and nested objects are checked likewise under
/// "where.key". Throws InvalidInputError naming `where` and the key.
inline void check_against(const nlohmann::json& defaults, const nlohmann::json& given,
                          const std::string& where) {
  if (!given.is_object()) throw InvalidInputError(where + " must be a JSON object");
  for (const auto& [k, v] : given.items()) {
    if (!defaults.contains(k)) throw InvalidInputError(where + ": unknown key '" + k + "'");
    const auto& d = defaults.at(k);
    const std::string at = where + ": '" + k + "'";
    auto same_kind = [](const nlohmann::json& dv, const nlohmann::json& gv) {
      if (dv.is_number_integer() && !dv.is_boolean()) return gv.is_number_integer();
      if (dv.is_number()) return gv.is_number();
      if (dv.is_boolean()) return gv.is_boolean();
      if (dv.is_string()) return gv.is_string();
      if (dv.is_array()) return gv.is_array();
      return gv.is_object();
    };
    if (d.is_object()) {
      check_against(d, v, where + "." + k);
      continue;
    }
    if (!same_kind(d, v))
      throw InvalidInputError(at + (d.is_number_integer() && v.is_number()
                                        ? " must be an integer"
                                        : " has the wrong type"));
    if (d.is_number_integer()) {
      const bool fits = v.is_number_unsigned()
                            ? v.get<std::uint64_t>() <= std::numeric_limits<std::int32_t>::max()
                            : v.get<std::int64_t>() >= std::numeric_limits<std::int32_t>::min() &&
                                  v.get<std::int64_t>() <= std::numeric_limits<std::int32_t>::max();
      if (!fits) throw InvalidInputError(at + " = " + v.dump() + " is out of range");
    }
    if (d.is_array() && !d.empty())
      for (const auto& e : v)
        if (!same_kind(d.front(), e))
          throw InvalidInputError(at + " holds an element of the wrong type");
  }
}

/// Strings of `given` that `back` (the JSON of what was read) does not hold
/// alike: a value outside a closed set, which nlohmann's enum conversion
/// would turn into the first enumerator without a word.
inline void check_round_trip(const nlohmann::json& given, const nlohmann::json& back,
                             const std::string& where) {
  for (const auto& [k, v] : given.items()) {
    if (v.is_object() && back.contains(k))
      check_round_trip(v, back.at(k), where + "." + k);
    else if (v.is_string() && back.value(k, nlohmann::json()) != v)
      throw InvalidInputError(where + ": '" + k + "' = " + v.dump() + " is not one of its values");
  }
}

/// Reads the keys present in `j` over `out`, strictly (check_against, then
/// check_round_trip): a settings struct with to_json/from_json (e.g. by
/// NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT) beside it.
template <class T>
void read_strict(const nlohmann::json& j, T& out, const std::string& where) {
  const nlohmann::json current = out;
  check_against(current, j, where);
  nlohmann::json merged = current;
  merged.merge_patch(j);
  try {
    out = merged.get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInputError(where + ": " + e.what());
  }
  check_round_trip(j, nlohmann::json(out), where);
}

/// The enumerator of E named `name` (its JSON string), or InvalidInputError
/// naming `what`.
template <class E>
E enum_from_string(const std::string& name, const std::string& what) {
  const nlohmann::json j = name;
  const E e = j.get<E>();
  if (nlohmann::json(e) != j)
    throw InvalidInputError(what + ": '" + name + "' is not one of its values");
  return e;
}

/// The JSON string of an enumerator.
template <class E>
std::string enum_to_string(E e) {
  return nlohmann::json(e).template get<std::string>();
}

}  // namespace rvbench
