/* overlay.c: the caption, the digits' names and the bottom strip (overlay.h).
 *
 * Sizes: the caption's font is 3.4 % of the image height (16 px at 480 rows, 41 px at 1200), no
 * larger than 2.8 % of the width (a tall narrow image wraps instead of overflowing), never below 9 px;
 * the small font (legend, labels) is 0.8 of it, at least 8 px. Line advance: 1.17 em (DejaVu Sans'
 * height metric is 1.164 em), which is what the camera fit reserves before the font is opened.
 *
 * The strip, left to right: the axis triad of the palm frame (each axis drawn along its direction on
 * the screen; one that points at the viewer drawn as a dot in a circle, away as a cross), the legend
 * (an arrow as long as a round force, with the words saying that force and the scale: arrows are to scale,
 * not capped; the target ghost when there is one; the frame's axes), and on the right the scale bar at the depth of the view's centre (the perspective is mild: drawlist.c) over
 * the activation colour bar (the muscle lines' colour map, dl_activation_rgb). */
#include "overlay.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define CAPTION_MAX_LINES 3
#define CAPTION_MIN_PX 7
#define STRIP_MIN_H 200

static const uint8_t INK[3] = {25, 28, 38};
static const uint8_t PANEL[3] = {255, 255, 255};
static const uint8_t AXIS_RGB[3][3] = {{200, 40, 40}, {30, 140, 50}, {40, 70, 200}}; /* X red, Y green, Z blue */

static int line_px(int size_px) { return (int)ceil(1.17 * size_px); }

void overlay_sizes(int w, int h, int caption_lines, struct overlay_sizes *o)
{
    int c = (int)lround(0.034 * h), cw = (int)lround(0.028 * w);
    if (cw < c) c = cw;
    if (c < 9) c = 9;
    o->caption_px = c;
    o->small_px = (int)lround(0.8 * c) < 8 ? 8 : (int)lround(0.8 * c);
    o->pad_px = c / 3 < 3 ? 3 : c / 3;
    o->top_px = 2 * o->pad_px + caption_lines * line_px(c);
    /* below STRIP_MIN_H rows (thumbnails) the strip would take a third of the image: none */
    o->bottom_px = h < STRIP_MIN_H ? 0 : 3 * line_px(o->small_px) + 2 * o->pad_px;
}

int overlay_caption_layout(struct text_face *f, const char *caption, int w, int h, struct text_line lines[],
                           int *nlines)
{
    struct overlay_sizes z;
    overlay_sizes(w, h, 2, &z);
    return text_fit(f, caption, z.caption_px, CAPTION_MIN_PX, w - 2 * z.pad_px, lines, CAPTION_MAX_LINES, nlines);
}

int overlay_scale_cm(double px_per_cm, double max_px)
{
    static const int L[] = {10, 5, 2, 1};
    for (int i = 0; i < 4; i++)
        if (px_per_cm * L[i] <= max_px) return L[i];
    return 1;
}

/* ---- pixels ---------------------------------------------------------------------------------- */

static void blend(uint8_t *rgba, int w, int h, int x, int y, const uint8_t rgb[3], double a)
{
    if (x < 0 || y < 0 || x >= w || y >= h || !(a > 0)) return;
    if (a > 1) a = 1;
    uint8_t *p = rgba + 4 * ((size_t)y * (size_t)w + (size_t)x);
    for (int k = 0; k < 3; k++) p[k] = (uint8_t)lround(rgb[k] * a + p[k] * (1 - a));
}

/* A rectangle at opacity a, clipped; integer blending (the panel spans the image's width). */
static void fill(uint8_t *rgba, int w, int h, int x0, int y0, int x1, int y1, const uint8_t rgb[3], double a)
{
    unsigned k = (unsigned)lround(256 * (a < 0 ? 0 : a > 1 ? 1 : a));
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > w) x1 = w;
    if (y1 > h) y1 = h;
    for (int y = y0; y < y1; y++) {
        uint8_t *p = rgba + 4 * ((size_t)y * (size_t)w + (size_t)x0);
        for (int x = x0; x < x1; x++, p += 4)
            for (int c = 0; c < 3; c++) p[c] = (uint8_t)((rgb[c] * k + p[c] * (256 - k) + 128) >> 8);
    }
}

/* An anti-aliased segment of the given width: coverage from the distance to the segment. */
static void seg(uint8_t *rgba, int w, int h, double ax, double ay, double bx, double by, double width,
                const uint8_t rgb[3])
{
    double r = 0.5 * width;
    int x0 = (int)floor(fmin(ax, bx) - r - 1), x1 = (int)ceil(fmax(ax, bx) + r + 1);
    int y0 = (int)floor(fmin(ay, by) - r - 1), y1 = (int)ceil(fmax(ay, by) + r + 1);
    double dx = bx - ax, dy = by - ay, L2 = dx * dx + dy * dy;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            double px = x + 0.5 - ax, py = y + 0.5 - ay;
            double t = L2 > 0 ? (px * dx + py * dy) / L2 : 0;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            double ex = px - t * dx, ey = py - t * dy;
            blend(rgba, w, h, x, y, rgb, r + 0.5 - sqrt(ex * ex + ey * ey));
        }
}

static void ring(uint8_t *rgba, int w, int h, double cx, double cy, double radius, double width, const uint8_t rgb[3])
{
    int R = (int)ceil(radius + width + 1);
    for (int y = (int)cy - R; y <= (int)cy + R; y++)
        for (int x = (int)cx - R; x <= (int)cx + R; x++) {
            double d = hypot(x + 0.5 - cx, y + 0.5 - cy);
            blend(rgba, w, h, x, y, rgb, 0.5 * width + 0.5 - fabs(d - radius));
        }
}

static void label(struct text_face *f, uint8_t *rgba, int w, int h, int x, int baseline, int px, const char *s)
{
    text_draw(f, rgba, w, h, x, baseline, px, s, strlen(s), INK);
}

static int width_of(struct text_face *f, const char *s, int px) { return text_width_px(f, s, strlen(s), px); }

/* ---- the pieces -------------------------------------------------------------------------------- */

static void triad(struct text_face *f, uint8_t *rgba, int w, int h, const struct dl_camera *cam, int x0, int y0,
                  int side, int px)
{
    double right[3], up[3], fwd[3];
    dl_camera_basis(cam, right, up, fwd);
    double cx = x0 + 0.5 * side, cy = y0 + 0.5 * side, L = 0.5 * side - 0.9 * px, lw = side > 60 ? 2.5 : 1.8;
    int asc = text_ascent_px(f, px);
    static const char *const NAME[3] = {"X", "Y", "Z"};
    for (int k = 0; k < 3; k++) {
        double sx = right[k], sy = -up[k], toward = -fwd[k]; /* the axis e_k in camera terms */
        double sl = hypot(sx, sy);
        int tw = width_of(f, NAME[k], px);
        if (sl < 0.25) { /* along the line of sight */
            ring(rgba, w, h, cx, cy, 0.25 * L, lw, AXIS_RGB[k]);
            if (toward > 0) {
                ring(rgba, w, h, cx, cy, 0.05 * L, 2 * lw, AXIS_RGB[k]);
            } else {
                double d = 0.16 * L;
                seg(rgba, w, h, cx - d, cy - d, cx + d, cy + d, lw, AXIS_RGB[k]);
                seg(rgba, w, h, cx - d, cy + d, cx + d, cy - d, lw, AXIS_RGB[k]);
            }
            label(f, rgba, w, h, (int)(cx + 0.3 * L), (int)(cy + 0.3 * L + asc), px, NAME[k]);
            continue;
        }
        double ux = sx / sl, uy = sy / sl, len = L * sl;
        double ex = cx + len * ux, ey = cy + len * uy;
        seg(rgba, w, h, cx, cy, ex, ey, lw, AXIS_RGB[k]);
        double hd = 0.3 * L; /* arrow head */
        seg(rgba, w, h, ex, ey, ex - hd * (ux - 0.5 * uy), ey - hd * (uy + 0.5 * ux), lw, AXIS_RGB[k]);
        seg(rgba, w, h, ex, ey, ex - hd * (ux + 0.5 * uy), ey - hd * (uy - 0.5 * ux), lw, AXIS_RGB[k]);
        /* the letter centred just beyond the tip */
        double lx = ex + 0.55 * px * ux, ly = ey + 0.55 * px * uy;
        label(f, rgba, w, h, (int)lround(lx - 0.5 * tw), (int)lround(ly + 0.5 * asc), px, NAME[k]);
    }
}

/* Pixels per cm at the view centre's depth (the perspective is mild: drawlist.c); 0 when not in view. */
static double px_per_cm(const struct dl_camera *cam, int w, int h)
{
    double right[3], up[3], fwd[3], a[3], b[3], ax, ay, bx, by;
    dl_camera_basis(cam, right, up, fwd);
    for (int k = 0; k < 3; k++) a[k] = cam->target[k], b[k] = cam->target[k] + 0.01 * right[k];
    if (dl_project(cam, w, h, a, &ax, &ay) != 0 || dl_project(cam, w, h, b, &bx, &by) != 0) return 0;
    return fabs(bx - ax);
}

int overlay_arrow_key_N(double px_per_N, double max_px)
{
    static const int F[] = {50, 20, 10, 5, 2, 1};
    for (int i = 0; i < 6; i++)
        if (px_per_N * F[i] <= max_px) return F[i];
    return 1;
}

/* The arrows' legend row at (x, y): an arrow as long as a round force (1, 2, 5 ... N) is drawn at the view
 * centre's depth, and the words say that force and the scale, and whether long arrows are capped. */
static void arrow_row(struct text_face *f, uint8_t *rgba, int w, int h, int x, int y, int px, int max_w,
                      const struct render_opts *opts, const struct dl_camera *cam)
{
    static const uint8_t GREEN[3] = {26, 158, 51}; /* drawlist.c's ARROW_RGB */
    double per_N_cm = 100 * dl_arrow_length_m(opts, 1.0), ppc = px_per_cm(cam, w, h);
    int capped = opts && opts->arrow_max_m > 0;
    int key_N = overlay_arrow_key_N(ppc * per_N_cm, 6.0 * px);
    double len = ppc * per_N_cm * key_N;
    if (!(len >= 0.5 * px)) len = 0.5 * px; /* too small a view to show it: a stub, the words still say it */
    char t[160];
    if (capped)
        snprintf(t, sizeof t, "= %d N of contact force on the pad (%.3g cm per N, capped at %.3g N)", key_N, per_N_cm,
                 100 * opts->arrow_max_m / per_N_cm);
    else
        snprintf(t, sizeof t, "= %d N of contact force on the pad (%.3g cm per N, every arrow to scale)", key_N,
                 per_N_cm);
    int lp = line_px(px), tx = x + (int)ceil(len) + px / 2;
    struct text_line ln[1];
    int n = 0, sz = text_fit(f, t, px, 6, max_w - (tx - x), ln, 1, &n);
    if (!(sz > 0 && n == 1)) return;
    double ym = y + 0.55 * lp, hw = 0.2 * px + 1, hd = fmin(0.5 * px, 0.4 * len);
    seg(rgba, w, h, x, ym, x + len, ym, hw, GREEN);
    seg(rgba, w, h, x + len, ym, x + len - hd, ym - 0.6 * hd, hw, GREEN);
    seg(rgba, w, h, x + len, ym, x + len - hd, ym + 0.6 * hd, hw, GREEN);
    text_draw(f, rgba, w, h, tx, y + text_ascent_px(f, px), sz, t, ln[0].len, INK);
}

/* "thumb" and "index" beside the tip of each digit's distal phalanx (the last capsule of its part that is
 * not a ghost), beyond the tip along the phalanx as seen, on a light patch so they read over anything. */
static void digit_labels(struct text_face *f, uint8_t *rgba, int w, int h, const struct snapshot *s,
                         const struct dl_camera *cam, int px, int top, int bottom)
{
    static const int part[2] = {SNAP_PART_THUMB, SNAP_PART_INDEX};
    static const char *const name[2] = {"thumb", "index"};
    for (int d = 0; d < 2; d++) {
        const struct snap_capsule *c = NULL;
        for (int i = 0; i < s->ncapsules; i++)
            if (s->capsules[i].part == part[d] && !s->capsules[i].ghost) c = &s->capsules[i];
        double ax, ay, bx, by;
        if (!c || dl_project(cam, w, h, c->p0, &ax, &ay) != 0 || dl_project(cam, w, h, c->p1, &bx, &by) != 0) continue;
        double dx = bx - ax, dy = by - ay, L = hypot(dx, dy);
        double r_px = px_per_cm(cam, w, h) * 100 * (c->radius1_m > 0 ? c->radius1_m : c->radius_m);
        double ux = L > 1e-9 ? dx / L : 1, uy = L > 1e-9 ? dy / L : 0;
        int tw = width_of(f, name[d], px), asc = text_ascent_px(f, px);
        /* the label's centre: past the rounded tip by half the label's extent along the phalanx */
        double reach = r_px + 0.4 * px + 0.5 * (fabs(ux) * tw + fabs(uy) * asc);
        int cx = (int)lround(bx + reach * ux), cy = (int)lround(by + reach * uy);
        int x0 = cx - tw / 2, y0 = cy - asc / 2;
        if (x0 < 1) x0 = 1;
        if (x0 + tw > w - 1) x0 = w - 1 - tw;
        if (y0 < top) y0 = top;
        if (y0 + asc > bottom) y0 = bottom - asc;
        int m = px / 5 + 1;
        fill(rgba, w, h, x0 - m, y0 - m, x0 + tw + m, y0 + asc + 2 * m, PANEL, 0.7);
        label(f, rgba, w, h, x0, y0 + asc, px, name[d]);
    }
}

/* The right block: the scale bar over the colour bar, right-aligned at xr; returns its left edge. */
static int right_block(struct text_face *f, uint8_t *rgba, int w, int h, const struct dl_camera *cam, int xr, int y0,
                       int px, int pad)
{
    int lp = line_px(px);
    const char *act = "muscle activation";
    int bar_w = width_of(f, act, px);
    int left = xr - bar_w;
    /* scale bar: the length of L cm at the view centre's depth, at most the block's width */
    double ppc = px_per_cm(cam, w, h);
    if (ppc > 0) {
        char txt[16];
        int L = overlay_scale_cm(ppc, 0.7 * bar_w);
        snprintf(txt, sizeof txt, "%d cm", L);
        int tw = width_of(f, txt, px), len = (int)lround(ppc * L);
        int x1 = xr - tw - pad / 2, x0b = x1 - len, yb = y0 + lp / 2 + 1;
        if (x0b < left) left = x0b;
        int t = px / 8 < 2 ? 2 : px / 8; /* stroke, px */
        fill(rgba, w, h, x0b, yb - t / 2, x1, yb - t / 2 + t, INK, 1);
        fill(rgba, w, h, x0b, yb - lp / 3, x0b + t, yb + lp / 3, INK, 1);
        fill(rgba, w, h, x1 - t, yb - lp / 3, x1, yb + lp / 3, INK, 1);
        label(f, rgba, w, h, xr - tw, y0 + text_ascent_px(f, px), px, txt);
    }
    /* colour bar: label, then "0" gradient "1" */
    label(f, rgba, w, h, xr - bar_w, y0 + lp + text_ascent_px(f, px), px, act);
    int w0 = width_of(f, "0", px), w1 = width_of(f, "1", px);
    int gx0 = xr - bar_w + w0 + pad / 2, gx1 = xr - w1 - pad / 2;
    int gy0 = y0 + 2 * lp + lp / 6, gy1 = y0 + 3 * lp - lp / 6;
    for (int x = gx0; x < gx1; x++) {
        float c[3];
        dl_activation_rgb((x - gx0 + 0.5) / (double)(gx1 - gx0), c);
        uint8_t rgb[3] = {(uint8_t)lround(255 * c[0]), (uint8_t)lround(255 * c[1]), (uint8_t)lround(255 * c[2])};
        fill(rgba, w, h, x, gy0, x + 1, gy1, rgb, 1);
    }
    int base = y0 + 2 * lp + text_ascent_px(f, px);
    label(f, rgba, w, h, xr - bar_w, base, px, "0");
    label(f, rgba, w, h, xr - w1, base, px, "1");
    return left;
}

/* One legend row: a swatch (kind 0 arrow, 1 ghost, 2 none) and text shrunk to fit max_w. */
static void legend_row(struct text_face *f, uint8_t *rgba, int w, int h, int x, int y, int px, int max_w, int kind,
                       const char *text)
{
    int lp = line_px(px), sw = kind == 2 ? 0 : 2 * px;
    struct text_line ln[1];
    int n = 0, s = text_fit(f, text, px, 6, max_w - sw, ln, 1, &n);
    if (!(s > 0 && n == 1)) return; /* no room for the words: no swatch either */
    double ym = y + 0.55 * lp;
    if (kind == 0) {
        static const uint8_t GREEN[3] = {26, 158, 51}; /* drawlist.c's ARROW_RGB */
        seg(rgba, w, h, x, ym, x + 1.5 * px, ym, 0.2 * px + 1, GREEN);
        seg(rgba, w, h, x + 1.5 * px, ym, x + 1.0 * px, ym - 0.3 * px, 0.2 * px + 1, GREEN);
        seg(rgba, w, h, x + 1.5 * px, ym, x + 1.0 * px, ym + 0.3 * px, 0.2 * px + 1, GREEN);
    } else if (kind == 1) {
        static const uint8_t GHOST[3] = {90, 120, 200};
        fill(rgba, w, h, x, (int)(ym - 0.3 * px), (int)(x + 1.5 * px), (int)(ym + 0.3 * px), GHOST, 0.45);
    }
    text_draw(f, rgba, w, h, x + sw, y + text_ascent_px(f, px), s, text, ln[0].len, INK);
}

int overlay_draw(struct text_face *f, uint8_t *rgba, int w, int h, const struct snapshot *s,
                 const struct render_opts *opts, const struct dl_camera *cam)
{
    struct overlay_sizes z;
    overlay_sizes(w, h, 2, &z);
    int rc = 0;
    /* caption */
    char caption[sizeof s->caption + 1];
    memcpy(caption, s->caption, sizeof s->caption);
    caption[sizeof s->caption] = '\0'; /* the core may fill all 256 bytes */
    if (caption[0]) {
        struct text_line lines[CAPTION_MAX_LINES];
        int n = 0, px = overlay_caption_layout(f, caption, w, h, lines, &n);
        if (px == 0) rc = 1;
        int y = z.pad_px + text_ascent_px(f, px > 0 ? px : z.caption_px);
        for (int i = 0; i < n; i++, y += line_px(px))
            text_draw(f, rgba, w, h, z.pad_px, y, px, caption + lines[i].start, lines[i].len, INK);
    }
    /* the digits named where they end (before the strip, which stays on top); thumbnails, which keep the
     * caption only, are too small for them */
    if (z.bottom_px > 0) digit_labels(f, rgba, w, h, s, cam, z.small_px, z.top_px, h - z.bottom_px - 1);
    /* the strip, on a light panel so the table or the object never muddles it */
    int y0 = h - z.bottom_px;
    if (z.bottom_px == 0 || y0 < h / 2) return rc; /* too small an image for a strip */
    fill(rgba, w, h, 0, y0, w, h, PANEL, 0.72);
    int side = z.bottom_px - z.pad_px;
    triad(f, rgba, w, h, cam, z.pad_px / 2, y0 + z.pad_px / 2, side, z.small_px);
    int xl = z.pad_px + side;
    int xr = right_block(f, rgba, w, h, cam, w - z.pad_px, y0 + z.pad_px, z.small_px, z.pad_px);
    int lw = xr - xl - 2 * z.pad_px, row = 0, lp = line_px(z.small_px);
    int ghost = 0;
    for (int i = 0; i < s->ncapsules; i++) ghost |= s->capsules[i].ghost;
    if (lw < 4 * z.small_px) return rc;
    if (s->contact_possible || s->object != SNAP_OBJECT_NONE || s->narrows > 0)
        arrow_row(f, rgba, w, h, xl, y0 + z.pad_px + lp * row++, z.small_px, lw, opts, cam);
    if (ghost) legend_row(f, rgba, w, h, xl, y0 + z.pad_px + lp * row++, z.small_px, lw, 1, "target posture");
    char note[sizeof s->note + 1];
    memcpy(note, s->note, sizeof s->note);
    note[sizeof s->note] = '\0';
    if (note[0] && row < 2) legend_row(f, rgba, w, h, xl, y0 + z.pad_px + lp * row++, z.small_px, lw, 2, note);
    legend_row(f, rgba, w, h, xl, y0 + z.pad_px + lp * row, z.small_px, lw, 2,
               "palm frame: X distal, Y palmar, Z radial");
    return rc;
}
