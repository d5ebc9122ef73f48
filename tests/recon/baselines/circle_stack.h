#pragma once
// Stacks of concentric circles, the analytic inputs of the peer tests.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "rvbench/contours.h"

namespace rvbench::test_support {

/// One short-axis slice per position z[k] (mm, 1 mm pixels) holding an RV
/// circle of radius r[k] (mm) about pixel (100, 100), 0.25 mm between points.
inline Frame circle_stack(const std::vector<double>& r, const std::vector<double>& z) {
  Frame f;
  for (std::size_t k = 0; k < z.size(); ++k) {
    Slice s;
    s.id = std::string("s").append(std::to_string(k));
    s.geometry.image_position_patient = {0, 0, z[k]};
    Contour c;
    c.structure = "RV";
    const int n = static_cast<int>(2 * std::numbers::pi * r[k] / 0.25);
    for (int q = 0; q < n; ++q) {
      const double a = 2 * std::numbers::pi * q / n;
      c.points_px.emplace_back(100 + r[k] * std::cos(a), 100 + r[k] * std::sin(a));
    }
    s.contours.push_back(c);
    f.slices.push_back(s);
  }
  return f;
}

}  // namespace rvbench::test_support
