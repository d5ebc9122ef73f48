#pragma once
// Which of rvbench's JSON files a document is, by its "format" field.
#include <nlohmann/json.hpp>
#include <string>

namespace rvbench {

/// When `j` names another of rvbench's formats in its "format" field,
/// throws InvalidInputError saying which file it is ("'truth.json' is a
/// phantom truth file (format "rvbench-truth"), not a contour file"), before
/// its keys are checked against the expected format's. Anything else is
/// left to the caller's own checks.
void require_format_kind(const nlohmann::json& j, const std::string& expected,
                         const std::string& where);

}  // namespace rvbench
