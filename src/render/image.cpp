#include "render/image.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H
#include <png.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace normpack::render {

Image::Image(int w, int h, Rgb colour) : width(w), height(h), rgb(3 * static_cast<std::size_t>(w) * h) {
  fill(0, 0, w, h, colour);
}

void Image::fill(int x, int y, int w, int h, Rgb colour) {
  for (int j = std::max(y, 0); j < std::min(y + h, height); ++j)
    for (int i = std::max(x, 0); i < std::min(x + w, width); ++i) std::memcpy(at(i, j), colour.data(), 3);
}

void Image::paste_rgba(const std::vector<std::uint8_t>& rgba, int w, int h, int x, int y) {
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      if (x + i >= 0 && x + i < width && y + j >= 0 && y + j < height)
        std::memcpy(at(x + i, y + j), &rgba[4 * (static_cast<std::size_t>(j) * w + i)], 3);
}

std::vector<std::uint8_t> encode_png(const Image& image) {
  std::vector<std::uint8_t> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng failed encoding the image");
  }
  png_set_write_fn(
      png, &out,
      [](png_structp p, png_bytep bytes, png_size_t n) {
        auto* o = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(p));
        o->insert(o->end(), bytes, bytes + n);
      },
      nullptr);
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y) png_write_row(png, image.at(0, y));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

Image decode_png(const std::vector<std::uint8_t>& bytes) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size()))
    throw std::runtime_error(std::string("not a PNG: ") + img.message);
  img.format = PNG_FORMAT_RGB;
  Image out(static_cast<int>(img.width), static_cast<int>(img.height));
  if (!png_image_finish_read(&img, nullptr, out.rgb.data(), 0, nullptr))
    throw std::runtime_error(std::string("PNG unreadable: ") + img.message);
  return out;
}

std::string default_font_path() { return NORMPACK_FONT; }

struct Font::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
};

Font::Font(const std::string& path, int pixel_size) : impl_(std::make_unique<Impl>()), size_(pixel_size) {
  if (FT_Init_FreeType(&impl_->library)) throw std::runtime_error("FreeType did not start");
  if (FT_New_Face(impl_->library, path.c_str(), 0, &impl_->face)) {
    FT_Done_FreeType(impl_->library);
    throw std::runtime_error("cannot read the font " + path +
                             " (a TrueType file: Debian fonts-dejavu-core, or name one with --font)");
  }
  FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(pixel_size));
}

Font::~Font() {
  FT_Done_Face(impl_->face);
  FT_Done_FreeType(impl_->library);
}

namespace {

// The next code point of UTF-8 text; a malformed byte stands for itself.
char32_t next_code_point(const std::string& s, std::size_t& i) {
  const auto b = static_cast<unsigned char>(s[i++]);
  int more = b >= 0xF0 ? 3 : b >= 0xE0 ? 2 : b >= 0xC0 ? 1 : 0;
  char32_t c = more == 3 ? b & 0x07 : more == 2 ? b & 0x0F : more == 1 ? b & 0x1F : b;
  for (; more > 0 && i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80; --more)
    c = (c << 6) | (static_cast<unsigned char>(s[i++]) & 0x3F);
  return c;
}

}  // namespace

int Font::draw(Image& image, int x, int y, const std::string& text, Rgb colour) const {
  const int start = x;
  for (std::size_t i = 0; i < text.size();) {
    const char32_t c = next_code_point(text, i);
    if (FT_Load_Char(impl_->face, c, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot g = impl_->face->glyph;
    for (unsigned row = 0; row < g->bitmap.rows; ++row)
      for (unsigned col = 0; col < g->bitmap.width; ++col) {
        const int px = x + g->bitmap_left + static_cast<int>(col), py = y - g->bitmap_top + static_cast<int>(row);
        if (px < 0 || py < 0 || px >= image.width || py >= image.height) continue;
        const int a = g->bitmap.buffer[row * g->bitmap.pitch + col];
        std::uint8_t* p = image.at(px, py);
        for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>((p[k] * (255 - a) + colour[k] * a + 127) / 255);
      }
    x += static_cast<int>(g->advance.x >> 6);
  }
  return x - start;
}

int Font::width(const std::string& text) const {
  int w = 0;
  for (std::size_t i = 0; i < text.size();) {
    const char32_t c = next_code_point(text, i);
    if (!FT_Load_Char(impl_->face, c, FT_LOAD_DEFAULT)) w += static_cast<int>(impl_->face->glyph->advance.x >> 6);
  }
  return w;
}

int Font::ascent() const { return static_cast<int>(impl_->face->size->metrics.ascender >> 6); }

}  // namespace normpack::render
