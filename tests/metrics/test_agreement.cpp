// Agreement statistics against ../shared/REFERENCE-VALUES.md, to the
// precision printed there (half a unit of the last printed digit).
#include <gtest/gtest.h>

#include <cmath>

#include "metrics/agreement.h"
#include "rvbench/errors.h"

using namespace rvbench;

TEST(Pearson, MatchesRCorTest) {
  struct Case {
    std::vector<double> x, y;
    double r, t, p, lo, hi;
  };
  const std::vector<Case> cases = {
      {{70, 78, 90, 87, 84, 86, 91, 74, 83, 85},
       {90, 94, 79, 86, 84, 83, 88, 92, 76, 75},
       -0.5344408,
       -1.78847,
       0.111499,
       -0.8709830,
       0.1434593},
      {{710, 718, 920, 187, 884, 486, 491, 174, 283, 585},
       {590, 494, 679, 886, 484, 853, 808, 992, 756, 975},
       -0.7288512,
       -3.01093,
       0.0167897,
       -0.9311631,
       -0.1833776},
      {{44.4, 45.9, 41.9, 53.3, 44.7, 44.1, 50.7, 45.2, 60.1},
       {2.6, 3.1, 2.5, 5.0, 3.6, 4.0, 5.2, 2.8, 3.8},
       0.5711816,
       1.84108,
       0.108173,
       -0.1497426,
       0.8955795},
  };
  for (const auto& c : cases) {
    const auto r = pearson(c.x, c.y);
    EXPECT_NEAR(r.r, c.r, 5e-8);
    EXPECT_NEAR(r.t, c.t, 5e-6);
    EXPECT_NEAR(r.p, c.p, 5e-7);
    EXPECT_NEAR(r.ci_low, c.lo, 5e-8);
    EXPECT_NEAR(r.ci_high, c.hi, 5e-8);
  }
}

TEST(BlandAltman, MatchesBlandAltman1986Pefr) {
  const std::vector<double> wright = {494, 395, 516, 434, 476, 557, 413, 442, 650,
                                      433, 417, 656, 267, 478, 178, 423, 427};
  const std::vector<double> mini = {512, 430, 520, 428, 500, 600, 364, 380, 658,
                                    445, 432, 626, 260, 477, 259, 350, 451};
  const auto r = bland_altman(wright, mini);
  EXPECT_NEAR(r.bias, -2.118, 5e-4);
  EXPECT_NEAR(r.sd, 38.765, 5e-4);
  EXPECT_NEAR(r.lower_limit, -78.10, 5e-3);
  EXPECT_NEAR(r.upper_limit, 73.86, 5e-3);
  EXPECT_NEAR(r.bias_ci_low, -22.05, 5e-3);
  EXPECT_NEAR(r.bias_ci_high, 17.81, 5e-3);
  EXPECT_NEAR(r.limit_se, 16.395, 5e-4);
  EXPECT_NEAR(r.lower_limit_ci_low, -112.85, 5e-3);
  EXPECT_NEAR(r.lower_limit_ci_high, -43.34, 5e-3);
  EXPECT_NEAR(r.upper_limit_ci_low, 39.11, 5e-3);
  EXPECT_NEAR(r.upper_limit_ci_high, 108.62, 5e-3);
  EXPECT_NEAR(r.cv_percent, 8.59, 5e-3);
  EXPECT_NEAR(r.within_subject_cv_percent, 6.07, 5e-3);
  EXPECT_NEAR(r.repeatability_coefficient, 75.98, 5e-3);
}

TEST(Icc, MatchesShroutFleiss1979) {
  const std::vector<std::vector<double>> rows = {{9, 2, 5, 8}, {6, 1, 3, 2},  {8, 4, 6, 8},
                                                 {7, 1, 2, 6}, {10, 5, 6, 9}, {6, 2, 4, 7}};
  const auto r = intraclass_correlation(rows);
  EXPECT_NEAR(r.icc_1_1, 0.1657, 5e-5);
  EXPECT_NEAR(r.icc_2_1, 0.2898, 5e-5);
  EXPECT_NEAR(r.icc_3_1, 0.7148, 5e-5);
  EXPECT_NEAR(r.icc_1_k, 0.4428, 5e-5);
  EXPECT_NEAR(r.icc_2_k, 0.6201, 5e-5);
  EXPECT_NEAR(r.icc_3_k, 0.9093, 5e-5);
  EXPECT_NEAR(r.f_3_1, 11.0272, 5e-5);
  EXPECT_NEAR(r.p_3_1, 1.346e-4, 5e-8);
  EXPECT_NEAR(r.ci_3_1_low, 0.3425, 5e-5);
  EXPECT_NEAR(r.ci_3_1_high, 0.9459, 5e-5);
  EXPECT_LT(r.ci_2_1_low, r.icc_2_1);
  EXPECT_GT(r.ci_2_1_high, r.icc_2_1);
}

TEST(Agreement, SpearmanRegressionAndPairedT) {
  // y = 2x + 1 exactly: regression recovers it, ranks agree perfectly.
  const std::vector<double> x = {1, 3, 2, 5, 4}, y = {3, 7, 5, 11, 9};
  const auto reg = linear_regression(x, y);
  EXPECT_NEAR(reg.slope, 2.0, 1e-12);
  EXPECT_NEAR(reg.intercept, 1.0, 1e-12);
  EXPECT_NEAR(reg.r_squared, 1.0, 1e-12);
  EXPECT_NEAR(spearman(x, {10, 30, 20, 50, 40}), 1.0, 1e-12);
  // Ties get mean ranks: ranks of {1,2,2,3} are {1, 2.5, 2.5, 4}.
  EXPECT_NEAR(spearman({1, 2, 2, 3}, {1, 2.5, 2.5, 4}), 1.0, 1e-12);
  // Paired t on d = {1, 2, 3}: mean 2, sd 1, t = 2 sqrt(3), df 2; p = 0.07417990 (t distribution).
  const auto t = paired_t_test({2, 4, 6}, {1, 2, 3});
  EXPECT_NEAR(t.t, 2 * std::sqrt(3.0), 1e-12);
  EXPECT_EQ(t.df, 2);
  EXPECT_NEAR(t.p, 0.07417990, 5e-8);
}

TEST(Agreement, BadInput) {
  EXPECT_THROW(pearson({1, 2, 3}, {1, 2}), InvalidInputError);
  EXPECT_THROW(pearson({1, 2}, {1, 2}), InvalidInputError);
  EXPECT_THROW(pearson({1, 1, 1}, {1, 2, 3}), InvalidInputError);
  EXPECT_THROW(bland_altman({1, 2, 3}, {1, 2, 3}), InvalidInputError);
}
