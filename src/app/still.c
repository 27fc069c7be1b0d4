/* still.c: `handsim render`: the scene's one case run into a temporary folder next to the
 * destination with the frame hook (render/frames.h) in at_s mode, the one PNG moved to the
 * destination, the folder removed. It runs an experiment: application logic, beside main.c, the
 * renderer's user rather than part of it. */
#include "still.h"
#include "frames.h"
#include "fsutil.h"
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The PNGs a render run wrote: still.png (a static case's final posture) and the frames of the at_s
 * mode. Counts both, keeps the first path of each. */
static void find_pngs(const char *dir, char still[2048], int *nstill, char frame[2048], int *nframe)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        char p[2048];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat st;
        if (lstat(p, &st) != 0) continue;
        if (S_ISDIR(st.st_mode)) {
            find_pngs(p, still, nstill, frame, nframe);
            continue;
        }
        size_t L = strlen(e->d_name);
        if (L < 4 || strcmp(e->d_name + L - 4, ".png") != 0) continue;
        if (strcmp(e->d_name, "still.png") == 0) {
            if (!(*nstill)++) snprintf(still, 2048, "%s", p);
        } else if (!(*nframe)++) snprintf(frame, 2048, "%s", p);
    }
    closedir(d);
}

int frames_still(const struct scene *sc, const struct still_request *rq, const char *png_path, struct hs_error *err)
{
    if (!rq->only_case && sc->ncases > 1) {
        char list[600] = "";
        size_t n = 0;
        for (int c = 0; c < sc->ncases && n < sizeof list - 70; c++)
            n += (size_t)snprintf(list + n, sizeof list - n, "%s%s", c ? ", " : "", sc->case_name[c]);
        return hs_fail(err, HS_EINPUT, sc->path, 0, "--case", "the scene has %d cases; pick one with --case (%s)",
                       sc->ncases, list);
    }
    if (fs_mkdir_p(png_path, 1, NULL, 0) != 0)
        return hs_fail(err, HS_EINPUT, "", 0, "-o", "cannot create the folder of %s: %s", png_path, strerror(errno));
    char tmp[1100], run[1200];
    const char *slash = strrchr(png_path, '/');
    int dl = slash ? (int)(slash - png_path) : 0;
    snprintf(tmp, sizeof tmp, "%.*s%s.handsim-render-XXXXXX", dl, png_path, slash ? "/" : "");
    if (!mkdtemp(tmp))
        return hs_fail(err, HS_EINPUT, "", 0, "-o", "cannot create a temporary folder beside %s: %s", png_path,
                       strerror(errno));
    snprintf(run, sizeof run, "%s/run", tmp);
    struct out *o = out_begin(run, sc->experiment, err);
    if (!o) {
        fs_remove_tree(tmp, NULL, 0);
        return err->status ? (int)err->status : HS_EINTERNAL;
    }
    struct run_opts opt;
    memset(&opt, 0, sizeof opt);
    opt.only_case = rq->only_case;
    opt.dt_s = rq->dt_s;
    opt.quiet = rq->quiet;
    char msg[256] = "";
    int r = HS_OK;
    if (frames_hook_create(&opt.frames, o, rq->width, rq->height, rq->view, sc->fps, sc, msg, sizeof msg) != 0)
        r = hs_fail(err, HS_EINTERNAL, "", 0, "frames", "%s", msg);
    /* --at: the one frame at that time; without it, a static case's still only (no dynamic frames) */
    opt.frames.at_s = rq->at_s;
    if (rq->at_s < 0) opt.frames.fps = 0;
    if (!r) r = experiment_run(sc, &opt, o, err);
    frames_hook_destroy(&opt.frames);
    if (r) {
        out_abort(o);
        fs_remove_tree(tmp, NULL, 0);
        return r;
    }
    if ((r = out_commit(o, err))) {
        fs_remove_tree(tmp, NULL, 0);
        return r;
    }
    char still[2048] = "", frame[2048] = "";
    int nstill = 0, nframe = 0;
    find_pngs(run, still, &nstill, frame, &nframe);
    int use_frame = rq->at_s >= 0 && nframe > 0; /* a dynamic run's frame at --at, before a still */
    const char *pick = use_frame ? frame : nstill ? still : NULL;
    int count = use_frame ? nframe : nstill;
    if (!pick && rq->at_s < 0)
        r = hs_fail(err, HS_EINPUT, sc->path, 0, "--at",
                    "experiment %s draws no still of a final posture; give the simulated time with --at T (s)",
                    sc->experiment);
    else if (!pick)
        r = hs_fail(err, HS_EINPUT, sc->path, 0, "--at",
                    "no picture: the run ended before t = %g s, or experiment %s draws no posture", rq->at_s,
                    sc->experiment);
    else if (count > 1)
        r = hs_fail(err, HS_EINPUT, sc->path, 0, "--case",
                    "the run drew %d pictures (experiment %s makes several cases); pick one with --case "
                    "(the case names are those of handsim run's table)",
                    count, sc->experiment);
    else if (rename(pick, png_path) != 0)
        r = hs_fail(err, HS_EINTERNAL, "", 0, "-o", "cannot move the picture to %s: %s", png_path, strerror(errno));
    fs_remove_tree(tmp, NULL, 0);
    return r;
}
