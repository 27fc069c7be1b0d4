/* render.c: the public API of render.h, gluing the pure draw list (drawlist.c), the GL backend
 * (gl.c), the overlay (overlay.c: caption, legend, bars, triad, with FreeType text: text.c) and the
 * PNG writer (png.c). It includes none of their libraries' headers. The overlay is drawn after the
 * anti-aliasing filter, in output pixels, so text is anti-aliased once, by FreeType. */
#include "render.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drawlist.h"
#include "gl.h"
#include "overlay.h"
#include "pngio.h"

#define PNG_LEVEL_DEFAULT 2

static const uint8_t BACKGROUND[3] = {RENDER_BACKGROUND_R, RENDER_BACKGROUND_G, RENDER_BACKGROUND_B};

struct renderer {
    struct gl_ctx *gl;
    struct text_face *text;
    struct drawlist dl; /* scratch, kept here: a draw list is ~60 kB, too big for a thread stack */
    uint8_t *frame;     /* scratch for renderer_write_png: frame_w x frame_h RGBA */
    int frame_w, frame_h;
};

static int fail(char *err, size_t errn, const char *msg)
{
    if (err && errn) snprintf(err, errn, "render: %s", msg);
    return 1;
}

static int check_size(int w, int h, char *err, size_t errn)
{
    if (w <= 0 || h <= 0 || w > RENDER_MAX_SIZE_PX || h > RENDER_MAX_SIZE_PX) {
        if (err && errn) snprintf(err, errn, "render: image size %dx%d outside 1..%d px", w, h, RENDER_MAX_SIZE_PX);
        return 1;
    }
    return 0;
}

struct renderer *renderer_create(int width_px, int height_px, char *err, size_t errn)
{
    if (check_size(width_px, height_px, err, errn)) return NULL;
    struct renderer *r = calloc(1, sizeof *r);
    if (!r) {
        fail(err, errn, "out of memory");
        return NULL;
    }
    r->gl = gl_create(err, errn);
    r->text = r->gl ? text_open(err, errn) : NULL;
    r->frame = malloc((size_t)width_px * (size_t)height_px * 4);
    if (!r->gl || !r->text || !r->frame) {
        if (r->gl && r->text) fail(err, errn, "out of memory");
        renderer_destroy(r);
        return NULL;
    }
    r->frame_w = width_px;
    r->frame_h = height_px;
    return r;
}

void renderer_destroy(struct renderer *r)
{
    if (!r) return;
    gl_destroy(r->gl);
    text_close(r->text);
    free(r->frame);
    free(r);
}

int renderer_draw(struct renderer *r, const struct snapshot *s, const struct render_opts *opts, uint8_t *rgba_out,
                  char *err, size_t errn)
{
    if (!r || !s || !opts || !rgba_out) return fail(err, errn, "NULL renderer, snapshot, options or output buffer");
    if (check_size(opts->width, opts->height, err, errn) || drawlist_build(s, opts, &r->dl, err, errn) ||
        gl_draw(r->gl, &r->dl, opts->width, opts->height, BACKGROUND, opts->pick, rgba_out, err, errn))
        return 1;
    /* a caption that cannot fit even at 7 px (an image a few dozen px wide) is left out, not clipped */
    if (!opts->pick) overlay_draw(r->text, rgba_out, opts->width, opts->height, s, opts, &r->dl.camera);
    return 0;
}

int renderer_write_png(struct renderer *r, const struct snapshot *s, const struct render_opts *opts, const char *path,
                       char *err, size_t errn)
{
    if (!r || !opts || !path) return fail(err, errn, "NULL renderer, options or path");
    if (check_size(opts->width, opts->height, err, errn)) return 1;
    int level = opts->png_level == 0 ? PNG_LEVEL_DEFAULT : opts->png_level;
    if (level < 1 || level > 9) return fail(err, errn, "png_level must be 1..9 (or 0 for the default)");
    if (opts->width != r->frame_w || opts->height != r->frame_h) {
        uint8_t *nf = realloc(r->frame, (size_t)opts->width * (size_t)opts->height * 4);
        if (!nf) return fail(err, errn, "out of memory");
        r->frame = nf;
        r->frame_w = opts->width;
        r->frame_h = opts->height;
    }
    if (renderer_draw(r, s, opts, r->frame, err, errn)) return 1;
    return png_write_rgba(path, opts->width, opts->height, r->frame, 0, level, err, errn);
}

int render_project(const struct render_opts *opts, const struct snapshot *s, const double world[3], double *px,
                   double *py)
{
    struct dl_camera cam;
    if (!opts || !world || !px || !py || check_size(opts->width, opts->height, NULL, 0) ||
        dl_camera_fit(opts, s, &cam, NULL, 0))
        return 1;
    return dl_project(&cam, opts->width, opts->height, world, px, py);
}

int render_part_at(const uint8_t *rgba, int w, int h, int x, int y)
{
    if (!rgba || x < 0 || y < 0 || x >= w || y >= h) return -1;
    return gl_pick_part(rgba + 4 * ((size_t)y * (size_t)w + (size_t)x));
}
