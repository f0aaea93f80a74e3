// The paper's Figure 1 for any mesh, composed from rendered panels: a
// column per set of normals (the mesh's own first, then one per codec),
// the shaded mesh above its per-pixel angular-difference map, each map with
// a colour bar in degrees and each column titled with its codec, bits and
// certified bound.
//
// Thread safety: none needed; pure functions of their arguments.
#pragma once

#include <string>
#include <vector>

#include "render/image.hpp"

namespace normpack::render {

struct FigureColumn {
  std::string title;                 // e.g. "8 bits"
  std::vector<std::string> lines;    // under the title: the codec, its bound
  std::vector<std::uint8_t> shaded;  // RGBA, size x size, rows from the top
  // The difference map (RGBA, size x size) through ramp() from 0 to
  // scale_deg; empty for the reference column, which shows `notes` there.
  std::vector<std::uint8_t> difference;
  double scale_deg = 1;
  double bound_deg = 0;  // marked on the colour bar; 0 for none
  std::vector<std::string> notes;
};

// Where the figure puts each column's two images (so that tests can find them).
struct FigureLayout {
  int width = 0, height = 0, size = 0;
  std::vector<int> column_x;
  int shaded_y = 0, difference_y = 0;
};
FigureLayout figure_layout(std::size_t columns, int size);

// The figure. Throws std::runtime_error if the font cannot be read.
Image compose_figure(const std::vector<FigureColumn>& columns, int size, const std::string& font_path,
                     const std::string& heading);

}  // namespace normpack::render
