/* png.c: the only libpng user (pngio.h). libpng reports errors by longjmp; the handler copies the
 * message into our buffer first, so the caller gets a status and a message like everywhere else.
 *
 * Speed: frames are written at video rate, so the defaults favour speed over size: zlib level 2 and
 * the SUB filter only (a flat light background compresses to almost nothing with it; trying all five
 * filters per row costs several times more for a few per cent). */
#include "pngio.h"

#include <png.h>
#include <setjmp.h>
#include <stdio.h>

struct png_status {
    char msg[200];
};

static void on_error(png_structp png, png_const_charp msg)
{
    struct png_status *st = png_get_error_ptr(png);
    snprintf(st->msg, sizeof st->msg, "%s", msg);
    png_longjmp(png, 1);
}

static void on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg; /* warnings do not change the file we write */
}

/* Everything libpng touches after setjmp lives here, behind a pointer, so nothing needs volatile. */
struct png_job {
    FILE *fp;
    png_structp png;
    png_infop info;
};

static int encode(struct png_job *job, struct png_status *st, int w, int h, const uint8_t *rgba, int keep_alpha,
                  int zlevel)
{
    job->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, st, on_error, on_warning);
    if (!job->png) {
        snprintf(st->msg, sizeof st->msg, "out of memory");
        return 1;
    }
    job->info = png_create_info_struct(job->png);
    if (!job->info) {
        snprintf(st->msg, sizeof st->msg, "out of memory");
        return 1;
    }
    if (setjmp(png_jmpbuf(job->png))) return 1;
    png_init_io(job->png, job->fp);
    png_set_compression_level(job->png, zlevel);
    png_set_filter(job->png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_IHDR(job->png, job->info, (png_uint_32)w, (png_uint_32)h, 8,
                 keep_alpha ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE,
                 PNG_FILTER_TYPE_BASE);
    png_write_info(job->png, job->info);
    if (!keep_alpha) png_set_filler(job->png, 0, PNG_FILLER_AFTER); /* input has a 4th byte: strip it */
    for (int y = 0; y < h; y++) png_write_row(job->png, rgba + (size_t)y * (size_t)w * 4);
    png_write_end(job->png, NULL);
    return 0;
}

int png_write_rgba(const char *path, int w, int h, const uint8_t *rgba, int keep_alpha, int zlevel, char *err,
                   size_t errn)
{
    char tmp[4096];
    struct png_status st = {{0}};
    struct png_job job = {NULL, NULL, NULL};
    if (!path || !rgba || w <= 0 || h <= 0 || zlevel < 0 || zlevel > 9) {
        if (err && errn) snprintf(err, errn, "png: bad arguments (path, image, size %dx%d or level %d)", w, h, zlevel);
        return 1;
    }
    if ((size_t)snprintf(tmp, sizeof tmp, "%s.tmp", path) >= sizeof tmp) {
        if (err && errn) snprintf(err, errn, "png: path too long: %s", path);
        return 1;
    }
    job.fp = fopen(tmp, "wb");
    if (!job.fp) {
        if (err && errn) snprintf(err, errn, "png: cannot create %s", tmp);
        return 1;
    }
    int rc = encode(&job, &st, w, h, rgba, keep_alpha, zlevel);
    png_destroy_write_struct(job.png ? &job.png : NULL, job.info ? &job.info : NULL);
    if (fclose(job.fp) != 0 && rc == 0) {
        rc = 1;
        snprintf(st.msg, sizeof st.msg, "write failed (disk full?)");
    }
    if (rc == 0 && rename(tmp, path) != 0) {
        rc = 1;
        snprintf(st.msg, sizeof st.msg, "cannot rename to %s", path);
    }
    if (rc) {
        remove(tmp);
        if (err && errn) snprintf(err, errn, "png: %s: %s", tmp, st.msg);
    }
    return rc;
}
