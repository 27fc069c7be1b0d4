/* render.h: the renderer's public API. A snapshot (render/snapshot.h, palm frame, SI) goes in, an
 * RGBA image or a PNG file comes out. The core calls only these functions; it never sees GL or libpng.
 *
 * One renderer object owns one OSMesa context, created once and reused for every frame (creating a
 * context costs far more than drawing a frame). A renderer is not thread-safe: one per thread.
 *
 * Views (camera presets; each fits the snapshot's view box, which depends on the model and the object
 * but not on the posture, so that a video never jumps; without a box, a fixed point of the palm frame):
 *   "side"   from +Z (the radial side), the index flexion plane X-Y: palm down (dorsum up on screen),
 *            fingertips to the LEFT of the image, the wrist to the right. The most useful view for posture.
 *   "palmar" from +Y, looking at the palm: +Z (up, against gravity) up, fingertips to the LEFT.
 *   "front"  from +X, looking along -X at the index tip: +Z up, palmar (+Y) to the RIGHT.
 * The caption (snapshot.caption) is drawn at the top left, wrapped at word boundaries to the image
 * width; a strip at the bottom holds the palm frame's axis triad, a legend (the arrows and their
 * scale), a scale bar in cm and the activation colour bar (overlay.h). Text is FreeType's.
 *
 * Every error returns a non-zero status and a message in err (if err is not NULL); nothing exits. */
#ifndef HANDSIM_RENDER_H
#define HANDSIM_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "snapshot.h"

#define RENDER_MAX_SIZE_PX 4096 /* largest width or height accepted */

/* The background colour, exactly (the anti-aliasing filter leaves flat areas untouched). */
#define RENDER_BACKGROUND_R 240
#define RENDER_BACKGROUND_G 242
#define RENDER_BACKGROUND_B 246

/* Zero-initialise and set width, height and view; every other zero field means "the default". */
struct render_opts {
    int width, height;    /* px of the output image */
    const char *view;     /* "side", "palmar" or "front"; NULL means "side" */
    double view_height_m; /* m, height of the world seen through the target; 0: 0.26 m */
    double arrow_m_per_N; /* m of arrow per N of contact force; 0: 0.004 m/N (0.4 cm per N: an 18 N
                                     pinch is a 7.4 cm arrow, about the index finger's length) */
    double arrow_max_m;   /* m, the longest arrow drawn (larger forces are capped, and the legend says
                                     so); 0: no cap, every arrow in proportion to its force */
    int png_level;        /* zlib level 1..9 for PNG files; 0: 2 (fast, ~1/3 larger than 9) */
    int pick;             /* 1: the bodies only, each flat in the colour of its part, no text
                                     (render_part_at reads it back): which body drew a pixel */
};

struct renderer;

/* An off-screen renderer with an initial image size (width x height px). The size may change from
 * frame to frame: the buffers are reallocated when it does. NULL on failure (message in err). */
struct renderer *renderer_create(int width_px, int height_px, char *err, size_t errn);
void renderer_destroy(struct renderer *r); /* accepts NULL */

/* Draw one frame into rgba_out (opts->width * opts->height * 4 bytes, top row first, alpha 255).
 * The same snapshot and options give byte-identical output. */
int renderer_draw(struct renderer *r, const struct snapshot *s, const struct render_opts *opts, uint8_t *rgba_out,
                  char *err, size_t errn);

/* Draw one frame and write it as an RGB PNG to path: written to "path.tmp" then renamed, so no
 * half-written PNG is ever left at path. */
int renderer_write_png(struct renderer *r, const struct snapshot *s, const struct render_opts *opts, const char *path,
                       char *err, size_t errn);

/* Where the world point (palm frame, m) lands in the image that renderer_draw makes with the same
 * snapshot and options: *px from the left edge, *py from the top edge, in pixels (the centre of
 * pixel (i, j) is at (i + 0.5, j + 0.5)). Returns 0, or non-zero when the point is behind the camera
 * or the options are invalid (then *px and *py are left alone). */
int render_project(const struct render_opts *opts, const struct snapshot *s, const double world[3], double *px,
                   double *py);

/* In an image drawn with opts.pick = 1: the enum snap_part whose body drew pixel (x, y), or -1 for
 * the background (or an edge pixel the anti-aliasing filter mixed). */
int render_part_at(const uint8_t *rgba, int w, int h, int x, int y);

#endif
