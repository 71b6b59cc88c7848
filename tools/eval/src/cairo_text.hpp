#pragma once
// The one font of the figures (layout measures with it, the renderer draws with it), internal to
// slict_eval_lib. Metrics are unhinted, so a text measures the same on the PNG, SVG and PDF surfaces.
#include <cairo.h>

#include <string>

namespace slict::eval::detail {

inline void select_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_font_options_t* options = cairo_font_options_create();
  cairo_font_options_set_hint_metrics(options, CAIRO_HINT_METRICS_OFF);
  cairo_font_options_set_hint_style(options, CAIRO_HINT_STYLE_NONE);
  cairo_set_font_options(cr, options);
  cairo_font_options_destroy(options);
}

struct TextMetrics {
  double width = 0;    // advance
  double ascent = 0;   // of the font, above the baseline
  double descent = 0;  // of the font, below the baseline
};

inline TextMetrics measure(cairo_t* cr, const std::string& text, double size, bool bold) {
  select_font(cr, size, bold);
  cairo_text_extents_t te;
  cairo_text_extents(cr, text.c_str(), &te);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  return {te.x_advance, fe.ascent, fe.descent};
}

}  // namespace slict::eval::detail
