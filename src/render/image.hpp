// RGB images as the figure composes them, their PNG encoding (libpng) and
// text drawn into them (FreeType, with a TrueType font read at run time).
//
// Thread safety: an Image or a Font is one thread's at a time; distinct
// objects are independent.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace normpack::render {

using Rgb = std::array<std::uint8_t, 3>;

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // rows from the top, 3 bytes a pixel
  Image(int w, int h, Rgb fill = {255, 255, 255});
  std::uint8_t* at(int x, int y) { return &rgb[3 * (static_cast<std::size_t>(y) * width + x)]; }
  const std::uint8_t* at(int x, int y) const { return &rgb[3 * (static_cast<std::size_t>(y) * width + x)]; }
  // Clipped to the image.
  void fill(int x, int y, int w, int h, Rgb colour);
  // An RGBA image (rows from the top) copied in with its top left at (x, y),
  // its alpha ignored; clipped.
  void paste_rgba(const std::vector<std::uint8_t>& rgba, int w, int h, int x, int y);
};

// 8-bit RGB PNG bytes. Throws std::runtime_error if libpng fails.
std::vector<std::uint8_t> encode_png(const Image& image);
// The PNG's width and height and its RGB pixels; throws std::runtime_error
// naming what is wrong for bytes that are not an 8-bit RGB or RGBA PNG.
Image decode_png(const std::vector<std::uint8_t>& bytes);

// The font the build names (CMake NORMPACK_FONT, Debian fonts-dejavu-core's
// DejaVuSans.ttf by default).
std::string default_font_path();

// A TrueType font at one pixel size.
class Font {
 public:
  // Throws std::runtime_error naming the file when FreeType cannot read it.
  Font(const std::string& path, int pixel_size);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;
  // Draws UTF-8 `text` with its baseline at y, starting at x; returns the
  // advance in pixels. Glyphs are blended into the image by their coverage.
  int draw(Image& image, int x, int y, const std::string& text, Rgb colour) const;
  int width(const std::string& text) const;  // the advance draw() would return
  int ascent() const;                        // pixels above the baseline
  int pixel_size() const { return size_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int size_;
};

}  // namespace normpack::render
