/* cmd_export.c: handsim export --mjcf FILE | --osim FILE [SCENE [--case NAME]].
 *
 * Without a scene: the default hand. With one: the hand (size, passive level, strength, surgeries)
 * and object of its case (the only case, or the one --case names), and the scene's time step; and,
 * unless --no-run, a real run of the case through the study layer (export_capture.c) for the keyframes,
 * the passive fit's ranges and the schedule, written beside FILE (_schedule.csv, _controls.sto) under
 * the same rule as FILE.
 * The file is written to FILE.tmp and renamed onto FILE, so a reader never sees half a model. Like
 * render -o, which replaces only a PNG image, export replaces only an earlier export (a file that
 * starts with EXPORT_SIGNATURE): a typo must not overwrite a document. */
#include "experiment.h"
#include "export.h"
#include "export_capture.h"
#include "paths.h"
#include "cliopt.h"
#include "scene.h"
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static void usage_export(FILE *f)
{
    fprintf(f,
            "usage: handsim export --mjcf FILE [SCENE [--case NAME] [--no-run]]\n"
            "       handsim export --osim FILE [SCENE [--case NAME] [--no-run]]\n"
            "  Write the hand as a model for another engine (docs/export.md).\n"
            "  --mjcf FILE   MuJoCo XML: the same bodies, masses, inertias, joint frames and stops, palm, capsules,\n"
            "                passive moments as joint springs, muscles as tendons with actuators (control = neural\n"
            "                input 0..1), the scene's object; keyframes start and hold from the case's run\n"
            "  --osim FILE   OpenSim 4 model (Y up, 15 Thelen muscles) whose coordinates are the columns of a\n"
            "                run's trajectory.mot\n"
            "  SCENE         the hand and object of this scene (default: the default hand, no object)\n"
            "  --case NAME   the case to take them from (needed when the scene has several)\n"
            "  --no-run      do not run the case first (with a SCENE, export runs it to take the keyframes\n"
            "                start and hold, the passive fit's range and the schedule: FILE's base name\n"
            "                + _schedule.csv beside an MJCF, + _controls.sto beside an .osim)\n"
            "  FILE is replaced only when it is an earlier export; anything else is refused.\n");
}

/* 0 when path is absent or an earlier export (a file that starts with signature). */
static int check_target(const char *path, const char *signature, struct hs_error *err)
{
    struct stat st;
    if (lstat(path, &st) != 0) return HS_OK;
    if (!S_ISREG(st.st_mode))
        return hs_fail(err, HS_EINPUT, path, 0, "", "exists and is not a file; refusing to replace it");
    char head[256] = {0};
    size_t want = strlen(signature);
    FILE *f = fopen(path, "rb");
    size_t got = f ? fread(head, 1, want, f) : 0;
    if (f) fclose(f);
    if (got != want || memcmp(head, signature, want) != 0)
        return hs_fail(err, HS_EINPUT, path, 0, "", "exists and is not a handsim export; refusing to overwrite it");
    return HS_OK;
}

/* FILE's companion beside it: its name without the extension .xml or .osim, then suffix. */
static void companion(const char *file, const char *suffix, char *out, size_t n)
{
    size_t len = strlen(file);
    const char *dot = strrchr(file, '.'), *slash = strrchr(file, '/');
    if (dot && (!slash || dot > slash) && (strcmp(dot, ".xml") == 0 || strcmp(dot, ".osim") == 0))
        len = (size_t)(dot - file);
    snprintf(out, n, "%.*s%s", (int)len, file, suffix);
}

/* Write one file through FILE.tmp; *tmp_out (n bytes) keeps the temporary's name for the rename. */
static int write_tmp(const char *file, char *tmp, size_t n, int (*writer)(FILE *, const void *, struct hs_error *),
                     const void *ctx, struct hs_error *err)
{
    snprintf(tmp, n, "%s.tmp", file);
    FILE *o = fopen(tmp, "w");
    if (!o) return hs_fail(err, HS_EINPUT, file, 0, "", "cannot write: %s", strerror(errno));
    int r = writer(o, ctx, err);
    if (r && !err->file[0])
        snprintf(err->file, sizeof err->file, "%.500s", tmp); /* a write error names the file written */
    if (fclose(o) != 0 && !r) r = hs_fail(err, HS_EINTERNAL, tmp, 0, "", "write failed: %s", strerror(errno));
    if (r) remove(tmp);
    return r;
}

struct export_job {
    int mjcf;
    const struct hand_model *m;
    const struct environment *env;
    double dt_s;
    const struct export_run *run; /* NULL: none */
    const char *source;
};

static int write_model(FILE *f, const void *ctx, struct hs_error *err)
{
    const struct export_job *j = ctx;
    return j->mjcf ? export_mjcf(f, j->m, j->env, j->dt_s, j->run, j->source, err)
                   : export_osim(f, j->m, j->env, j->source, err);
}

static int write_companion(FILE *f, const void *ctx, struct hs_error *err)
{
    const struct export_job *j = ctx;
    return j->mjcf ? export_schedule_csv(f, j->run, j->source, err) : export_osim_controls(f, j->run, j->source, err);
}

/* An export's large parts, on the heap: the scene, the model and the captured run. */
struct export_work {
    struct scene sc;
    struct hand_model m;
    struct export_run run;
};

/* The model (the default hand, or the scene's case with its object and step), the captured run unless
 * --no-run, and the files written: FILE, and its companion `side` when the run has a schedule. */
static int export_write(struct export_work *w, const char *file, const char *side, const char *scene,
                        const char *only_case, int mjcf, int no_run, struct hs_error *err)
{
    int r = HS_OK;
    char dir[PATH_MAX];
    hs_data_dir(dir, sizeof dir);
    int have_run = 0;
    struct environment env = environment_default();
    double dt_s = 0.001;
    char source[600];
    if (!scene) {
        struct model_spec spec;
        model_spec_default(&spec);
        size_t n = strlen(dir);
        if (n >= sizeof spec.data_dir) return hs_fail(err, HS_EINPUT, dir, 0, "", "data folder path too long");
        memcpy(spec.data_dir, dir, n + 1);
        if ((r = model_load(&w->m, &spec, err))) return r;
        snprintf(source, sizeof source, "the default hand");
    } else {
        if ((r = scene_load(scene, dir, &w->sc, err))) {
            scene_free(&w->sc);
            return r;
        }
        int c = -1;
        if (only_case) {
            for (int k = 0; k < w->sc.ncases; k++)
                if (strcmp(w->sc.case_name[k], only_case) == 0) c = k;
            if (c < 0) r = hs_fail(err, HS_EINPUT, w->sc.path, 0, "--case", "no case '%s' in the scene", only_case);
        } else if (w->sc.ncases == 1) {
            c = 0;
        } else if (w->sc.ncases > 1) {
            r = hs_fail(err, HS_EINPUT, w->sc.path, 0, "--case", "the scene has %d cases; name one (first: '%s')",
                        w->sc.ncases, w->sc.case_name[0]);
        }
        struct model_spec spec = w->sc.hand;
        env = w->sc.object;
        if (!r && c >= 0) r = scene_case_hand(&w->sc, c, &spec, err);
        if (!r && c >= 0) r = scene_case_object(&w->sc, c, &env, err);
        if (!r) r = load_scene_model(&w->sc, c, &spec, &w->m, err);
        dt_s = w->sc.dt_s;
        snprintf(source, sizeof source, "%s%s%s", w->sc.name, c >= 0 ? ", case " : "",
                 c >= 0 ? w->sc.case_name[c] : "");
        if (!r && !no_run) {
            /* a real run of the case, through the study layer: the keyframes, the fit's ranges, the schedule */
            double rest_cm_s = 0.5;
            r = scene_num(&w->sc, NULL, "rest_speed_cm_s", 0.5, 0.001, 100, 0, &rest_cm_s, err);
            if (!r)
                r = export_capture_run(&w->sc, c >= 0 ? w->sc.case_name[c] : NULL, &env, 0.01 * rest_cm_s, &w->run,
                                       err);
            if (!r) have_run = 1;
        }
        scene_free(&w->sc);
        if (r) return r;
    }
    /* "--" may not appear inside an XML comment */
    for (char *p = strstr(source, "--"); p; p = strstr(p, "--")) *p = '_';

    const int with_side = have_run && w->run.nsched > 1;
    if (with_side && mjcf) {
        const char *base = strrchr(side, '/');
        base = base ? base + 1 : side;
        if (strlen(base) >= sizeof w->run.schedule_file)
            return hs_fail(err, HS_EINPUT, side, 0, "", "file name too long (%zu characters at most)",
                           sizeof w->run.schedule_file - 1);
        memcpy(w->run.schedule_file, base, strlen(base) + 1);
    }
    struct export_job job = {mjcf, &w->m, &env, dt_s, have_run ? &w->run : NULL, source};
    char tmp[PATH_MAX + 8], tmp_side[PATH_MAX + 48];
    if ((r = write_tmp(file, tmp, sizeof tmp, write_model, &job, err))) return r;
    if (with_side && (r = write_tmp(side, tmp_side, sizeof tmp_side, write_companion, &job, err))) {
        remove(tmp);
        return r;
    }
    if (with_side && rename(tmp_side, side) != 0)
        r = hs_fail(err, HS_EINPUT, side, 0, "", "cannot rename: %s", strerror(errno));
    if (!r && rename(tmp, file) != 0) r = hs_fail(err, HS_EINPUT, file, 0, "", "cannot rename: %s", strerror(errno));
    if (r) {
        remove(tmp);
        if (with_side) remove(tmp_side), remove(side);
        return r;
    }
    if (with_side) fprintf(stderr, "handsim: wrote %s\n", side);
    fprintf(stderr, "handsim: wrote %s\n", file);
    return HS_OK;
}

int export_main(int argc, char **argv, struct hs_error *err)
{
    const char *file = NULL, *scene = NULL, *only_case = NULL;
    int mjcf = 0, no_run = 0;
    enum { O_MJCF = 256, O_OSIM, O_CASE, O_NORUN };
    static const struct option lo[] = {{"help", no_argument, 0, 'h'},          {"mjcf", required_argument, 0, O_MJCF},
                                       {"osim", required_argument, 0, O_OSIM}, {"case", required_argument, 0, O_CASE},
                                       {"no-run", no_argument, 0, O_NORUN},    {0, 0, 0, 0}};
    struct cli cl;
    if (cli_begin(&cl, "export", argc, argv, "h", lo, err)) return err->status;
    int v, r = HS_OK;
    while (!r && (v = cli_next(&cl, err)) != CLI_DONE) {
        if (v == CLI_ERROR) r = HS_EINPUT;
        else if (v == 'h') {
            cli_end(&cl);
            usage_export(stdout);
            return HS_OK;
        } else if (v == O_MJCF || v == O_OSIM) {
            if (file) r = hs_fail(err, HS_EINPUT, "", 0, cl.flag, "one model per export (--mjcf or --osim, once)");
            else if (!cl.arg[0]) r = hs_fail(err, HS_EINPUT, "", 0, cl.flag, "needs a FILE");
            else file = cl.arg, mjcf = v == O_MJCF;
        } else if (v == O_CASE) only_case = cl.arg;
        else if (v == O_NORUN) no_run = 1;
    }
    char **ops;
    int nops = r ? 0 : cli_operands(&cl, &ops);
    char scene_found[PATH_MAX];
    if (nops > 1) r = hs_fail(err, HS_EINPUT, "", 0, ops[1], "only one scene per export (handsim export --help)");
    else if (nops == 1) hs_find_data_file(ops[0], scene_found, sizeof scene_found), scene = scene_found;
    cli_end(&cl);
    if (r) return r;
    if (!file)
        return hs_fail(err, HS_EINPUT, "", 0, "export", "needs --mjcf FILE or --osim FILE (handsim export --help)");
    if (only_case && !scene) return hs_fail(err, HS_EINPUT, "", 0, "--case", "needs a SCENE");
    if (no_run && !scene) return hs_fail(err, HS_EINPUT, "", 0, "--no-run", "needs a SCENE");
    char side[PATH_MAX + 32];
    companion(file, mjcf ? "_schedule.csv" : "_controls.sto", side, sizeof side);
    r = check_target(file, EXPORT_SIGNATURE, err);
    if (!r && scene && !no_run) r = check_target(side, mjcf ? EXPORT_CSV_SIGNATURE : EXPORT_STO_SIGNATURE, err);
    if (r) return r;

    struct export_work *w = calloc(1, sizeof *w); /* the captured run: too large for the stack */
    if (!w) return hs_fail(err, HS_EINTERNAL, "", 0, "export", "out of memory");
    r = export_write(w, file, side, scene, only_case, mjcf, no_run, err);
    free(w);
    return r;
}
