// An RGB raster with rectangles and text, written as PNG.
#include "src/render/image.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H
#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "src/util/errors.hpp"

namespace odeatlas {

/// The FreeType library and a sans-serif face (ODEATLAS_FONT, else Debian's DejaVu Sans).
struct Image::Font {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  Font() {
    if (FT_Init_FreeType(&library)) return;
    const char* env = std::getenv("ODEATLAS_FONT");
    for (const char* path : {env, "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                             "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf"})
      if (path && FT_New_Face(library, path, 0, &face) == 0) return;
    face = nullptr;
  }
  ~Font() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
};

Image::Image(int width, int height, Rgb background)
    : width_(width), height_(height), rgb_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3),
      font_(std::make_unique<Font>()) {
  fill(0, 0, width, height, background);
}

Image::~Image() = default;

void Image::fill(int x, int y, int w, int h, Rgb c) {
  for (int j = std::max(0, y); j < std::min(height_, y + h); ++j)
    for (int i = std::max(0, x); i < std::min(width_, x + w); ++i) {
      std::uint8_t* p = &rgb_[(static_cast<std::size_t>(j) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(i)) * 3];
      p[0] = c.r;
      p[1] = c.g;
      p[2] = c.b;
    }
}

void Image::frame(int x, int y, int w, int h, Rgb c) {
  fill(x, y, w, 1, c);
  fill(x, y + h - 1, w, 1, c);
  fill(x, y, 1, h, c);
  fill(x + w - 1, y, 1, h, c);
}

void Image::line(double x0, double y0, double x1, double y1, Rgb c, double width) {
  // Coverage of each pixel near the segment from its distance to it (a capsule of the width).
  const double h = 0.5 * width;
  const int i0 = static_cast<int>(std::floor(std::min(x0, x1) - h - 1)), i1 = static_cast<int>(std::ceil(std::max(x0, x1) + h + 1));
  const int j0 = static_cast<int>(std::floor(std::min(y0, y1) - h - 1)), j1 = static_cast<int>(std::ceil(std::max(y0, y1) + h + 1));
  const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
  for (int j = std::max(0, j0); j <= std::min(height_ - 1, j1); ++j)
    for (int i = std::max(0, i0); i <= std::min(width_ - 1, i1); ++i) {
      const double px = i + 0.5 - x0, py = j + 0.5 - y0;
      const double t = len2 > 0 ? std::clamp((px * dx + py * dy) / len2, 0.0, 1.0) : 0.0;
      const double d = std::hypot(px - t * dx, py - t * dy);
      const double a = std::clamp(h + 0.5 - d, 0.0, 1.0);
      if (a > 0) blend(i, j, c, a);
    }
}

void Image::disc(double x, double y, double r, Rgb c) {
  for (int j = static_cast<int>(std::floor(y - r - 1)); j <= static_cast<int>(std::ceil(y + r + 1)); ++j)
    for (int i = static_cast<int>(std::floor(x - r - 1)); i <= static_cast<int>(std::ceil(x + r + 1)); ++i) {
      const double a = std::clamp(r + 0.5 - std::hypot(i + 0.5 - x, j + 0.5 - y), 0.0, 1.0);
      if (a > 0) blend(i, j, c, a);
    }
}

void Image::square(double x, double y, double r, Rgb c, double width) {
  line(x - r, y - r, x + r, y - r, c, width);
  line(x + r, y - r, x + r, y + r, c, width);
  line(x + r, y + r, x - r, y + r, c, width);
  line(x - r, y + r, x - r, y - r, c, width);
}

void Image::blend(int x, int y, Rgb c, double a) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  std::uint8_t* p = &rgb_[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)) * 3];
  p[0] = static_cast<std::uint8_t>(p[0] + (c.r - p[0]) * a);
  p[1] = static_cast<std::uint8_t>(p[1] + (c.g - p[1]) * a);
  p[2] = static_cast<std::uint8_t>(p[2] + (c.b - p[2]) * a);
}

bool Image::text(int x, int y, const std::string& s, int pixels, int anchor, bool vertical, Rgb c) {
  if (!font_->face) return false;
  FT_Face face = font_->face;
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixels));
  long advance = 0;  // total width, for the anchor
  for (unsigned char ch : s)
    if (!FT_Load_Char(face, ch, FT_LOAD_DEFAULT)) advance += face->glyph->advance.x >> 6;
  long pen = -advance * anchor / 2;
  for (unsigned char ch : s) {
    if (FT_Load_Char(face, ch, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot g = face->glyph;
    for (unsigned row = 0; row < g->bitmap.rows; ++row)
      for (unsigned col = 0; col < g->bitmap.width; ++col) {
        const double a = g->bitmap.buffer[row * static_cast<unsigned>(g->bitmap.pitch) + col] / 255.0;
        if (a <= 0) continue;
        const long u = pen + g->bitmap_left + static_cast<long>(col);  // along the text
        const long v = static_cast<long>(row) - g->bitmap_top;          // below the baseline
        if (vertical) blend(x + static_cast<int>(v), y - static_cast<int>(u), c, a);
        else blend(x + static_cast<int>(u), y + static_cast<int>(v), c, a);
      }
    pen += g->advance.x >> 6;
  }
  return true;
}

void Image::write_png(const std::string& path) const {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw InputError("cannot write " + path + ": " + std::strerror(errno));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw std::runtime_error("libpng failed writing " + path);
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width_), static_cast<png_uint_32>(height_), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height_; ++y)
    png_write_row(png, const_cast<png_bytep>(&rgb_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) * 3]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
}

}  // namespace odeatlas
