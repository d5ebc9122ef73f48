// Any program as a study method (studies/external_method.h; the contract in
// studies/docs/external-methods.md).
#include "registry.h"
#include "rvbench/errors.h"
#include "rvbench/json_fields.h"
#include "studies/external_method.h"

namespace rvbench::studies {
namespace {
using nlohmann::json;

class ExternalMethod : public MethodBackend {
 public:
  explicit ExternalMethod(ExternalMethodSpec spec) : spec_(std::move(spec)) {}
  MethodOutput run(const MethodCase& c) const override {
    ExternalResult ex = run_external_method(spec_, c.contours, c.frame, c.work_dir);
    MethodOutput out;
    out.command_ms = ex.wall_ms;
    out.warnings = std::move(ex.warnings);
    out.volume_ml = ex.volume_ml;
    if (ex.mesh) {
      out.validity = ex.validity;
      out.mesh = std::move(*ex.mesh);
    }
    return out;
  }

 private:
  ExternalMethodSpec spec_;
};

// The closed sets of the spec, named as the study file writes them.
template <class E>
E read_choice(const json& j, const char* key, E fallback, const std::string& where,
              const char* known) {
  if (!j.contains(key)) return fallback;
  const std::string name = field_or<std::string>(j, key, "", where);
  try {
    return enum_from_string<E>(name, key);
  } catch (const InvalidInputError&) {
    const std::string what = std::string(key) == "returns" ? "'returns'" : key;
    throw InvalidInputError(where + ": unknown " + what + " '" + name + "' (known: " + known + ")");
  }
}

ExternalMethodSpec read_spec(const MethodEntry& e) {
  const std::string ew = e.where + "." + e.name;
  const json& jm = e.json;
  ExternalMethodSpec s;
  if (!jm.contains("command") || !jm["command"].is_array())
    throw InvalidInputError(ew + ": 'command' must be an array of strings");
  for (const auto& a : jm["command"]) {
    if (!a.is_string()) throw InvalidInputError(ew + ": 'command' must be an array of strings");
    s.command.push_back(a.get<std::string>());
  }
  s.input_format = read_choice(jm, "input_format", s.input_format, ew, "rvbench-json, bivme");
  s.returns = read_choice(jm, "returns", s.returns, ew, "mesh, volume");
  s.output = field_or<std::string>(jm, "output", s.output, ew);
  s.timeout_s = field_or<double>(jm, "timeout_s", s.timeout_s, ew);
  if (jm.contains("env")) {
    if (!jm["env"].is_object())
      throw InvalidInputError(ew + ": 'env' must be an object of strings");
    for (const auto& [k, v] : jm["env"].items()) {
      if (!v.is_string() || k.empty() || k.find('=') != std::string::npos)
        throw InvalidInputError(ew + ": 'env' must map names without '=' to strings");
      s.env[k] = v.get<std::string>();
    }
  }
  s.study_dir = e.study_dir;
  validate(s, ew);
  return s;
}

}  // namespace

MethodRegistration external_method() {
  return {
      "external",
      {"command", "input_format", "returns", "output", "timeout_s", "env"},
      [](const MethodEntry& e) { return std::make_shared<const ExternalMethod>(read_spec(e)); }};
}

}  // namespace rvbench::studies
