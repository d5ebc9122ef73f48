#pragma once
// Figures as PNG bytes, drawn with VTK's charts and renderer offscreen.
// VTK 9.1 on Debian renders only through X: every function here needs a
// display (use xvfb-run) and returns an empty vector without one.
#include <string>
#include <utility>
#include <vector>

#include "rvbench/triangle_mesh.h"

namespace rvbench::reports {

/// True when a display is available for rendering ($DISPLAY set).
bool can_render();

struct Series {
  std::string name;
  std::vector<double> x, y;
  bool line = true;  ///< false: points
  /// Colour from the palette by this index (-1: by the series' position),
  /// and a line pattern (0 solid, 1 dashed, 2 dotted, 3 dash-dot; cycles),
  /// so that two groupings (family and method) stay apart beyond 7 lines.
  int colour = -1;
  int pattern = 0;
};

struct PlotSpec {
  PlotSpec(std::string title_, std::string x_label_, std::string y_label_, int width_ = 640,
           int height_ = 480, std::vector<std::string> x_categories_ = {})
      : title(std::move(title_)),
        x_label(std::move(x_label_)),
        y_label(std::move(y_label_)),
        width(width_),
        height(height_),
        x_categories(std::move(x_categories_)) {}
  std::string title, x_label, y_label;
  int width = 640, height = 480;  ///< pixels
  /// When set, x is categorical: x = 0, 1, ... are labelled with these.
  std::vector<std::string> x_categories;
};

/// Lines and point sets on one chart.
std::vector<unsigned char> plot_png(const PlotSpec& spec, const std::vector<Series>& series);
/// A bar histogram: counts over equal bins of [lo, hi].
std::vector<unsigned char> histogram_png(const PlotSpec& spec, const std::vector<int>& counts,
                                         double lo, double hi);
/// The mesh from three azimuths (0, 120, 240 deg), coloured by
/// point_data[scalar] when present (blue-red over [lo, hi]).
std::vector<unsigned char> render_mesh_png(const TriangleMesh& mesh, const std::string& scalar,
                                           double lo, double hi, const std::string& title);

std::string base64(const std::vector<unsigned char>& bytes);

}  // namespace rvbench::reports
