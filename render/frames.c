/* frames.c: the --frames hook that main() hands to the experiment runners: a snapshot of the
 * simulation at the frame rate of simulated time, rendered off screen and written as
 * frames/frame_NNNNN.png (frames/<case>/frame_NNNNN.png when the scene has several cases) in the
 * run's staging folder, so frames appear with the other outputs only when the run succeeds. The
 * hook's index 1 (t = 0) is frame_00000.png, so a video starts at t = 0; index 0 (run_still: the
 * final posture of a static case) is written as still.png beside them. Caption, default view and
 * target ghost: present.c, from the picture the experiment hands the hook before its first frame
 * (take_picture; until then, and for a hook no run hands one, picture_default). (`handsim render`,
 * which runs an experiment for one picture, is src/app/still.c's: application logic, beside main.c.) */
#include "frames.h"
#include "present.h"
#include "render.h"
#include "snapfill.h"
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct frames {
    struct renderer *r;
    struct render_opts opts;
    char view[16];
    int view_given; /* 1: --view chose the view, the experiment's does not replace it */
    struct out *out;
    const struct scene *sc;
    struct picture pic;   /* what the experiment's pictures show (take_picture) */
    struct snapshot snap; /* the frame being drawn: this hook's own (9 kB), reused frame after frame */
};

static int write_frame(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    struct frames *f = ctx;
    char rel[256], path[1200];
    int many = case_name && case_name[0];
    char file[32];
    if (index == 0) snprintf(file, sizeof file, "still.png");
    else snprintf(file, sizeof file, "frame_%05d.png", index - 1);
    if (many) snprintf(rel, sizeof rel, "frames/%s/%s", case_name, file);
    else snprintf(rel, sizeof rel, "frames/%s", file);
    /* out_path creates the subfolders and registers the file for cleanup on interruption */
    if (!out_path(f->out, rel, path, sizeof path)) {
        snprintf(err, n, "cannot make the path %s", rel);
        return -1;
    }
    char caption[256];
    present_caption(f->sc, &f->pic, case_name, sim, index, caption, sizeof caption);
    snapshot_fill(&f->snap, sim->m, &sim->env, &sim->s, caption);
    double qt[DOF_COUNT];
    if (present_target(&f->pic, case_name, sim->s.q_rad, qt)) snapshot_add_ghost(&f->snap, sim->m, qt);
    return renderer_write_png(f->r, &f->snap, &f->opts, path, err, n);
}

/* The experiment's picture, handed over by experiment_run before the first frame: its view (unless
 * --view or the scene's outputs.view chose one), its caption's figures, its cases' targets. */
static void take_picture(void *ctx, const struct picture *pic)
{
    struct frames *f = ctx;
    f->pic = *pic;
    if (!f->view_given) snprintf(f->view, sizeof f->view, "%s", present_view(f->sc, &pic->desc));
}

int frames_hook_create(struct frame_hook *h, struct out *o, int w, int hgt, const char *view, double fps,
                       const struct scene *sc, char *err, size_t n)
{
    struct frames *f = calloc(1, sizeof *f);
    if (!f) {
        snprintf(err, n, "out of memory");
        return -1;
    }
    f->r = renderer_create(w, hgt, err, n);
    if (!f->r) {
        free(f);
        return -1;
    }
    f->pic.desc = picture_default;
    f->view_given = view != NULL;
    snprintf(f->view, sizeof f->view, "%s", view ? view : present_view(sc, &f->pic.desc));
    f->opts.width = w, f->opts.height = hgt, f->opts.view = f->view;
    f->out = o;
    f->sc = sc;
    h->frame = write_frame;
    h->ctx = f;
    h->picture = take_picture;
    h->picture_ctx = f;
    h->fps = fps;
    h->at_s = -1;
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
    h->picture = NULL;
    h->picture_ctx = NULL;
}
