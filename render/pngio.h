/* pngio.h: write an image as a PNG file, atomically. (Not named png.h: render/ is on the include
 * path, and a render/png.h would shadow libpng's <png.h>.) */
#ifndef HANDSIM_PNGIO_H
#define HANDSIM_PNGIO_H

#include <stddef.h>
#include <stdint.h>

/* Write rgba (w x h px, 4 bytes per pixel, top row first) to path as 8-bit RGB (alpha dropped:
 * keep_alpha 0) or RGBA (keep_alpha 1), zlib level zlevel (1 fastest .. 9 smallest). Writes
 * "path.tmp" and renames it to path, so a reader never sees a half-written file; on failure the
 * temporary file is removed. 0, or non-zero with a message. */
int png_write_rgba(const char *path, int w, int h, const uint8_t *rgba, int keep_alpha, int zlevel, char *err,
                   size_t errn);

#endif
