/* render.c: the public API of render.h, gluing the pure draw list (drawlist.c), the GL backend
 * (gl.c), the caption font (font.c) and the PNG writer (png.c). It includes none of their
 * libraries' headers. The caption is drawn after the anti-aliasing filter, at whole-pixel scale,
 * so its strokes stay crisp: scale 2 (12 px per character) from 360 px image height, else 1. */
#include "render.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drawlist.h"
#include "font.h"
#include "gl.h"
#include "pngio.h"

#define PNG_LEVEL_DEFAULT 2

static const uint8_t BACKGROUND[3] = {RENDER_BACKGROUND_R, RENDER_BACKGROUND_G, RENDER_BACKGROUND_B};
static const uint8_t CAPTION_RGB[3] = {25, 28, 38};

struct renderer {
    struct gl_ctx *gl;
    struct drawlist dl;   /* scratch, kept here: a draw list is ~60 kB, too big for a thread stack */
    uint8_t *frame;       /* scratch for renderer_write_png: frame_w x frame_h RGBA */
    int frame_w, frame_h;
};

static int fail(char *err, size_t errn, const char *msg)
{
    if (err && errn)
        snprintf(err, errn, "render: %s", msg);
    return 1;
}

static int check_size(int w, int h, char *err, size_t errn)
{
    if (w <= 0 || h <= 0 || w > RENDER_MAX_SIZE_PX || h > RENDER_MAX_SIZE_PX) {
        if (err && errn)
            snprintf(err, errn, "render: image size %dx%d outside 1..%d px", w, h, RENDER_MAX_SIZE_PX);
        return 1;
    }
    return 0;
}

struct renderer *renderer_create(int width_px, int height_px, char *err, size_t errn)
{
    if (check_size(width_px, height_px, err, errn))
        return NULL;
    struct renderer *r = calloc(1, sizeof *r);
    if (!r) {
        fail(err, errn, "out of memory");
        return NULL;
    }
    r->gl = gl_create(err, errn);
    r->frame = malloc((size_t)width_px * (size_t)height_px * 4);
    if (!r->gl || !r->frame) {
        if (r->gl)
            fail(err, errn, "out of memory");
        renderer_destroy(r);
        return NULL;
    }
    r->frame_w = width_px;
    r->frame_h = height_px;
    return r;
}

void renderer_destroy(struct renderer *r)
{
    if (!r)
        return;
    gl_destroy(r->gl);
    free(r->frame);
    free(r);
}

int renderer_draw(struct renderer *r, const struct snapshot *s, const struct render_opts *opts,
                  uint8_t *rgba_out, char *err, size_t errn)
{
    if (!r || !s || !opts || !rgba_out)
        return fail(err, errn, "NULL renderer, snapshot, options or output buffer");
    if (check_size(opts->width, opts->height, err, errn) ||
        drawlist_build(s, opts, &r->dl, err, errn) ||
        gl_draw(r->gl, &r->dl, opts->width, opts->height, BACKGROUND, rgba_out, err, errn))
        return 1;
    char caption[sizeof s->caption + 1];
    memcpy(caption, s->caption, sizeof s->caption);
    caption[sizeof s->caption] = '\0';   /* the core may fill all 256 bytes */
    int scale = opts->height >= 360 ? 2 : 1;
    font_draw(rgba_out, opts->width, opts->height, 4 * scale, 4 * scale, scale, caption, CAPTION_RGB);
    return 0;
}

int renderer_write_png(struct renderer *r, const struct snapshot *s, const struct render_opts *opts,
                       const char *path, char *err, size_t errn)
{
    if (!r || !opts || !path)
        return fail(err, errn, "NULL renderer, options or path");
    if (check_size(opts->width, opts->height, err, errn))
        return 1;
    int level = opts->png_level == 0 ? PNG_LEVEL_DEFAULT : opts->png_level;
    if (level < 1 || level > 9)
        return fail(err, errn, "png_level must be 1..9 (or 0 for the default)");
    if (opts->width != r->frame_w || opts->height != r->frame_h) {
        uint8_t *nf = realloc(r->frame, (size_t)opts->width * (size_t)opts->height * 4);
        if (!nf)
            return fail(err, errn, "out of memory");
        r->frame = nf;
        r->frame_w = opts->width;
        r->frame_h = opts->height;
    }
    if (renderer_draw(r, s, opts, r->frame, err, errn))
        return 1;
    return png_write_rgba(path, opts->width, opts->height, r->frame, 0, level, err, errn);
}

int render_project(const struct render_opts *opts, const struct snapshot *s, const double world[3],
                   double *px, double *py)
{
    struct dl_camera cam;
    if (!opts || !world || !px || !py || check_size(opts->width, opts->height, NULL, 0) ||
        dl_camera_fit(opts, s, &cam, NULL, 0))
        return 1;
    return dl_project(&cam, opts->width, opts->height, world, px, py);
}
