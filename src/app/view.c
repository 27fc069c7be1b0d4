/* view.c: the recorder behind handsim run --view (view.h). It wraps the run's frame hook: the runner
 * calls it at every step (its hook's fps is set beyond any step rate), and it keeps two schedules of
 * its own, both the runner's rule (a frame at the first step with t >= the next frame time, the next
 * one 1/fps later, restarted with each run): the PNG frames' hook, called with the indices it would
 * have had alone, and the view's frames at the view's fps. A view frame is the PNG frame's draw list
 * (render/drawlist.h, built from render/snapfill.c's snapshot with present.c's caption of the picture
 * the experiment hands over, which it passes on to the frames' hook), so the page
 * shows what the pictures show; each primitive is written as a JSON array in cm, and one that did not
 * change since the frame before as 0.
 *
 * JSON (viewer/src/main.js reads it):
 *   {"format": "handsim-view 1", "scene", "title", "experiment", "version", "fps",
 *    "tracks": [{"name", "note", "camera": {"eye", "target", "up", "fovy_deg"}, "t": [s...],
 *                "caption": [...], "figures": [{"label", "unit", "values": [...]}], "frames": [[prim|0...]...]}]}
 *   prim: [kind, layer, "#rrggbb", numbers...] (viewer/src/scene.js: capsule p0 p1 r0 r1; sphere c r;
 *   box c half; cylinder p0 p1 r; arrow tail tip r head_length head_r; polyline width_px points...;
 *   plane centre normal half_size; the pinch meter is a cylinder, its two faces). note: the frames' legend
 *   line on how something is drawn ("" none; the pinch meter's size, the index posed under a lateral pad).
 *   The figures are the caption's "label value unit" fields after its time, so the plot's headline is the
 *   one the frames print. */
#include "view.h"
#include "drawlist.h"
#include "output.h"
#include "paths.h"
#include "present.h"
#include "snapfill.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define VIEW_MAX_FIGURES 8
#define PRIM_TEXT 640 /* a polyline of 6 points is about 200 characters */

struct figure {
    char label[48], unit[16];
};

struct track {
    char name[96], case_name[64];
    char note[96]; /* the frames' legend line on how something is drawn (snapshot.h) */
    FILE *frames, *t, *caption, *values[VIEW_MAX_FIGURES];
    char *frames_buf, *t_buf, *caption_buf, *values_buf[VIEW_MAX_FIGURES];
    size_t frames_len, t_len, caption_len, values_len[VIEW_MAX_FIGURES];
    int nframes, nfigures, still;
    struct figure fig[VIEW_MAX_FIGURES];
    struct dl_camera camera;
    struct track *next;
};

struct view {
    struct frame_hook inner; /* the PNG frames' hook, or frame == NULL */
    struct out *out;
    const struct scene *sc;
    struct render_opts opts;
    char view_name[16];
    int view_given;     /* 1: --view chose the camera, the experiment's does not replace it */
    struct picture pic; /* what the experiment's pictures show (its hook's picture callback) */
    double fps;
    double next_view_s, next_inner_s; /* this run's next frame times */
    int inner_index;
    struct track *first, *last;
    int ntracks;
    char prev[DL_MAX_PRIMS][PRIM_TEXT]; /* the last frame's primitives, as written */
    int nprev;
    struct snapshot snap;
    struct drawlist dl;
};

/* A length in cm with 3 decimals (10 um), trailing zeros dropped ("1.5", "0", "-2.125"). */
static void put_cm(FILE *f, double m)
{
    char b[48];
    snprintf(b, sizeof b, "%.3f", 100 * m);
    size_t n = strlen(b);
    while (n > 0 && b[n - 1] == '0') b[--n] = '\0';
    if (n > 0 && b[n - 1] == '.') b[--n] = '\0';
    fputs(strcmp(b, "-0") == 0 ? "0" : b, f);
}

/* a JSON string: quotes, backslashes and control characters escaped, '<' as \u003c (the JSON sits in
 * a <script> element, which "</script" would close) */
static void put_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
        else if (c < 0x20 || c == '<') fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

static void put_vec(FILE *f, const double v[3])
{
    for (int k = 0; k < 3; k++) {
        fputc(',', f);
        put_cm(f, v[k]);
    }
}

/* One primitive as view.c's header says, into buf[n]. */
static void prim_text(const struct dl_prim *p, char *buf, size_t n)
{
    FILE *f = fmemopen(buf, n, "w");
    if (!f) {
        snprintf(buf, n, "0");
        return;
    }
    int rgb[3];
    for (int k = 0; k < 3; k++) rgb[k] = (int)lround(255 * fmin(1, fmax(0, p->rgb[k])));
    fprintf(f, "[%d,%d,\"#%02x%02x%02x\"", (int)p->kind, (int)p->layer, rgb[0], rgb[1], rgb[2]);
    switch (p->kind) {
    case DL_CAPSULE:
        put_vec(f, p->p0), put_vec(f, p->p1), fputc(',', f), put_cm(f, p->radius_m), fputc(',', f),
            put_cm(f, p->radius1_m);
        break;
    case DL_SPHERE: put_vec(f, p->p0), fputc(',', f), put_cm(f, p->radius_m); break;
    case DL_BOX: put_vec(f, p->p0), put_vec(f, p->half_extent_m); break;
    case DL_CYLINDER: put_vec(f, p->p0), put_vec(f, p->p1), fputc(',', f), put_cm(f, p->radius_m); break;
    case DL_ARROW:
        put_vec(f, p->p0), put_vec(f, p->p1), fputc(',', f), put_cm(f, p->radius_m), fputc(',', f),
            put_cm(f, p->head_length_m), fputc(',', f), put_cm(f, p->head_radius_m);
        break;
    case DL_POLYLINE:
        fprintf(f, ",%.3g", p->width_px);
        for (int i = 0; i < p->npoints && i < DL_MAX_POINTS; i++) put_vec(f, p->points[i]);
        break;
    case DL_PLANE:
        put_vec(f, p->p0);
        fprintf(f, ",%.6f,%.6f,%.6f,", p->normal[0], p->normal[1], p->normal[2]);
        put_cm(f, p->half_size_m);
        break;
    default: break;
    }
    fputc(']', f);
    fclose(f); /* a primitive longer than buf is cut: PRIM_TEXT holds the longest */
}

/* The caption's figures: the fields (separated by two spaces) after "t = ... s", each "label value unit"
 * with a number as a whole word. Returns how many, into lab/unit/val. */
static int caption_figures(const char *cap, struct figure fig[VIEW_MAX_FIGURES], double val[VIEW_MAX_FIGURES])
{
    const char *p = strstr(cap, "  t = ");
    if (!p) return 0;
    p = strstr(p + 6, "  ");
    int n = 0;
    while (p && n < VIEW_MAX_FIGURES) {
        p += 2;
        const char *end = strstr(p, "  ");
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char field[128];
        snprintf(field, sizeof field, "%.*s", (int)(len < sizeof field ? len : sizeof field - 1), p);
        /* the first word that is a number whole, or a number with a degree or percent sign ("40.1°") */
        for (char *w = field; *w;) {
            char *stop;
            double v = strtod(w, &stop);
            size_t glued = strcspn(stop, " ");
            int whole = glued == 0 || (glued == 2 && strncmp(stop, "\xC2\xB0", 2) == 0) || (glued == 1 && *stop == '%');
            if (stop != w && whole && isfinite(v) && w > field) {
                snprintf(fig[n].label, sizeof fig[n].label, "%.*s", (int)(w - field - 1), field);
                snprintf(fig[n].unit, sizeof fig[n].unit, "%s", stop[0] == ' ' ? stop + 1 : stop);
                val[n++] = v;
                break;
            }
            char *sp = strchr(w, ' ');
            if (!sp) break;
            w = sp + 1;
        }
        p = end;
    }
    return n;
}

static int track_open(struct track *t)
{
    t->frames = open_memstream(&t->frames_buf, &t->frames_len);
    t->t = open_memstream(&t->t_buf, &t->t_len);
    t->caption = open_memstream(&t->caption_buf, &t->caption_len);
    int ok = t->frames && t->t && t->caption;
    for (int i = 0; i < VIEW_MAX_FIGURES; i++)
        ok = (t->values[i] = open_memstream(&t->values_buf[i], &t->values_len[i])) && ok;
    return ok ? 0 : -1;
}

static void track_free(struct track *t)
{
    FILE *fs[] = {t->frames, t->t, t->caption};
    for (int i = 0; i < 3; i++)
        if (fs[i]) fclose(fs[i]);
    for (int i = 0; i < VIEW_MAX_FIGURES; i++)
        if (t->values[i]) fclose(t->values[i]);
    free(t->frames_buf), free(t->t_buf), free(t->caption_buf);
    for (int i = 0; i < VIEW_MAX_FIGURES; i++) free(t->values_buf[i]);
    free(t);
}

static struct track *track_new(struct view *v, const char *case_name, int still, char *err, size_t n)
{
    struct track *t = calloc(1, sizeof *t);
    if (!t || track_open(t)) {
        if (t) track_free(t);
        snprintf(err, n, "view: out of memory");
        return NULL;
    }
    const char *cn = case_name && case_name[0] ? case_name : v->sc->name;
    int again = 0; /* this case's dynamic runs before this one */
    for (struct track *o = v->first; o; o = o->next) again += !o->still && strcmp(o->case_name, cn) == 0;
    snprintf(t->case_name, sizeof t->case_name, "%s", cn);
    t->still = still;
    snprintf(t->name, sizeof t->name, "%s%s", cn, still ? " (final posture)" : "");
    if (again && !still) snprintf(t->name, sizeof t->name, "%s (run %d)", cn, again + 1);
    if (v->last) v->last->next = t;
    else v->first = t;
    v->last = t;
    v->ntracks++;
    v->nprev = 0;
    return t;
}

/* One view frame of sim into the current track. */
static int record(struct view *v, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    struct track *t = v->last;
    char caption[256];
    present_caption(v->sc, &v->pic, case_name, sim, index, caption, sizeof caption);
    snapshot_fill(&v->snap, sim->m, &sim->env, &sim->s, caption);
    double qt[DOF_COUNT];
    if (present_target(&v->pic, case_name, sim->s.q_rad, qt)) snapshot_add_ghost(&v->snap, sim->m, qt);
    if (drawlist_build(&v->snap, &v->opts, &v->dl, err, n)) return -1;
    if (t->nframes == 0 && dl_camera_fit(&v->opts, &v->snap, &t->camera, err, n)) return -1;
    if (t->nframes == 0) snprintf(t->note, sizeof t->note, "%.*s", (int)sizeof v->snap.note, v->snap.note);
    struct figure fig[VIEW_MAX_FIGURES];
    double val[VIEW_MAX_FIGURES];
    int nf = caption_figures(caption, fig, val);
    if (t->nframes == 0) {
        t->nfigures = nf;
        memcpy(t->fig, fig, sizeof fig);
    }
    const char *sep = t->nframes ? "," : "";
    fprintf(t->t, "%s%.6g", sep, sim->s.t_s);
    fputs(sep, t->caption);
    put_string(t->caption, caption);
    for (int i = 0; i < t->nfigures; i++) {
        int j = 0;
        while (j < nf && strcmp(fig[j].label, t->fig[i].label)) j++;
        if (j < nf) fprintf(t->values[i], "%s%.6g", sep, val[j]);
        else fprintf(t->values[i], "%snull", sep);
    }
    fprintf(t->frames, "%s[", sep);
    char buf[PRIM_TEXT];
    for (int i = 0; i < v->dl.nprims; i++) {
        prim_text(&v->dl.prims[i], buf, sizeof buf);
        int same = i < v->nprev && strcmp(buf, v->prev[i]) == 0;
        fprintf(t->frames, "%s%s", i ? "," : "", same ? "0" : buf);
        if (!same) memcpy(v->prev[i], buf, sizeof buf);
    }
    v->nprev = v->dl.nprims;
    fputc(']', t->frames);
    t->nframes++;
    return ferror(t->frames) ? (snprintf(err, n, "view: out of memory"), -1) : 0;
}

static int view_frame(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    struct view *v = ctx;
    const struct frame_hook *in = &v->inner;
    if (index == 0) { /* a static case's final posture: a track of one frame, and the PNG hook's still */
        if (!track_new(v, case_name, 1, err, n) || record(v, sim, case_name, 0, err, n)) return -1;
        return in->frame ? in->frame(in->ctx, sim, case_name, 0, err, n) : 0;
    }
    if (index == 1) { /* a run starts */
        v->next_view_s = v->next_inner_s = 0;
        v->inner_index = 0;
        if (!track_new(v, case_name, 0, err, n)) return -1;
    }
    const double t = sim->s.t_s;
    if (t >= v->next_view_s - 1e-12) {
        if (record(v, sim, case_name, index, err, n)) return -1;
        v->next_view_s += 1 / v->fps;
    }
    if (in->frame && in->fps > 0 && t >= v->next_inner_s - 1e-12) {
        if (in->frame(in->ctx, sim, case_name, ++v->inner_index, err, n)) return -1;
        v->next_inner_s += 1 / in->fps;
    }
    return 0;
}

/* The experiment's picture (view, caption figures, targets), handed over before the first frame: kept
 * as the frames' hook keeps it (render/frames.c), and passed on to that hook. */
static void view_picture(void *ctx, const struct picture *pic)
{
    struct view *v = ctx;
    v->pic = *pic;
    if (!v->view_given) snprintf(v->view_name, sizeof v->view_name, "%s", present_view(v->sc, &pic->desc));
    if (v->inner.picture) v->inner.picture(v->inner.picture_ctx, pic);
}

struct view *view_create(struct frame_hook *h, struct out *o, const struct scene *sc, const char *view, double fps,
                         int w, int hgt, struct hs_error *err)
{
    char tpl[4200];
    if (view_template_path(tpl, sizeof tpl, err)) return NULL;
    struct view *v = calloc(1, sizeof *v);
    if (!v) {
        hs_fail(err, HS_EINTERNAL, "", 0, "--viewer", "out of memory");
        return NULL;
    }
    v->inner = *h;
    v->out = o;
    v->sc = sc;
    v->fps = fps > 0 ? fps : 30;
    v->pic.desc = picture_default;
    v->view_given = view != NULL;
    snprintf(v->view_name, sizeof v->view_name, "%s", view ? view : present_view(sc, &v->pic.desc));
    v->opts.width = w, v->opts.height = hgt, v->opts.view = v->view_name;
    h->frame = view_frame;
    h->ctx = v;
    h->picture = view_picture;
    h->picture_ctx = v;
    h->fps = 1e12; /* every step: view_frame keeps both schedules */
    h->at_s = -1;
    return v;
}

/* a memstream's text as a JSON array's members (fflush makes buf and len current) */
static void put_stream(FILE *out, FILE *s, char **buf, size_t *len)
{
    fflush(s);
    if (*buf) fwrite(*buf, 1, *len, out);
}

static void put_track(FILE *f, struct track *t)
{
    fputs("{\"name\":", f);
    put_string(f, t->name);
    fputs(",\"note\":", f);
    put_string(f, t->note);
    const struct dl_camera *c = &t->camera;
    fputs(",\"camera\":{\"eye\":[", f);
    for (int k = 0; k < 3; k++) fputs(k ? "," : "", f), put_cm(f, c->eye[k]);
    fputs("],\"target\":[", f);
    for (int k = 0; k < 3; k++) fputs(k ? "," : "", f), put_cm(f, c->target[k]);
    fprintf(f, "],\"up\":[%.6f,%.6f,%.6f],\"fovy_deg\":%.6g},\"t\":[", c->up[0], c->up[1], c->up[2], c->fovy_deg);
    put_stream(f, t->t, &t->t_buf, &t->t_len);
    fputs("],\"caption\":[", f);
    put_stream(f, t->caption, &t->caption_buf, &t->caption_len);
    fputs("],\"figures\":[", f);
    for (int i = 0; i < t->nfigures; i++) {
        fputs(i ? ",{\"label\":" : "{\"label\":", f);
        put_string(f, t->fig[i].label);
        fputs(",\"unit\":", f);
        put_string(f, t->fig[i].unit);
        fputs(",\"values\":[", f);
        put_stream(f, t->values[i], &t->values_buf[i], &t->values_len[i]);
        fputs("]}", f);
    }
    fputs("],\"frames\":[", f);
    put_stream(f, t->frames, &t->frames_buf, &t->frames_len);
    fputs("]}", f);
}

static void put_json(struct view *v, const char *version, FILE *f)
{
    fputs("{\"format\":\"handsim-view 1\",\"scene\":", f);
    put_string(f, v->sc->name);
    fputs(",\"title\":", f);
    put_string(f, v->sc->title);
    fputs(",\"experiment\":", f);
    put_string(f, v->sc->experiment);
    fputs(",\"version\":", f);
    put_string(f, version);
    fprintf(f, ",\"fps\":%.6g,\"tracks\":[", v->fps);
    int i = 0;
    for (struct track *t = v->first; t; t = t->next)
        if (t->nframes > 0) fputs(i++ ? "," : "", f), put_track(f, t);
    fputs("]}", f);
}

int view_finish(struct view *v, const char *version, struct hs_error *err)
{
    char tpl[4200], path[4200];
    if (view_template_path(tpl, sizeof tpl, err)) return err->status;
    int any = 0;
    for (struct track *t = v->first; t; t = t->next) any |= t->nframes > 0;
    if (!any)
        return hs_fail(err, HS_EINPUT, v->sc->path, 0, "--viewer",
                       "this run has no frames to show (no "
                       "dynamic run and no final posture)");
    if (!out_path(v->out, "view.html", path, sizeof path))
        return hs_fail(err, HS_EINTERNAL, "", 0, "--viewer", "cannot make the path of view.html");
    char *json = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&json, &len);
    if (!f) return hs_fail(err, HS_EINTERNAL, "", 0, "--viewer", "out of memory");
    put_json(v, version, f);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        free(json);
        return hs_fail(err, HS_EINTERNAL, "", 0, "--viewer", "out of memory");
    }
    int r = view_page_write(tpl, json, len, path, err);
    free(json);
    return r;
}

void view_destroy(struct view *v)
{
    if (!v) return;
    for (struct track *t = v->first, *nx; t; t = nx) nx = t->next, track_free(t);
    free(v);
}
