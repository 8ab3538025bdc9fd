// An RGB raster with rectangles, lines, markers and text (FreeType), written as PNG (libpng): all that
// `odeatlas render` draws with.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace odeatlas {

struct Rgb {
  std::uint8_t r = 255, g = 255, b = 255;
};

class Image {
 public:
  Image(int width, int height, Rgb background = {});
  ~Image();
  Image(const Image&) = delete;
  Image& operator=(const Image&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  void fill(int x, int y, int w, int h, Rgb c);
  void frame(int x, int y, int w, int h, Rgb c);
  /// An anti-aliased line of `width` pixels between two points (fractional pixels).
  void line(double x0, double y0, double x1, double y1, Rgb c, double width = 1.5);
  /// Markers centred at (x, y) of half size r: a filled disc or the outline of a square.
  void disc(double x, double y, double r, Rgb c);
  void square(double x, double y, double r, Rgb c, double width = 1.5);
  /// Draws `text` with its baseline at y, starting at x (anchor: 0 left, 1 centre, 2 right);
  /// `vertical` turns it by 90 degrees (reading upwards). Returns false when no font was found.
  bool text(int x, int y, const std::string& text, int pixels, int anchor = 0, bool vertical = false, Rgb c = {0, 0, 0});
  /// Writes the PNG; std::runtime_error naming the path on failure.
  void write_png(const std::string& path) const;

 private:
  struct Font;
  int width_, height_;
  std::vector<std::uint8_t> rgb_;
  std::unique_ptr<Font> font_;
  void blend(int x, int y, Rgb c, double alpha);
};

}  // namespace odeatlas
