#pragma once
// A 5x7 bitmap font for the PNG plots: digits, upper-case letters (lower case is drawn as upper case)
// and the punctuation tick labels and titles use. Each glyph is 7 rows, bit 4 = leftmost column.
#include <array>
#include <cstdint>

namespace slict::eval::font {

constexpr int kWidth = 5;
constexpr int kHeight = 7;
using Glyph = std::array<uint8_t, kHeight>;

/// The glyph of `c`; a hollow box for characters the font does not have.
const Glyph& glyph(char c);

}  // namespace slict::eval::font
