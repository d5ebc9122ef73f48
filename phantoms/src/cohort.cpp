#include "phantoms/cohort.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "phantoms/noise.h"
#include "rvbench/errors.h"

namespace rvbench::phantoms {

std::vector<Subject> paper_table1_subjects() {
  // Table I of the seed paper: gender, age, BSA (m^2), RR (ms).
  return {{"patient-01", 'F', 29, 1.3, 805, 0, 0},  {"patient-02", 'F', 45, 1.2, 800, 0, 0},
          {"patient-03", 'F', 21, 1.3, 850, 0, 0},  {"patient-04", 'F', 54, 1.3, 1025, 0, 0},
          {"patient-05", 'F', 17, 1.5, 715, 0, 0},  {"patient-06", 'F', 20, 1.7, 760, 0, 0},
          {"patient-07", 'F', 66, 1.7, 1040, 0, 0}, {"patient-08", 'M', 23, 2.0, 680, 0, 0},
          {"patient-09", 'M', 27, 1.6, 1100, 0, 0}, {"patient-10", 'F', 24, 1.5, 930, 0, 0}};
}

namespace {
double truncated(std::mt19937_64& rng, double mean, double sd) {
  return mean + sd * std::clamp(standard_normal(rng), -2.5, 2.5);
}
}  // namespace

void draw_normal_volumes(std::vector<Subject>& subjects, std::uint64_t seed) {
  for (std::size_t k = 0; k < subjects.size(); ++k) {
    auto& s = subjects[k];
    if (s.sex != 'F' && s.sex != 'M')
      throw InvalidInputError("subject '" + s.id + "': sex must be 'F' or 'M'");
    std::mt19937_64 rng(derive_seed(seed, {10, k}));
    const bool male = s.sex == 'M';
    s.edv_ml = truncated(rng, male ? 190 : 148, male ? 33 : 35);
    s.esv_ml = std::clamp(truncated(rng, male ? 78 : 56, male ? 20 : 18), 0.25 * s.edv_ml,
                          0.70 * s.edv_ml);
  }
}

std::vector<Subject> draw_cohort(int n, double female_fraction, std::uint64_t seed) {
  if (n < 1 || n > 100000)
    throw InvalidInputError("cohort: the number of subjects must be between 1 and 100000, got " +
                            std::to_string(n));
  if (!(female_fraction >= 0 && female_fraction <= 1))
    throw InvalidInputError("cohort: female_fraction must lie in [0, 1]");
  std::vector<Subject> out;
  for (int k = 0; k < n; ++k) {
    std::mt19937_64 rng(derive_seed(seed, {11, static_cast<std::uint64_t>(k)}));
    Subject s;
    char id[32];
    std::snprintf(id, sizeof id, "subject-%02d", k + 1);
    s.id = id;
    s.sex = uniform01(rng) < female_fraction ? 'F' : 'M';
    s.age_years = 18 + static_cast<int>((rng() >> 11) % 53);
    s.bsa_m2 = std::round((truncated(rng, 1.7, 0.2) + (s.sex == 'M' ? 0.2 : 0.0)) * 100) / 100;
    s.rr_ms = std::round(truncated(rng, 850, 120));
    out.push_back(s);
  }
  draw_normal_volumes(out, seed);
  return out;
}

}  // namespace rvbench::phantoms
