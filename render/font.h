/* font.h: a built-in 5x7 bitmap font (ASCII 32-126) drawn straight into an RGBA image, so the
 * caption needs no font library. Pure: no GL, no I/O. */
#ifndef HANDSIM_FONT_H
#define HANDSIM_FONT_H

#include <stdint.h>

#define FONT_GLYPH_W 5      /* px at scale 1 */
#define FONT_GLYPH_H 7
#define FONT_ADVANCE_X 6    /* glyph plus one column of spacing */
#define FONT_ADVANCE_Y 9    /* glyph plus two rows of spacing */

/* 1 when pixel (col 0..4, row 0..6 from the top) of character c is ink; 0 otherwise, and for any
 * character outside 32..126 (drawn as a blank). */
int font_pixel(char c, int col, int row);

/* Draw text into rgba (w x h px, top row first) with its top-left at (x, y) px, each font pixel a
 * scale x scale block of colour rgb. Lines wrap at '\n' and at the right edge (minus x); pixels
 * outside the image are clipped. Returns the y just below the last line drawn. */
int font_draw(uint8_t *rgba, int w, int h, int x, int y, int scale, const char *text,
              const uint8_t rgb[3]);

#endif
