#pragma once
// A small SVG line-plot writer for the tools' figures (fit over data, traces): axes with
// round-number ticks, lines or markers, a legend. No dependency, deterministic output, opens in
// any browser or vector editor.

#include <string>
#include <vector>

namespace gi::io {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  bool markers = false;  // dots (data) instead of a line (model)
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
};

// Writes the plot atomically; non-finite points are skipped, markers thinned to about 400 per
// series. The axes span the marker series (the data) when there are any, the lines clipped to
// them; the legend stands in a margin right of the frame, which widens the figure beyond
// `width`. Throws InputError when the file cannot be written.
void write_svg(const std::string& path, const Plot& plot, int width = 720, int height = 480);

}  // namespace gi::io
