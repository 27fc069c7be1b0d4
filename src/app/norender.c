/* norender.c: the renderer's entry points (the frames, the still, and --view's recorder, which draws
 * the frames' draw lists) for handsim-core, the binary without the renderer
 * (Makefile). Loading OSMesa and the LLVM it pulls in costs each process CPU time of the order of a
 * short run's physics (build/bench_rss, which make bench builds, times a command: compare a run of
 * handsim with the same run of handsim-core); a sweep's variants and a report's runs draw nothing, so
 * they run handsim-core (sweep_run.c, scripts/reproduce). Asked for a picture, it says so and exits 2. */
#include "frames.h"
#include "still.h"
#include "view.h"
#include <stdio.h>

#define NO_RENDERER "this is handsim-core, the binary without the renderer: use handsim for pictures"

int frames_hook_create(struct frame_hook *h, struct out *o, int w, int hgt, const char *view, double fps,
                       const struct scene *sc, char *err, size_t n)
{
    (void)h, (void)o, (void)w, (void)hgt, (void)view, (void)fps, (void)sc;
    snprintf(err, n, "%s", NO_RENDERER);
    return FRAMES_NO_RENDERER;
}

void frames_hook_destroy(struct frame_hook *h) { (void)h; }

int frames_still(const struct scene *sc, const struct still_request *rq, const char *png_path, struct hs_error *err)
{
    (void)rq, (void)png_path;
    return hs_fail(err, HS_EINPUT, sc->path, 0, "render", "%s", NO_RENDERER);
}

struct view *view_create(struct frame_hook *h, struct out *o, const struct scene *sc, const char *view, double fps,
                         int w, int hgt, struct hs_error *err)
{
    (void)h, (void)o, (void)view, (void)fps, (void)w, (void)hgt;
    hs_fail(err, HS_EINPUT, sc->path, 0, "--viewer", "%s", NO_RENDERER);
    return NULL;
}

int view_finish(struct view *v, const char *version, struct hs_error *err)
{
    (void)v, (void)version;
    return hs_fail(err, HS_EINTERNAL, "", 0, "--viewer", "%s", NO_RENDERER);
}

void view_destroy(struct view *v) { (void)v; }
