#pragma once
// Subjects: demographics and the volumes their phantoms are scaled to.
#include <cstdint>
#include <string>
#include <vector>

namespace rvbench::phantoms {

struct Subject {
  std::string id;
  char sex = 'F';  ///< 'F' or 'M'.
  int age_years = 0;
  double bsa_m2 = 0;
  double rr_ms = 800;  ///< RR interval.
  double edv_ml = 0;   ///< Target RV end-diastolic volume.
  double esv_ml = 0;   ///< Target RV end-systolic volume.
};

/// The ten subjects of the paper's Table I (sex, age, BSA, RR); volumes unset.
std::vector<Subject> paper_table1_subjects();

/// Draws EDV and ESV per subject from normal SSFP ranges (Hudsmith 2005):
/// EDV 190 +- 33 mL (men), 148 +- 35 mL (women); ESV 78 +- 20 / 56 +- 18 mL;
/// each truncated to +-2.5 SD and ESV kept within [0.25, 0.70] EDV.
/// Deterministic for a seed; subject k uses its own stream.
void draw_normal_volumes(std::vector<Subject>& subjects, std::uint64_t seed);

/// n subjects with sex drawn with probability female_fraction, age uniform
/// in [18, 70], BSA N(1.7, 0.2) (men +0.2), RR N(850, 120) ms, volumes as above.
std::vector<Subject> draw_cohort(int n, double female_fraction, std::uint64_t seed);

}  // namespace rvbench::phantoms
