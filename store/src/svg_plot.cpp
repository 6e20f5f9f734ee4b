#include "svg_plot.hpp"

#include <armtrack/store/report.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace armtrack::store::detail {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// A "nice" tick step (1, 2, 5 x 10^k) giving about `target` ticks over `span`.
double nice_step(double span, int target) {
  const double raw = span / target, mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10.0 * mag;
}

}  // namespace

std::string line_plot(const std::vector<Series>& series, const std::vector<Band>& bands,
                      const PlotOptions& o) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (!std::isfinite(x0)) x0 = 0.0, x1 = 1.0;
  if (!(y1 > y0)) y0 -= 1.0, y1 += 1.0;
  const double pad = 0.06 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  const int ml = 62, mr = 16, mt = 30, mb = 42;
  const int pw = o.width - ml - mr, ph = o.height - mt - mb;
  if (o.equal_axes) {  // widen the tighter range so that 1 unit is as long on both axes
    const double sx = (x1 - x0) / pw, sy = (y1 - y0) / ph, s = std::max(sx, sy);
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    x0 = cx - 0.5 * s * pw, x1 = cx + 0.5 * s * pw, y0 = cy - 0.5 * s * ph, y1 = cy + 0.5 * s * ph;
  }
  auto X = [&](double x) { return ml + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return mt + (y1 - y) / (y1 - y0) * ph; };
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " + std::to_string(o.width) +
                    " " + std::to_string(o.height) + "\" class=\"plot\" role=\"img\" aria-label=\"" +
                    html_escape(o.title) + "\">\n";
  svg += "<text x=\"" + std::to_string(ml) + "\" y=\"18\" class=\"pt\">" + html_escape(o.title) + "</text>\n";
  for (const auto& b : bands) {
    const double a = X(std::max(b.x0, x0)), e = X(std::min(b.x1, x1));
    if (e <= a) continue;
    svg += "<rect x=\"" + fmt("%.1f", a) + "\" y=\"" + std::to_string(mt) + "\" width=\"" +
           fmt("%.1f", std::max(e - a, 1.0)) + "\" height=\"" + std::to_string(ph) + "\" fill=\"" + b.color +
           "\" fill-opacity=\"0.25\"/>\n";
  }
  const double xs = nice_step(x1 - x0, 10), ys = nice_step(y1 - y0, 5);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1 + 1e-9; t += xs)
    svg += "<line x1=\"" + fmt("%.1f", X(t)) + "\" x2=\"" + fmt("%.1f", X(t)) + "\" y1=\"" +
           std::to_string(mt) + "\" y2=\"" + std::to_string(mt + ph) + "\" class=\"grid\"/><text x=\"" +
           fmt("%.1f", X(t)) + "\" y=\"" + std::to_string(mt + ph + 16) + "\" class=\"tick\" " +
           "text-anchor=\"middle\">" + fmt("%g", std::abs(t) < 1e-12 ? 0.0 : t) + "</text>\n";
  for (double v = std::ceil(y0 / ys) * ys; v <= y1 + 1e-9; v += ys)
    svg += "<line x1=\"" + std::to_string(ml) + "\" x2=\"" + std::to_string(ml + pw) + "\" y1=\"" +
           fmt("%.1f", Y(v)) + "\" y2=\"" + fmt("%.1f", Y(v)) + "\" class=\"grid\"/><text x=\"" +
           std::to_string(ml - 6) + "\" y=\"" + fmt("%.1f", Y(v) + 4) + "\" class=\"tick\" " +
           "text-anchor=\"end\">" + fmt("%g", std::abs(v) < 1e-12 ? 0.0 : v) + "</text>\n";
  svg += "<rect x=\"" + std::to_string(ml) + "\" y=\"" + std::to_string(mt) + "\" width=\"" +
         std::to_string(pw) + "\" height=\"" + std::to_string(ph) + "\" class=\"frame\"/>\n";
  svg += "<text x=\"" + std::to_string(ml + pw / 2) + "\" y=\"" + std::to_string(o.height - 6) +
         "\" class=\"axis\" text-anchor=\"middle\">" + html_escape(o.x_label) + "</text>\n";
  svg += "<text transform=\"translate(14," + std::to_string(mt + ph / 2) +
         ") rotate(-90)\" class=\"axis\" text-anchor=\"middle\">" + html_escape(o.y_label) + "</text>\n";
  int legend_x = ml + pw;
  for (auto it = series.rbegin(); it != series.rend(); ++it) {
    legend_x -= 14 + 7 * static_cast<int>(it->name.size()) + 18;
    svg += "<rect x=\"" + std::to_string(legend_x) + "\" y=\"10\" width=\"14\" height=\"4\" fill=\"" +
           it->color + "\"/><text x=\"" + std::to_string(legend_x + 18) + "\" y=\"16\" class=\"tick\">" +
           html_escape(it->name) + "</text>\n";
  }
  for (const auto& s : series) {
    // At most ~1500 vertices per line: every k-th sample.
    const std::size_t step = std::max<std::size_t>(1, s.x.size() / 1500);
    std::string pts;
    for (std::size_t i = 0; i < s.x.size(); i += step) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      pts += fmt("%.1f", X(s.x[i])) + "," + fmt("%.1f", Y(s.y[i])) + " ";
    }
    svg +=
        "<polyline fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"1.6\" points=\"" + pts + "\"/>\n";
  }
  return svg + "</svg>\n";
}

}  // namespace armtrack::store::detail
