#include "src/io/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "src/io/atomic_file.hpp"

namespace gi::io {

namespace {
const char* const palette[] = {"#000000", "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                               "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f"};

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

// Round tick spacing (1, 2, 5 × 10^k) giving about `target` ticks over [lo, hi].
double tick_step(double lo, double hi, int target) {
  const double raw = (hi - lo) / target;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

std::string label_of(double x) {
  std::ostringstream o;
  o.precision(4);
  o << (std::abs(x) < 1e-12 ? 0.0 : x);
  return o.str();
}
}  // namespace

void write_svg(const std::string& path, const Plot& plot, int width, int height) {
  // The axes span the data (the marker series) when there are any, so that a model that runs
  // off (a spike, a model that never stops) is cut at the frame instead of flattening the data;
  // without data, every series.
  bool data = false;
  for (const auto& s : plot.series) data = data || s.markers;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : plot.series) {
    if (data && !s.markers) continue;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (!(y1 > y0)) y1 = y0 + 1.0;
  const double pad = 0.06 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  // The legend has a margin of its own on the right, as wide as its longest label (about 7 px a
  // character at 12 px), so that it never lies on the curves.
  std::size_t longest = 0;
  for (const auto& s : plot.series) longest = std::max(longest, s.label.size());
  const double legend = plot.series.empty() ? 0.0 : 34.0 + 7.0 * double(longest);
  width += static_cast<int>(legend);
  const double left = 80, right = 20 + legend, top = 40, bottom = 60;
  const double pw = width - left - right, ph = height - top - bottom;
  auto X = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return top + (y1 - y) / (y1 - y0) * ph; };

  AtomicFile file(path);
  auto& o = file.stream();
  o.precision(6);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
    << escape(plot.title) << "</text>\n";
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  const double xs = tick_step(x0, x1, 6), ys = tick_step(y0, y1, 6);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
    o << "<line x1=\"" << X(x) << "\" y1=\"" << top + ph << "\" x2=\"" << X(x) << "\" y2=\""
      << top + ph + 5 << "\" stroke=\"black\"/><line x1=\"" << X(x) << "\" y1=\"" << top
      << "\" x2=\"" << X(x) << "\" y2=\"" << top + ph << "\" stroke=\"#e5e5e5\"/>\n";
    o << "<text x=\"" << X(x) << "\" y=\"" << top + ph + 18 << "\" text-anchor=\"middle\">"
      << label_of(x) << "</text>\n";
  }
  for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) {
    o << "<line x1=\"" << left - 5 << "\" y1=\"" << Y(y) << "\" x2=\"" << left << "\" y2=\"" << Y(y)
      << "\" stroke=\"black\"/><line x1=\"" << left << "\" y1=\"" << Y(y) << "\" x2=\"" << left + pw
      << "\" y2=\"" << Y(y) << "\" stroke=\"#e5e5e5\"/>\n";
    o << "<text x=\"" << left - 8 << "\" y=\"" << Y(y) + 4 << "\" text-anchor=\"end\">"
      << label_of(y) << "</text>\n";
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << height - 15 << "\" text-anchor=\"middle\">"
    << escape(plot.x_label) << "</text>\n";
  o << "<text transform=\"translate(18," << top + ph / 2
    << ") rotate(-90)\" text-anchor=\"middle\">" << escape(plot.y_label) << "</text>\n";
  o << "<clipPath id=\"plot\"><rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw
    << "\" height=\"" << ph << "\"/></clipPath>\n<g clip-path=\"url(#plot)\">\n";
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& s = plot.series[k];
    const char* colour = palette[k % (sizeof(palette) / sizeof(*palette))];
    const std::size_t n = std::min(s.x.size(), s.y.size());
    const std::size_t stride = s.markers ? std::max<std::size_t>(1, n / 400) : 1;
    if (s.markers) {
      for (std::size_t i = 0; i < n; i += stride)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          o << "<circle cx=\"" << X(s.x[i]) << "\" cy=\"" << Y(s.y[i]) << "\" r=\"1.8\" fill=\""
            << colour << "\"/>\n";
    } else {
      o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.4\" points=\"";
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          o << X(s.x[i]) << ',' << Y(s.y[i]) << ' ';
      o << "\"/>\n";
    }
  }
  o << "</g>\n";
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const double ly = top + 14 + 16 * double(k);
    const char* colour = palette[k % (sizeof(palette) / sizeof(*palette))];
    o << "<rect x=\"" << left + pw + 14 << "\" y=\"" << ly - 6
      << "\" width=\"12\" height=\"4\" fill=\"" << colour << "\"/><text x=\"" << left + pw + 32
      << "\" y=\"" << ly << "\">" << escape(plot.series[k].label) << "</text>\n";
  }
  o << "</svg>\n";
  file.commit();
}

}  // namespace gi::io
