#include "metrics/agreement.h"

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <numeric>
#include <string>

#include "rvbench/errors.h"

namespace rvbench {
namespace bm = boost::math;

namespace {
void check(const std::vector<double>& x, const std::vector<double>& y, const char* what) {
  if (x.size() != y.size())
    throw InvalidInputError(std::string(what) + ": series of different lengths (" +
                            std::to_string(x.size()) + " and " + std::to_string(y.size()) + ")");
  if (x.size() < 3)
    throw InvalidInputError(std::string(what) + ": needs n >= 3 pairs, got " +
                            std::to_string(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw InvalidInputError(std::string(what) + ": value " + std::to_string(i) +
                              " is not finite");
}
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && v[idx[j + 1]] == v[idx[i]]) ++j;
    const double avg = 0.5 * static_cast<double>(i + j) + 1.0;  // ties share the mean rank
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = avg;
    i = j + 1;
  }
  return r;
}
double two_sided_t(double t, double df) {
  return 2 * bm::cdf(bm::complement(bm::students_t(df), std::abs(t)));
}
}  // namespace

PearsonResult pearson(const std::vector<double>& x, const std::vector<double>& y) {
  check(x, y, "Pearson correlation");
  const double mx = mean(x), my = mean(y);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (sxx <= 0 || syy <= 0)
    throw InvalidInputError("Pearson correlation: a series has zero variance");
  PearsonResult r;
  r.n = static_cast<int>(x.size());
  r.r = std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
  const double df = r.n - 2;
  r.t = std::abs(r.r) < 1 ? r.r * std::sqrt(df / (1 - r.r * r.r)) : std::copysign(INFINITY, r.r);
  r.p = std::isfinite(r.t) ? two_sided_t(r.t, df) : 0.0;
  if (r.n > 3 && std::abs(r.r) < 1) {
    const double z = std::atanh(r.r), se = 1 / std::sqrt(r.n - 3.0);
    const double q = bm::quantile(bm::normal(), 0.975);
    r.ci_low = std::tanh(z - q * se);
    r.ci_high = std::tanh(z + q * se);
  } else {
    r.ci_low = r.ci_high = r.r;
  }
  return r;
}

double spearman(const std::vector<double>& x, const std::vector<double>& y) {
  check(x, y, "Spearman correlation");
  return pearson(ranks(x), ranks(y)).r;
}

RegressionResult linear_regression(const std::vector<double>& x, const std::vector<double>& y) {
  check(x, y, "linear regression");
  const double mx = mean(x), my = mean(y);
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  if (sxx <= 0) throw InvalidInputError("linear regression: x has zero variance");
  RegressionResult r;
  r.slope = sxy / sxx;
  r.intercept = my - r.slope * mx;
  const double pr = pearson(x, y).r;
  r.r_squared = pr * pr;
  return r;
}

PairedTTest paired_t_test(const std::vector<double>& x, const std::vector<double>& y) {
  check(x, y, "paired t-test");
  std::vector<double> d(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) d[i] = x[i] - y[i];
  const double s = sample_sd(d);
  if (s <= 0) throw InvalidInputError("paired t-test: the differences have zero variance");
  PairedTTest t;
  t.mean_difference = mean(d);
  t.df = static_cast<int>(d.size()) - 1;
  t.t = t.mean_difference / (s / std::sqrt(static_cast<double>(d.size())));
  t.p = two_sided_t(t.t, t.df);
  return t;
}

BlandAltmanResult bland_altman(const std::vector<double>& x, const std::vector<double>& y) {
  check(x, y, "Bland-Altman");
  const std::size_t n = x.size();
  std::vector<double> d(n), all;
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = x[i] - y[i];
    all.push_back(x[i]);
    all.push_back(y[i]);
  }
  BlandAltmanResult r;
  r.bias = mean(d);
  r.sd = sample_sd(d);
  if (r.sd <= 0) throw InvalidInputError("Bland-Altman: the differences have zero variance");
  constexpr double z = 1.96;
  r.lower_limit = r.bias - z * r.sd;
  r.upper_limit = r.bias + z * r.sd;
  const double tq = bm::quantile(bm::students_t(static_cast<double>(n - 1)), 0.975);
  const double se_bias = r.sd / std::sqrt(static_cast<double>(n));
  r.bias_ci_low = r.bias - tq * se_bias;
  r.bias_ci_high = r.bias + tq * se_bias;
  r.limit_se = r.sd * std::sqrt(1.0 / n + z * z / (2.0 * (n - 1)));
  r.lower_limit_ci_low = r.lower_limit - tq * r.limit_se;
  r.lower_limit_ci_high = r.lower_limit + tq * r.limit_se;
  r.upper_limit_ci_low = r.upper_limit - tq * r.limit_se;
  r.upper_limit_ci_high = r.upper_limit + tq * r.limit_se;
  const double grand = mean(all);
  r.cv_percent = 100 * r.sd / grand;
  r.within_subject_cv_percent = 100 * r.sd / std::sqrt(2.0) / grand;
  r.repeatability_coefficient = z * r.sd;
  return r;
}

IccResult intraclass_correlation(const std::vector<std::vector<double>>& rows) {
  const std::size_t n = rows.size();
  if (n < 3) throw InvalidInputError("ICC: needs at least 3 subjects");
  const std::size_t k = rows[0].size();
  if (k < 2) throw InvalidInputError("ICC: needs at least 2 ratings per subject");
  double grand = 0;
  for (const auto& r : rows) {
    if (r.size() != k)
      throw InvalidInputError("ICC: every subject needs the same number of ratings");
    for (double v : r) {
      if (!std::isfinite(v)) throw InvalidInputError("ICC: a rating is not finite");
      grand += v;
    }
  }
  grand /= static_cast<double>(n * k);
  std::vector<double> col(k, 0.0);
  double ss_rows = 0, ss_total = 0;
  for (const auto& r : rows) {
    const double m = mean(r);
    ss_rows += k * (m - grand) * (m - grand);
    for (std::size_t j = 0; j < k; ++j) {
      col[j] += r[j] / static_cast<double>(n);
      ss_total += (r[j] - grand) * (r[j] - grand);
    }
  }
  double ss_cols = 0;
  for (double c : col) ss_cols += n * (c - grand) * (c - grand);
  const double ss_error = ss_total - ss_rows - ss_cols;
  const double dn = static_cast<double>(n), dk = static_cast<double>(k);
  const double bms = ss_rows / (dn - 1), jms = ss_cols / (dk - 1),
               ems = ss_error / ((dn - 1) * (dk - 1));
  const double wms = (ss_total - ss_rows) / (dn * (dk - 1));
  if (!(bms > 0) || !(ems > 0))
    throw InvalidInputError("ICC: zero variance between or within subjects");
  IccResult r;
  r.icc_1_1 = (bms - wms) / (bms + (dk - 1) * wms);
  r.icc_2_1 = (bms - ems) / (bms + (dk - 1) * ems + dk * (jms - ems) / dn);
  r.icc_3_1 = (bms - ems) / (bms + (dk - 1) * ems);
  r.icc_1_k = (bms - wms) / bms;
  r.icc_2_k = (bms - ems) / (bms + (jms - ems) / dn);
  r.icc_3_k = (bms - ems) / bms;
  const double df1 = dn - 1, df2 = (dn - 1) * (dk - 1);
  r.f_3_1 = bms / ems;
  r.p_3_1 = bm::cdf(bm::complement(bm::fisher_f(df1, df2), r.f_3_1));
  const double fl = r.f_3_1 / bm::quantile(bm::fisher_f(df1, df2), 0.975);
  const double fu = r.f_3_1 * bm::quantile(bm::fisher_f(df2, df1), 0.975);
  r.ci_3_1_low = (fl - 1) / (fl + dk - 1);
  r.ci_3_1_high = (fu - 1) / (fu + dk - 1);
  // ICC(2,1) interval: Satterthwaite degrees of freedom (Shrout and Fleiss 1979, eq. 13).
  const double icc = r.icc_2_1;
  const double a = dk * icc / (dn * (1 - icc));
  const double b = 1 + dk * icc * (dn - 1) / (dn * (1 - icc));
  const double v =
      (a * jms + b * ems) * (a * jms + b * ems) /
      ((a * jms) * (a * jms) / (dk - 1) + (b * ems) * (b * ems) / ((dn - 1) * (dk - 1)));
  const double f_star = bm::quantile(bm::fisher_f(df1, v), 0.975);
  const double f_lower = bm::quantile(bm::fisher_f(v, df1), 0.975);
  r.ci_2_1_low =
      dn * (bms - f_star * ems) / (f_star * (dk * jms + (dk * dn - dk - dn) * ems) + dn * bms);
  r.ci_2_1_high =
      dn * (f_lower * bms - ems) / (dk * jms + (dk * dn - dk - dn) * ems + dn * f_lower * bms);
  return r;
}

AgreementResult agreement(const std::vector<double>& x, const std::vector<double>& y) {
  check(x, y, "agreement");
  AgreementResult r;
  r.n = static_cast<int>(x.size());
  r.mean_x = mean(x);
  r.sd_x = sample_sd(x);
  r.mean_y = mean(y);
  r.sd_y = sample_sd(y);
  r.pearson = pearson(x, y);
  r.spearman_rho = spearman(x, y);
  r.regression = linear_regression(x, y);
  r.paired_t = paired_t_test(x, y);
  r.bland_altman = bland_altman(x, y);
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < x.size(); ++i) rows.push_back({x[i], y[i]});
  r.icc = intraclass_correlation(rows);
  return r;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double sample_sd(const std::vector<double>& v) {
  if (v.size() < 2) return NAN;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace rvbench
