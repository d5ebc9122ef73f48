#pragma once
// Agreement between paired series (a method against a reference): exact
// p-values and confidence intervals from Boost.Math distributions.
#include <vector>

namespace rvbench {

struct PearsonResult {
  int n = 0;
  double r = 0;
  double t = 0;                    ///< r sqrt(n-2) / sqrt(1-r^2), df = n - 2
  double p = 0;                    ///< Exact two-sided: 2 P(T_{n-2} > |t|).
  double ci_low = 0, ci_high = 0;  ///< 95 % Fisher-z interval.
};

struct RegressionResult {
  double slope = 0, intercept = 0, r_squared = 0;
};

struct PairedTTest {
  double mean_difference = 0, t = 0, p = 0;
  int df = 0;
};

/// Bland-Altman of d = x - y: bias, SD, 95 % limits (bias +- 1.96 SD), the
/// bias's t-interval and the limits' intervals with the 1999 standard error
/// s sqrt(1/n + 1.96^2 / (2 (n-1))).
struct BlandAltmanResult {
  double bias = 0, sd = 0;
  double lower_limit = 0, upper_limit = 0;
  double bias_ci_low = 0, bias_ci_high = 0;
  double limit_se = 0;
  double lower_limit_ci_low = 0, lower_limit_ci_high = 0;
  double upper_limit_ci_low = 0, upper_limit_ci_high = 0;
  /// SD(d) / grand mean, %.
  double cv_percent = 0;
  /// Within-subject SD (SD(d) / sqrt 2) / grand mean, %.
  double within_subject_cv_percent = 0;
  /// 1.96 SD(d).
  double repeatability_coefficient = 0;
};

/// Intraclass correlations of Shrout and Fleiss (1979) for an n x k table
/// (n subjects, k raters), with the F test and 95 % intervals of ICC(2,1)
/// and ICC(3,1).
struct IccResult {
  double icc_1_1 = 0, icc_2_1 = 0, icc_3_1 = 0, icc_1_k = 0, icc_2_k = 0, icc_3_k = 0;
  double f_3_1 = 0, p_3_1 = 0;  ///< F = BMS / EMS, df (n-1, (n-1)(k-1)).
  double ci_3_1_low = 0, ci_3_1_high = 0;
  double ci_2_1_low = 0, ci_2_1_high = 0;
};

struct AgreementResult {
  int n = 0;
  double mean_x = 0, sd_x = 0, mean_y = 0, sd_y = 0;
  PearsonResult pearson;
  double spearman_rho = 0;
  RegressionResult regression;  ///< y on x
  PairedTTest paired_t;
  BlandAltmanResult bland_altman;
  IccResult icc;  ///< Of the two series as two raters.
};

/// Each throws InvalidInputError for series of different lengths, n < 3,
/// non-finite values or zero variance where a statistic needs variance.
PearsonResult pearson(const std::vector<double>& x, const std::vector<double>& y);
double spearman(const std::vector<double>& x, const std::vector<double>& y);
RegressionResult linear_regression(const std::vector<double>& x, const std::vector<double>& y);
PairedTTest paired_t_test(const std::vector<double>& x, const std::vector<double>& y);
BlandAltmanResult bland_altman(const std::vector<double>& x, const std::vector<double>& y);
/// rows: n subjects, each with k >= 2 ratings.
IccResult intraclass_correlation(const std::vector<std::vector<double>>& rows);
AgreementResult agreement(const std::vector<double>& x, const std::vector<double>& y);

/// Arithmetic mean, summed in order; NaN for an empty series.
double mean(const std::vector<double>& v);
/// Sample standard deviation (n - 1 in the denominator); NaN for fewer than
/// two values.
double sample_sd(const std::vector<double>& v);

}  // namespace rvbench
