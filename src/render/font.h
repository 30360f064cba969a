/* The renderer's built-in bitmap font: 5 x 8 glyphs (7 rows above the baseline, 1 below) for ASCII and a few symbols.
 */
#ifndef DP_RENDER_FONT_H
#define DP_RENDER_FONT_H

#include <stdint.h>

#define DP_FONT_W 5       /* glyph columns, px at scale 1 */
#define DP_FONT_H 8       /* glyph rows, px at scale 1; row 6 sits on the baseline, row 7 is the descender */
#define DP_FONT_ADVANCE 6 /* px at scale 1 from one glyph to the next */

/* The glyph of a Unicode code point; unknown ones get '?'. */
int dp_font_glyph(uint32_t codepoint);
/* 1 when column col (0..4, left to right) of row row (0..7, top down) of the glyph is set. */
int dp_font_pixel(int glyph, int col, int row);

#endif
