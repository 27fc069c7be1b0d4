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
void gl_destroy(struct gl_ctx *g);   /* accepts NULL */

/* Render dl at 2w x 2h, box-filter each 2x2 block to one pixel (exact integer rounding, so the
 * result is deterministic and flat areas keep their colour exactly) and write w x h px into rgba_out,
 * top row first. bg is the background colour. 0, or non-zero with a message. */
int gl_draw(struct gl_ctx *g, const struct drawlist *dl, int w, int h, const uint8_t bg[3],
            uint8_t *rgba_out, char *err, size_t errn);

#endif
