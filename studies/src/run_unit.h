#pragma once
// The cases of one unit: each method of the study run on the unit's frame
// (dispatch through MethodBackend) and its output measured alike.
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "series_cache.h"
#include "studies/case_result.h"
#include "studies/study.h"

namespace rvbench::studies {

/// One case per method of `study` (`only`, when not empty, names the methods
/// to run). External methods work in work_dir/<method>/; with a mesh_dir,
/// every surface method's mesh is written there (the case key, '/' as '_',
/// .vtp). A method that throws gives a failed case with its message; the
/// others still run.
std::vector<CaseResult> run_unit(const Study& study, const Unit& u, const SeriesCache::Entry& e,
                                 const std::filesystem::path& work_dir,
                                 const std::filesystem::path& mesh_dir,
                                 const std::set<std::string>& only = {});

}  // namespace rvbench::studies
