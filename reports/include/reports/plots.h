#pragma once
// Figures as PNG bytes, drawn with VTK's charts and renderer offscreen.
// VTK 9.1 on Debian renders only through X: every function here needs a
// display (use xvfb-run) and returns an empty vector without one.
#include <string>
#include <vector>

#include "metrics/mesh.h"

namespace rvbench::reports {

/// True when a display is available for rendering ($DISPLAY set).
bool can_render();

struct Series {
  std::string name;
  std::vector<double> x, y;
  bool line = true;  ///< false: points
};

struct PlotSpec {
  std::string title, x_label, y_label;
  int width = 640, height = 480;
};

/// Lines and point sets on one chart.
std::vector<unsigned char> plot_png(const PlotSpec& spec, const std::vector<Series>& series);
/// A bar histogram: counts over equal bins of [lo, hi].
std::vector<unsigned char> histogram_png(const PlotSpec& spec, const std::vector<int>& counts, double lo, double hi);
/// The mesh from three azimuths (0, 120, 240 deg), coloured by
/// point_data[scalar] when present (blue-red over [lo, hi]).
std::vector<unsigned char> render_mesh_png(const TriangleMesh& mesh, const std::string& scalar, double lo, double hi,
                                           const std::string& title);

std::string base64(const std::vector<unsigned char>& bytes);

}  // namespace rvbench::reports
