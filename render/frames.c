/* frames.c: the --frames hook that main() hands to the experiment runners: a snapshot of the
 * simulation at the frame rate of simulated time, rendered off screen and written as
 * frames/frame_NNNNN.png (frames/<case>/frame_NNNNN.png when the scene has several cases) in the
 * run's staging folder, so frames appear with the other outputs only when the run succeeds. */
#include "frames.h"
#include "render.h"
#include "snapfill.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct frames {
    struct renderer *r;
    struct render_opts opts;
    char view[16];
    struct out *out;
    const struct scene *sc;
};

static int write_frame(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    struct frames *f = ctx;
    char rel[256], path[1200];
    int many = case_name && case_name[0];
    if (many) snprintf(rel, sizeof rel, "frames/%s/frame_%05d.png", case_name, index);
    else snprintf(rel, sizeof rel, "frames/frame_%05d.png", index);
    /* out_path creates the subfolders and registers the file for cleanup on interruption */
    if (!out_path(f->out, rel, path, sizeof path)) { snprintf(err, n, "cannot make the path %s", rel); return -1; }
    char caption[256];
    double grip = sim_index_grip_N(&sim->s);
    snprintf(caption, sizeof caption, "%s %s  t = %.3f s  grip %.2f N", f->sc->name, case_name ? case_name : "",
             sim->s.t_s, grip);
    static struct snapshot snap;
    snapshot_fill(&snap, sim->m, &sim->env, &sim->s, caption);
    return renderer_write_png(f->r, &snap, &f->opts, path, err, n);
}

int frames_hook_create(struct frame_hook *h, struct out *o, int w, int hgt, const char *view, double fps,
                       const struct scene *sc, char *err, size_t n)
{
    struct frames *f = calloc(1, sizeof *f);
    if (!f) { snprintf(err, n, "out of memory"); return -1; }
    f->r = renderer_create(w, hgt, err, n);
    if (!f->r) { free(f); return -1; }
    snprintf(f->view, sizeof f->view, "%s", view);
    f->opts.width = w, f->opts.height = hgt, f->opts.view = f->view;
    f->out = o;
    f->sc = sc;
    h->frame = write_frame;
    h->ctx = f;
    h->fps = fps;
    return 0;
}

void frames_hook_destroy(struct frame_hook *h)
{
    struct frames *f = h->ctx;
    if (!f) return;
    renderer_destroy(f->r);
    free(f);
    h->ctx = NULL;
    h->frame = NULL;
}
