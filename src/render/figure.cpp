#include "render/figure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/scene.hpp"

namespace normpack::render {

namespace {

constexpr int kMargin = 16, kGap = 16, kHeading = 34, kTitle = 90, kRowGap = 10, kBar = 14, kBarText = 48;
constexpr Rgb kInk = {20, 20, 20}, kGrey = {90, 90, 90};

// Ticks of a scale from nice_scale: its step, by the scale's leading digit.
double tick_step(double scale) {
  const double p = std::pow(10.0, std::floor(std::log10(scale) + 1e-9));
  const double m = scale / p;
  return (m < 1.5 ? 0.2 : m < 2.2 ? 0.5 : m < 3 ? 0.5 : 1.0) * p;
}

std::string format_tick(double v, double step) {
  int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  if (std::fabs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6) ++decimals;
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

}  // namespace

FigureLayout figure_layout(std::size_t columns, int size) {
  FigureLayout l;
  l.size = size;
  const int n = static_cast<int>(columns);
  l.width = 2 * kMargin + n * size + (n - 1) * kGap;
  for (int i = 0; i < n; ++i) l.column_x.push_back(kMargin + i * (size + kGap));
  l.shaded_y = kMargin + kHeading + kTitle;
  l.difference_y = l.shaded_y + size + kRowGap;
  l.height = l.difference_y + size + kRowGap + kBar + kBarText + kMargin;
  return l;
}

Image compose_figure(const std::vector<FigureColumn>& columns, int size, const std::string& font_path,
                     const std::string& heading) {
  const FigureLayout l = figure_layout(columns.size(), size);
  const Font big(font_path, 20), medium(font_path, 15), small(font_path, 13);
  Image img(l.width, l.height);
  big.draw(img, kMargin, kMargin + big.ascent(), heading, kInk);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const FigureColumn& col = columns[c];
    const int x = l.column_x[c];
    int y = kMargin + kHeading + medium.ascent();
    medium.draw(img, x, y, col.title, kInk);
    for (const std::string& line : col.lines) {
      y += 18;
      small.draw(img, x, y, line, kGrey);
    }
    img.paste_rgba(col.shaded, size, size, x, l.shaded_y);
    if (col.difference.empty()) {
      int ny = l.difference_y + small.ascent() + 4;
      for (const std::string& note : col.notes) {
        small.draw(img, x, ny, note, kGrey);
        ny += 18;
      }
      continue;
    }
    img.paste_rgba(col.difference, size, size, x, l.difference_y);
    // The colour bar, its ticks and the bound's mark.
    const int by = l.difference_y + size + kRowGap;
    for (int i = 0; i < size; ++i) img.fill(x + i, by, 1, kBar, ramp(static_cast<double>(i) / (size - 1)));
    const double step = tick_step(col.scale_deg);
    const int ticks = static_cast<int>(std::lround(col.scale_deg / step));
    for (int t = 0; t <= ticks; ++t) {
      const double v = t * step;
      const int tx = x + static_cast<int>(std::lround(v / col.scale_deg * (size - 1)));
      img.fill(tx, by + kBar, 1, 4, kInk);
      const std::string label = format_tick(v, step);
      const int w = small.width(label);
      small.draw(img, std::clamp(tx - w / 2, x - 4, x + size + 4 - w), by + kBar + 5 + small.ascent(), label, kInk);
    }
    if (col.bound_deg > 0 && col.bound_deg <= col.scale_deg) {
      const int bx = x + static_cast<int>(std::lround(col.bound_deg / col.scale_deg * (size - 1)));
      img.fill(bx - 1, by - 3, 3, kBar + 3, {220, 30, 30});
    }
    const std::string caption = "degrees from the original; red: the bound";
    small.draw(img, x, by + kBar + 24 + small.ascent(), caption, kGrey);
  }
  return img;
}

}  // namespace normpack::render
