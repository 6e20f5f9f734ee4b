#pragma once
// Internal: inline SVG line plots for the report (no scripts, no external files).
#include <string>
#include <vector>

namespace armtrack::store::detail {

struct Series {
  std::string name;
  std::string color;
  std::vector<double> x, y;
};

struct Band {
  double x0, x1;
  std::string color;  ///< fill, drawn translucent behind the lines
};

struct PlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  int width = 880;
  int height = 260;
  bool equal_axes = false;  ///< same scale on x and y (a path seen from the front)
};

std::string line_plot(const std::vector<Series>& series, const std::vector<Band>& bands,
                      const PlotOptions& options);

/// "&", "<", ">" and quotes escaped for HTML text and attributes.

}  // namespace armtrack::store::detail
