#pragma once
// The evaluation plot: top view (x-y) of the aligned estimate over the reference, and the ATE
// translation error over time; written as SVG or PNG (own rasteriser, zlib for the PNG stream).
#include <cstdint>
#include <string>
#include <vector>

#include "slict/eval/evaluation.hpp"
#include "slict/eval/figure.hpp"
#include "slict/interfaces/status.hpp"

namespace slict::eval {

Figure make_figure(const Evaluation& ev);

std::string render_svg(const Figure& figure);

/// 8-bit RGB, row-major, top row first.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // 3 * width * height
};
Image render_raster(const Figure& figure);
/// PNG (colour type 2, bit depth 8, filter 0 on every row, one zlib IDAT chunk).
Result<std::string> encode_png(const Image& image);

/// Writes `figure` to `path`: ".svg" or ".png" by extension (case-insensitive); other extensions are an error.
Status write_plot(const std::string& path, const Figure& figure);

}  // namespace slict::eval
