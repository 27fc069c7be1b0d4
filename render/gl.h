/* gl.h: the OSMesa backend. Draws a draw list (drawlist.h) into an RGBA buffer, off screen, with
 * 2x2 supersampling for anti-aliasing. The only interface to GL; nothing else in handsim sees it. */
#ifndef HANDSIM_GL_H
#define HANDSIM_GL_H

#include <stddef.h>
#include <stdint.h>

#include "drawlist.h"

struct gl_ctx;

/* One OSMesa context (created here, once) and its supersampled colour buffer. NULL on failure. */
struct gl_ctx *gl_create(char *err, size_t errn);
void gl_destroy(struct gl_ctx *g); /* accepts NULL */

/* Render dl at 2w x 2h, box-filter each 2x2 block to one pixel (exact integer rounding, so the
 * result is deterministic and flat areas keep their colour exactly) and write w x h px into rgba_out,
 * top row first. bg is the background colour. pick 1: the solids only, each unlit in gl_pick_rgb of
 * its part. 0, or non-zero with a message. */
int gl_draw(struct gl_ctx *g, const struct drawlist *dl, int w, int h, const uint8_t bg[3], int pick, uint8_t *rgba_out,
            char *err, size_t errn);

/* The flat colour of a part in pick mode, and back (-1: no part's colour, e.g. the background or a
 * pixel on an edge where the filter mixed two parts). */
void gl_pick_rgb(int part, uint8_t rgb[3]);
int gl_pick_part(const uint8_t rgb[3]);

#endif
