/* text.h: anti-aliased text drawn by FreeType into an RGBA image (captions, legend, labels), with
 * line breaking at word boundaries only. The font is a TrueType file (fonts-dejavu-core's DejaVu Sans
 * by default, or $HANDSIM_FONT); nothing here touches GL.
 *
 * Breaking: a line may break only at a space, and never at a space that joins a number to what
 * qualifies it: "15.16 N", "t = 1.467 s", "MCP 40 deg" stay whole (a space after a token ending in a
 * digit and before a letter, %, or a degree sign; a space between a word and a number; a space next
 * to "=" or "/"). '\n' forces a break. */
#ifndef HANDSIM_TEXT_H
#define HANDSIM_TEXT_H

#include <stddef.h>
#include <stdint.h>

#define TEXT_MAX_LINES 8

struct text_face;

/* Open the font ($HANDSIM_FONT, else the first of the known Debian paths that exists). NULL and a
 * message naming the package to install when there is none. */
struct text_face *text_open(char *err, size_t errn);
void text_close(struct text_face *f); /* accepts NULL */

/* Heights in px of a line of text at size_px (the pixel size of the em): ascent above the baseline,
 * and the advance from one baseline to the next. */
int text_ascent_px(struct text_face *f, int size_px);
int text_line_px(struct text_face *f, int size_px);

/* Width in px of bytes s[0 .. len) (UTF-8) on one line: the pen advance, which bounds the ink. */
int text_width_px(struct text_face *f, const char *s, size_t len, int size_px);

struct text_line {
    size_t start, len; /* bytes of the text, trailing spaces dropped */
    int width_px;
};

/* Break text into lines no wider than max_width_px at size_px. Returns the number of lines (at most
 * max_lines; later text is dropped), or -1 when some unbreakable piece is wider than max_width_px
 * (the caller takes a smaller size: text_fit). */
int text_layout(struct text_face *f, const char *text, int size_px, int max_width_px, struct text_line *lines,
                int max_lines);

/* The largest size <= size_px (and >= min_px) at which text_layout succeeds within max_lines lines;
 * its lines in lines[], their count in *nlines. Returns the size, or 0 when even min_px does not fit. */
int text_fit(struct text_face *f, const char *text, int size_px, int min_px, int max_width_px, struct text_line *lines,
             int max_lines, int *nlines);

/* Draw bytes s[0 .. len) with the left end of the baseline at (x, baseline_y), colour rgb blended by
 * the glyphs' coverage; pixels outside the w x h image are clipped. */
void text_draw(struct text_face *f, uint8_t *rgba, int w, int h, int x, int baseline_y, int size_px, const char *s,
               size_t len, const uint8_t rgb[3]);

#endif
