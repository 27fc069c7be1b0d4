/* main.c: the handsim command line. Parses, dispatches, prints fatal errors; the only exit(). */
#include "error.h"
#include "experiment.h"
#include "export.h"
#include "fitpassive.h"
#include "frames.h"
#include "still.h"
#include "view.h"
#include "view_markdown.h"
#include "output.h"
#include "paths.h"
#include "cliopt.h"
#include "plan.h"
#include "scene.h"
#include "sweep.h"
#include "hand.h"
#include "handsim.h"
#include "kin.h"
#include "model.h"
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include "version.h"


/* ---- stopping signals --------------------------------------------------------------------------
 * The command line's own handlers (the library installs none): SIGINT, SIGTERM, SIGHUP and SIGQUIT
 * go to a sweep while it runs its variants (sweep_signal: it stops starting them, forwards the
 * signal and returns 128 + signal); otherwise the active run's staging folder is removed
 * (out_signal_cleanup) and the process exits 128 + signal, as a shell reports a process killed by it
 * (130 SIGINT, 143 SIGTERM, 129 SIGHUP, 131 SIGQUIT). A signal the caller ignores (nohup, background
 * jobs of a non-interactive shell) stays ignored. */
static const int stop_signal[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
#define NSTOP ((int)(sizeof stop_signal / sizeof stop_signal[0]))

static void on_stop_signal(int sig)
{
    if (sweep_signal(sig)) return;
    out_signal_cleanup();
    _exit(128 + sig);
}

static void install_stop_handlers(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < NSTOP; i++) sigaddset(&sa.sa_mask, stop_signal[i]);
    for (int i = 0; i < NSTOP; i++) {
        struct sigaction old;
        if (sigaction(stop_signal[i], NULL, &old) == 0 && old.sa_handler != SIG_IGN)
            sigaction(stop_signal[i], &sa, NULL);
    }
}

static int fail(const struct hs_error *err)
{
    char buf[1400];
    hs_error_format(err, buf, sizeof buf);
    fprintf(stderr, "handsim: %s\n", buf);
    return err->status ? (int)err->status : 1;
}

static void usage(FILE *f)
{
    fprintf(
        f, "usage: handsim COMMAND [options]\n"
           "commands:\n"
           "  run [SCENE] [-o DIR] [--case NAME] [--dt SECONDS] [--frames] [--fps N] [--size WxH]\n"
           "      [--view side|palmar|front] [--wall-limit SECONDS] [--quiet]\n"
           "        run every case of a scene (default: scenes/palmar_dynamic.cfg) into DIR\n"
           "        (default out/<scene name>/): results.tsv, table.md, trajectories, run.cfg\n"
           "  check SCENE      validate a scene without running it; the number of cases its run makes\n"
           "  list             the experiments, and the shipped scenes by names that work from any folder\n"
           "  sweep SWEEP [-o DIR] [--jobs N] [--slurm] [--quiet]   run a parameter sweep (handsim sweep --help)\n"
           "  plan PROFILE PLAN -o DIR [--jobs N] [--slurm] [--quiet]   rank a patient's interventions per task, with\n"
           "        their 5-95%% bands over the uncertain parameters (handsim plan --help)\n"
           "  render SCENE [--case NAME] [--at T] [--view V] [--size WxH] [-o FILE.png]  one picture\n"
           "        (at simulated time T s; without --at, a static case's final posture; default FILE\n"
           "        out/<scene>_<case>_<T>.png or out/<scene>_<case>_final.png)\n"
           "  pose [DOF=ANGLE_DEG ...] [--hand-length-cm L] [--hand-breadth-cm B]\n"
           "        segment endpoints and fingertips (cm, palm frame) at the given joint angles\n"
           "        (DOFs: CMC_flex CMC_add MP_flex IP_flex MCP_flex MCP_add PIP_flex DIP_flex; all 0 by default)\n"
           "  fit-passive DATA -o FILE [--level L] [--dof D] [--rom MIN,MAX]   fit one joint's passive moment law\n"
           "        to a measured loop (CSV time_s, angle_deg, moment_Nm): the row for scenes/hand/passive.tsv\n"
           "        with its residual and uncertainty (handsim fit-passive --help)\n"
           "  export --mjcf FILE | --osim FILE [SCENE [--case NAME]]   the hand as a MuJoCo or OpenSim model\n"
           "        (handsim export --help)\n"
           "  html FILE.md [-o FILE.html]   a Markdown report as one HTML page: contents, charts inline as SVG\n"
           "  --version, --help (also COMMAND --help or COMMAND -h)\n"
           "options take their value as --opt VALUE or --opt=VALUE; a SCENE (or sweep, profile, plan) not found\n"
           "from the current folder is looked for in the data folder (handsim list prints its scenes)\n"
           "exit status: 0 done, 2 bad input (file:line: key: what is wrong), 3 numerical failure, 4 internal\n");
}

/* "WIDTHxHEIGHT" and nothing else ("16x16x" and "640x480 " are not sizes); 0 on success. */
static int parse_size(const char *v, int lo, int hi, int *w, int *h)
{
    int n = -1;
    if (!v || sscanf(v, "%dx%d%n", w, h, &n) != 2 || n < 0 || v[n] != '\0' || v[0] < '0' || v[0] > '9') return -1;
    return *w >= lo && *h >= lo && *w <= hi && *h <= hi ? 0 : -1;
}

/* render -o PATH may replace a PNG image (an earlier still) but nothing else: a typo must not
 * overwrite a document. 0 when PATH is absent or a PNG file. */
static int check_png_target(const char *path, struct hs_error *err)
{
    struct stat st;
    if (lstat(path, &st) != 0) return HS_OK;
    if (!S_ISREG(st.st_mode))
        return hs_fail(err, HS_EINPUT, path, 0, "-o", "exists and is not a file; refusing to replace it");
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    unsigned char head[8] = {0};
    FILE *f = fopen(path, "rb");
    size_t got = f ? fread(head, 1, sizeof head, f) : 0;
    if (f) fclose(f);
    if (got != sizeof head || memcmp(head, sig, sizeof sig) != 0)
        return hs_fail(err, HS_EINPUT, path, 0, "-o", "exists and is not a PNG image; refusing to overwrite it");
    return HS_OK;
}

/* Per-command help: what the command does, every option with its unit, and what it writes. */
static void usage_run(FILE *f)
{
    fprintf(f, "usage: handsim run [SCENE] [options]\n"
               "  Run every case of SCENE (default scenes/palmar_dynamic.cfg) and publish its results in DIR.\n"
               "  -o DIR             output folder (default out/<scene name>/); only a folder handsim published (it\n"
               "                     holds a .handsim stamp) or an empty one is replaced\n"
               "  --case NAME        only this case\n"
               "  --dt SECONDS       time step instead of the scene's time_step_ms\n"
               "  --frames           also PNG frames of the dynamic cases (DIR/frames/<case>/frame_NNNNN.png)\n"
               "  --fps N            frames per simulated second (default the scene's, else 30)\n"
               "  --size WxH         frame size in pixels (default 640x480)\n"
               "  --view side|palmar|front   camera (default: the experiment's view of its contact)\n"
               "  --wall-limit SECONDS       stop a dynamic run that takes longer (exit 3)\n"
               "  --results-only     no trajectories and no frames, whatever the scene asks (sweeps run variants so)\n"
               "  --quiet            no table and no progress on the terminal\n"
               "writes DIR/results.tsv (experiment case quantity value unit), table.md, run.cfg, .handsim and, where\n"
               "time passes, trajectory.csv/.mot/.sto\n"
               "exit status: 0 done, 2 bad input (file:line: key: what is wrong), 3 numerical failure, 4 internal,\n"
               "128 + signal when interrupted\n");
}

static void usage_render(FILE *f)
{
    fprintf(f,
            "usage: handsim render SCENE [--case NAME] [--at T] [--view V] [--size WxH] [--dt SECONDS] [-o FILE.png]\n"
            "  One picture of SCENE: at simulated time T s of a dynamic case, or a static case's final posture\n"
            "  (then --at may be left out). --case picks the case when the scene has several.\n"
            "  -o FILE.png        the picture (default out/<scene>_<case>_<T>.png or out/<scene>_<case>_final.png);\n"
            "                     an existing file is replaced only when it is a PNG\n"
            "  --view side|palmar|front, --size WxH (pixels), --dt SECONDS: as for run\n"
            "exit status: 0 done, 2 bad input, 3 numerical failure, 4 internal\n");
}

static void usage_pose(FILE *f)
{
    fprintf(f, "usage: handsim pose [DOF=ANGLE_DEG ...] [--hand-length-cm L] [--hand-breadth-cm B]\n"
               "  Segment endpoints and fingertips (cm, palm frame: X distal, Y palmar, Z radial) at the given\n"
               "  joint angles (deg, flexion and adduction positive, -180..180); every other DoF at 0.\n"
               "  DOFs: CMC_flex CMC_add MP_flex IP_flex MCP_flex MCP_add PIP_flex DIP_flex\n"
               "  --hand-length-cm L, --hand-breadth-cm B   hand size (default 19 x 9 cm)\n"
               "exit status: 0 done, 2 bad input\n");
}

enum {
    OPT_CASE = 256,
    OPT_DT,
    OPT_FPS,
    OPT_SIZE,
    OPT_VIEW,
    OPT_WALL,
    OPT_FRAMES,
    OPT_RESULTS_ONLY,
    OPT_AT,
    OPT_HAND_LENGTH,
    OPT_HAND_BREADTH,
    OPT_DEG,
    OPT_VIEWER
};

static int cmd_pose(int argc, char **argv)
{
    double q[DOF_COUNT] = {0}, hl = 19, hb = 9;
    struct hs_error err = {0};
    static const struct option lo[] = {{"help", no_argument, 0, 'h'},
                                       {"hand-length-cm", required_argument, 0, OPT_HAND_LENGTH},
                                       {"hand-breadth-cm", required_argument, 0, OPT_HAND_BREADTH},
                                       {"deg", no_argument, 0, OPT_DEG},
                                       {0, 0, 0, 0}};
    struct cli c;
    if (cli_begin(&c, "pose", argc, argv, "h", lo, &err)) return fail(&err);
    int v, r = HS_OK;
    while (!r && (v = cli_next(&c, &err)) != CLI_DONE) {
        if (v == CLI_ERROR) r = HS_EINPUT;
        else if (v == 'h') {
            cli_end(&c);
            usage_pose(stdout);
            return 0;
        } else if (v == OPT_HAND_LENGTH) r = cli_double(c.flag, c.arg, 1, 100, "a hand length", "cm", &hl, &err);
        else if (v == OPT_HAND_BREADTH) r = cli_double(c.flag, c.arg, 1, 100, "a hand breadth", "cm", &hb, &err);
        /* --deg: the DOF=ANGLE words are in degrees, as they always are */
    }
    char **words;
    int nw = r ? 0 : cli_operands(&c, &words);
    for (int i = 0; !r && i < nw; i++) {
        const char *a = words[i], *eq = strchr(a, '=');
        if (!eq) {
            r = hs_fail(&err, HS_EINPUT, "", 0, a, "expected DOF=ANGLE_DEG, e.g. MCP_flex=45 (handsim pose --help)");
            break;
        }
        char name[64];
        snprintf(name, sizeof name, "%.*s", (int)(eq - a), a);
        int d = hs_dof_from_name(name);
        double deg = 0;
        if (d < 0)
            r = hs_fail(&err, HS_EINPUT, "", 0, name,
                        "unknown degree of freedom (CMC_flex CMC_add MP_flex IP_flex "
                        "MCP_flex MCP_add PIP_flex DIP_flex are accepted)");
        else r = cli_double(name, eq + 1, -180, 180, "an angle", "deg", &deg, &err);
        if (!r) q[d] = deg * HS_DEG;
    }
    cli_end(&c);
    if (r) return fail(&err);
    char dir[PATH_MAX];
    hs_data_dir(dir, sizeof dir);
    static struct hand_model m;
    if (model_load_geometry(&m, dir, hl / 100, hb / 100, &err)) return fail(&err);
    struct hand_pose p;
    kin_forward(&m, q, &p);
    printf("# handsim pose: palm frame, cm (X distal, Y palmar, Z radial); hand %.1f x %.1f cm\n", hl, hb);
    printf("# angles (deg):");
    for (int d = 0; d < DOF_COUNT; d++) printf(" %s=%g", hs_dof_name[d], q[d] / HS_DEG);
    printf("\nsegment\tproximal_x\tproximal_y\tproximal_z\tdistal_x\tdistal_y\tdistal_z\tdiameter\n");
    for (int s = 0; s < SEG_COUNT; s++) {
        double dl[3] = {m.seg[s].length_m, 0, 0}, e[3];
        kin_point(&p, s, dl, e);
        const double *o = p.seg[s].origin_m;
        printf("%s\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\n", hs_segment_name[s], 100 * o[0], 100 * o[1], 100 * o[2],
               100 * e[0], 100 * e[1], 100 * e[2], 200 * m.seg[s].radius_m);
    }
    printf("fingertip\tx\ty\tz\n");
    static const char *const dn[DIGIT_COUNT] = {"thumb", "index"};
    for (int d = 0; d < DIGIT_COUNT; d++)
        printf("%s\t%.3f\t%.3f\t%.3f\n", dn[d], 100 * p.tip_m[d][0], 100 * p.tip_m[d][1], 100 * p.tip_m[d][2]);
    return 0;
}


struct run_args {
    const char *scene, *outdir, *only_case, *view, *size;
    double dt_s, fps, wall_s;
    int frames, quiet, results_only, viewer;
};

static const char *const view_help = "side, palmar or front is accepted";

static int check_view(const char *flag, const char *v, struct hs_error *err)
{
    if (strcmp(v, "side") && strcmp(v, "palmar") && strcmp(v, "front"))
        return hs_fail(err, HS_EINPUT, "", 0, flag, "'%s' is not a view: %s", v, view_help);
    return HS_OK;
}

static int check_size(const char *flag, const char *v, int lo, int hi, int *w, int *h, struct hs_error *err)
{
    if (parse_size(v, lo, hi, w, h) != 0)
        return hs_fail(err, HS_EINPUT, "", 0, flag,
                       "'%s' is not WIDTHxHEIGHT: two whole numbers of pixels from %d to %d, "
                       "e.g. 640x480",
                       v, lo, hi);
    return HS_OK;
}

/* 0; 1 (after printing the usage) when they asked for help; -1 with err filled. The values point into
 * argv's strings (the parser copies only the array). */
static int parse_run_args(int argc, char **argv, struct run_args *a, struct hs_error *err)
{
    memset(a, 0, sizeof *a);
    static const struct option lo[] = {{"help", no_argument, 0, 'h'},
                                       {"out", required_argument, 0, 'o'},
                                       {"case", required_argument, 0, OPT_CASE},
                                       {"dt", required_argument, 0, OPT_DT},
                                       {"fps", required_argument, 0, OPT_FPS},
                                       {"wall-limit", required_argument, 0, OPT_WALL},
                                       {"size", required_argument, 0, OPT_SIZE},
                                       {"view", required_argument, 0, OPT_VIEW},
                                       {"frames", no_argument, 0, OPT_FRAMES},
                                       {"viewer", no_argument, 0, OPT_VIEWER},
                                       {"results-only", no_argument, 0, OPT_RESULTS_ONLY},
                                       {"quiet", no_argument, 0, 'q'},
                                       {0, 0, 0, 0}};
    struct cli c;
    if (cli_begin(&c, "run", argc, argv, "ho:q", lo, err)) return err->status;
    int v, r = HS_OK, w, h;
    while (!r && (v = cli_next(&c, err)) != CLI_DONE) {
        switch (v) {
        case CLI_ERROR: r = HS_EINPUT; break;
        case 'h':
            cli_end(&c);
            usage_run(stdout);
            return 1;
        case 'o': a->outdir = c.arg; break;
        case 'q': a->quiet = 1; break;
        case OPT_CASE: a->only_case = c.arg; break;
        case OPT_DT: r = cli_double(c.flag, c.arg, 1e-6, 0.1, "a time step", "s", &a->dt_s, err); break;
        case OPT_FPS:
            r = cli_double(c.flag, c.arg, 0.1, 10000, "a frame rate", "frames per simulated second", &a->fps, err);
            break;
        case OPT_WALL: r = cli_double(c.flag, c.arg, 0.001, 1e7, "a wall-clock limit", "s", &a->wall_s, err); break;
        case OPT_SIZE:
            a->size = c.arg;
            r = check_size(c.flag, c.arg, 16, 8192, &w, &h, err);
            break;
        case OPT_VIEW:
            a->view = c.arg;
            r = check_view(c.flag, c.arg, err);
            break;
        case OPT_FRAMES: a->frames = 1; break;
        case OPT_VIEWER: a->viewer = 1; break;
        case OPT_RESULTS_ONLY: a->results_only = 1; break;
        default: break;
        }
    }
    char **ops;
    int n = r ? 0 : cli_operands(&c, &ops);
    if (n > 1) r = hs_fail(err, HS_EINPUT, "", 0, ops[1], "only one scene per run (handsim run --help)");
    if (n >= 1) a->scene = ops[0];
    cli_end(&c);
    return r ? -1 : 0;
}

static int cmd_run(int argc, char **argv)
{
    struct hs_error err = {0};
    struct run_args a;
    int pr = parse_run_args(argc, argv, &a, &err);
    if (pr) return pr > 0 ? 0 : fail(&err);
    char dir[PATH_MAX], scene_path[PATH_MAX + 64];
    hs_data_dir(dir, sizeof dir);
    if (a.scene) hs_find_data_file(a.scene, scene_path, sizeof scene_path);
    else snprintf(scene_path, sizeof scene_path, "%s/scenes/palmar_dynamic.cfg", dir);
    static struct scene sc;
    if (scene_load(scene_path, dir, &sc, &err)) {
        scene_free(&sc);
        return fail(&err);
    }
    if (a.results_only) sc.want_trajectory = 0, sc.want_frames = 0; /* what sweeps ask of their variants */
    char outdir[PATH_MAX + 80];
    if (a.outdir) snprintf(outdir, sizeof outdir, "%s", a.outdir);
    else snprintf(outdir, sizeof outdir, "out/%s", sc.name);
    struct out *o = out_begin(outdir, sc.experiment, &err);
    if (!o) {
        scene_free(&sc);
        return fail(&err);
    }
    char *text = scene_resolved_text(&sc);
    int r = out_record(o, text ? text : "", HANDSIM_VERSION, HANDSIM_GITREV, &err);
    free(text);
    struct run_opts opt = {.only_case = a.only_case, .dt_s = a.dt_s, .quiet = a.quiet, .wall_limit_s = a.wall_s};
    opt.frames.at_s = -1;
    if (!r && (a.frames || sc.want_frames)) {
        int w = sc.frame_w, h = sc.frame_h;
        if (a.size && parse_size(a.size, 16, 8192, &w, &h) != 0)
            r = hs_fail(&err, HS_EINPUT, "", 0, "--size", "'%s' is not WIDTHxHEIGHT (16..8192)", a.size);
        char msg[256] = "";
        int fr = r ? 0
                   : frames_hook_create(&opt.frames, o, w, h, a.view, a.fps > 0 ? a.fps : sc.fps, &sc, msg, sizeof msg);
        if (fr) r = hs_fail(&err, fr == FRAMES_NO_RENDERER ? HS_EINPUT : HS_EINTERNAL, "", 0, "--frames", "%s", msg);
    }
    /* the frame hook as it is (frames or none), wrapped by the view's recorder */
    struct frame_hook frames = opt.frames;
    struct view *vw = NULL;
    if (!r && a.viewer && a.results_only)
        r = hs_fail(&err, HS_EINPUT, "", 0, "--viewer", "draws the trajectory, which --results-only leaves out");
    if (!r && a.viewer) {
        int w = sc.frame_w, h = sc.frame_h;
        if (a.size) parse_size(a.size, 16, 8192, &w, &h);
        vw = view_create(&opt.frames, o, &sc, a.view, a.fps > 0 ? a.fps : sc.fps, w, h, &err);
        if (!vw) r = err.status ? (int)err.status : HS_EINTERNAL;
    }
    if (!r) r = experiment_run(&sc, &opt, o, &err);
    char version[128];
    snprintf(version, sizeof version, "handsim %s (git %s)", HANDSIM_VERSION, HANDSIM_GITREV);
    if (!r && vw) r = view_finish(vw, version, &err);
    view_destroy(vw);
    frames_hook_destroy(&frames);
    if (r) {
        out_abort(o);
        scene_free(&sc);
        return fail(&err);
    }
    if (!a.quiet) out_print_table(o, stdout);
    r = out_commit(o, &err);
    scene_free(&sc);
    if (r) return fail(&err);
    if (!a.quiet) fprintf(stderr, "handsim: wrote %s/\n", outdir);
    return 0;
}

/* The options of a command that has only -h/--help; its operands into *ops. 0; 1 after the usage; -1 with
 * err filled. */
static int parse_help_only(const char *cmd, int argc, char **argv, void (*help)(FILE *), struct cli *c, char ***ops,
                           int *nops, struct hs_error *err)
{
    static const struct option lo[] = {{"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    if (cli_begin(c, cmd, argc, argv, "h", lo, err)) return -1;
    int v;
    while ((v = cli_next(c, err)) != CLI_DONE) {
        if (v == CLI_ERROR) {
            cli_end(c);
            return -1;
        }
        if (v == 'h') {
            cli_end(c);
            help(stdout);
            return 1;
        }
    }
    *nops = cli_operands(c, ops);
    return 0;
}

static void usage_check(FILE *f)
{
    fprintf(f, "usage: handsim check SCENE\n"
               "  Read SCENE as a run would (every key, every model) without running it; print the experiment and\n"
               "  the number of cases the run makes. SCENE not found from here is looked for in the data folder\n"
               "  (handsim list prints those names).\n"
               "exit status: 0 valid, 2 bad input (file:line: key: what is wrong)\n");
}

/* check goes through the public interface (include/handsim.h), as a program linked with the library
 * would: the same reading a run does before its first step, the same message and exit status. The
 * count of cases is the run's (lateral_pinch makes 12 from its fusion angles; the interface counts
 * the scene's cases list), read once more through the experiment's reader. */
static int cmd_check(int argc, char **argv)
{
    struct hs_error err = {0};
    struct cli c;
    char **ops;
    int nops = 0, pr = parse_help_only("check", argc, argv, usage_check, &c, &ops, &nops, &err);
    if (pr) return pr > 0 ? 0 : fail(&err);
    char path[PATH_MAX + 64];
    if (nops == 1) hs_find_data_file(ops[0], path, sizeof path);
    const char *name = nops == 1 ? ops[0] : NULL;
    cli_end(&c);
    if (!name) {
        usage_check(stderr);
        return 2;
    }
    hs_scene *sc = hs_scene_load(path);
    int r = sc ? hs_scene_check(sc) : hs_error_status();
    if (r) {
        fprintf(stderr, "handsim: %s\n", hs_error_message());
        hs_scene_free(sc);
        return r;
    }
    const char *experiment = hs_scene_experiment(sc);
    char data[PATH_MAX];
    hs_data_dir(data, sizeof data);
    static struct scene full;
    struct run_opts opt = {0};
    int n = 0;
    r = scene_load(path, data, &full, &err);
    if (!r) r = experiment_check_cases(&full, &opt, &n, &err);
    scene_free(&full);
    if (r) {
        hs_scene_free(sc);
        return fail(&err);
    }
    printf("%s: ok (%s, %d case%s)\n", name, experiment, n, n == 1 ? "" : "s");
    hs_scene_free(sc);
    return 0;
}

static int cmd_render(int argc, char **argv)
{
    struct hs_error err = {0};
    struct still_request rq = {.at_s = -1, .width = 0, .height = 0};
    const char *png = NULL, *size = NULL;
    static const struct option lo[] = {{"help", no_argument, 0, 'h'},
                                       {"out", required_argument, 0, 'o'},
                                       {"case", required_argument, 0, OPT_CASE},
                                       {"at", required_argument, 0, OPT_AT},
                                       {"dt", required_argument, 0, OPT_DT},
                                       {"size", required_argument, 0, OPT_SIZE},
                                       {"view", required_argument, 0, OPT_VIEW},
                                       {"quiet", no_argument, 0, 'q'},
                                       {0, 0, 0, 0}};
    struct cli c;
    if (cli_begin(&c, "render", argc, argv, "ho:q", lo, &err)) return fail(&err);
    int v, r = HS_OK;
    while (!r && (v = cli_next(&c, &err)) != CLI_DONE) {
        switch (v) {
        case CLI_ERROR: r = HS_EINPUT; break;
        case 'h':
            cli_end(&c);
            usage_render(stdout);
            return 0;
        case 'o': png = c.arg; break;
        case 'q': rq.quiet = 1; break;
        case OPT_CASE: rq.only_case = c.arg; break;
        case OPT_AT: r = cli_double(c.flag, c.arg, 0, 1e6, "a simulated time", "s", &rq.at_s, &err); break;
        case OPT_DT: r = cli_double(c.flag, c.arg, 1e-6, 0.1, "a time step", "s", &rq.dt_s, &err); break;
        case OPT_SIZE:
            size = c.arg;
            r = check_size(c.flag, c.arg, 16, 4096, &rq.width, &rq.height, &err);
            break;
        case OPT_VIEW:
            rq.view = c.arg;
            r = check_view(c.flag, c.arg, &err);
            break;
        default: break;
        }
    }
    char **ops;
    int nops = r ? 0 : cli_operands(&c, &ops);
    char scene[PATH_MAX + 64] = "";
    if (nops > 1) r = hs_fail(&err, HS_EINPUT, "", 0, ops[1], "only one scene per render (handsim render --help)");
    else if (nops == 1) hs_find_data_file(ops[0], scene, sizeof scene);
    else if (!r) r = hs_fail(&err, HS_EINPUT, "", 0, "render", "needs a SCENE (handsim render --help)");
    cli_end(&c);
    if (r) return fail(&err);
    char dir[PATH_MAX];
    hs_data_dir(dir, sizeof dir);
    static struct scene sc;
    if (scene_load(scene, dir, &sc, &err)) {
        scene_free(&sc);
        return fail(&err);
    }
    if (!size) rq.width = sc.frame_w, rq.height = sc.frame_h;
    const char *cn = rq.only_case ? rq.only_case : sc.ncases == 1 ? sc.case_name[0] : NULL;
    char path[PATH_MAX + 200];
    if (png) snprintf(path, sizeof path, "%s", png);
    else if (rq.at_s >= 0)
        snprintf(path, sizeof path, "out/%s%s%s_%g.png", sc.name, cn ? "_" : "", cn ? cn : "", rq.at_s);
    else snprintf(path, sizeof path, "out/%s%s%s_final.png", sc.name, cn ? "_" : "", cn ? cn : "");
    r = check_png_target(path, &err);
    if (!r) r = frames_still(&sc, &rq, path, &err);
    scene_free(&sc);
    if (r) return fail(&err);
    if (!rq.quiet) fprintf(stderr, "handsim: wrote %s\n", path);
    return 0;
}

static void usage_list(FILE *f)
{
    fprintf(f, "usage: handsim list\n"
               "  The experiments, and the scenes of the data folder by the names run, check and render accept from\n"
               "  any folder (scenes/NAME.cfg: found there when no such file is beside you).\n");
}

static int cmd_list(int argc, char **argv)
{
    struct hs_error err = {0};
    struct cli c;
    char **ops;
    int nops = 0, pr = parse_help_only("list", argc, argv, usage_list, &c, &ops, &nops, &err);
    if (pr) return pr > 0 ? 0 : fail(&err);
    cli_end(&c);
    if (nops) {
        hs_fail(&err, HS_EINPUT, "", 0, "list", "takes no arguments (handsim list --help)");
        return fail(&err);
    }
    printf("experiments:\n");
    for (int i = 0; experiment_names[i]; i++)
        printf("  %-15s %s\n", experiment_names[i], experiment_describe(experiment_names[i]));
    char dir[PATH_MAX], sd[PATH_MAX + 16];
    hs_data_dir(dir, sizeof dir);
    snprintf(sd, sizeof sd, "%s/scenes", dir);
    DIR *d = opendir(sd);
    if (!d) return 0;
    printf("scenes (in %s; run them by these names from any folder):\n", sd);
    struct dirent *e;
    char names[256][256];
    int n = 0;
    while ((e = readdir(d)) && n < 256) {
        size_t L = strlen(e->d_name);
        if (L > 4 && strcmp(e->d_name + L - 4, ".cfg") == 0) snprintf(names[n++], 256, "%s", e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], (int (*)(const void *, const void *))strcmp);
    for (int i = 0; i < n; i++) printf("  scenes/%s\n", names[i]);
    return 0;
}

int main(int argc, char **argv)
{
    install_stop_handlers();
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("handsim %s (git %s)\n", HANDSIM_VERSION, HANDSIM_GITREV);
        return 0;
    }
    if (strcmp(argv[1], "pose") == 0) return cmd_pose(argc - 2, argv + 2);
    if (strcmp(argv[1], "run") == 0) return cmd_run(argc - 2, argv + 2);
    if (strcmp(argv[1], "check") == 0) return cmd_check(argc - 2, argv + 2);
    if (strcmp(argv[1], "list") == 0) return cmd_list(argc - 2, argv + 2);
    if (strcmp(argv[1], "sweep") == 0) return sweep_main(argc - 2, argv + 2);
    if (strcmp(argv[1], "plan") == 0) return plan_main(argc - 2, argv + 2, HANDSIM_VERSION, HANDSIM_GITREV);
    if (strcmp(argv[1], "render") == 0) return cmd_render(argc - 2, argv + 2);
    if (strcmp(argv[1], "export") == 0) {
        struct hs_error err = {0};
        return export_main(argc - 2, argv + 2, &err) ? fail(&err) : 0;
    }
    if (strcmp(argv[1], "html") == 0) {
        struct hs_error err = {0};
        return view_html_main(argc - 2, argv + 2, &err) ? fail(&err) : 0;
    }
    if (strcmp(argv[1], "fit-passive") == 0) {
        struct hs_error err = {0};
        return fitpassive_main(argc - 2, argv + 2, &err) ? fail(&err) : 0;
    }
    fprintf(stderr, "handsim: unknown command '%s' (handsim --help lists them)\n", argv[1]);
    return 2;
}
