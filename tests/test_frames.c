/* test_frames.c: the --frames hook and what a frame shows (render/frames.c, render/present.c): the view
 * and captions an experiment's picture (src/study/picture.h) hands over, the target ghost, every scene's
 * frames, handsim render's stills and scripts/render-all. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "drawlist.h"
#include "experiment.h"
#include "overlay.h"
#include "picture.h"
#include "present.h"
#include "text.h"
#include "frames.h"
#include "still.h"
#include "kin.h"
#include "model.h"
#include "render.h"
#include "scene.h"
#include "sim.h"
#include "snapfill.h"
#include "render_fixture.h"

/* Render a snapshot of sim in pick mode with the view the experiment picks, and return which part
 * drew the pixel where the thumb distal pad's contact point projects. */
struct pick_probe {
    const struct scene *sc;
    int part, drawn_parts[SNAP_PART_COUNT];
    double pinch_N;
    double gap_m, along; /* the contact point from the nearest drawn index phalanx's surface, and where along it */
    double depth_m;      /* the thumb pad's depth into the surface */
    int called;
    int pictures, picture_first; /* picture callbacks, and whether the first came before any frame */
    char view[16];               /* the view the experiment handed over (present_view of its descriptor) */
};

static void probe_picture(void *ctx, const struct picture *pic)
{
    struct pick_probe *pp = ctx;
    if (pp->pictures++ == 0) pp->picture_first = pp->called == 0;
    snprintf(pp->view, sizeof pp->view, "%s", present_view(pp->sc, &pic->desc));
}

static int probe_frame(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    (void)case_name;
    (void)index;
    struct pick_probe *pp = ctx;
    static struct snapshot snap;
    snapshot_fill(&snap, sim->m, &sim->env, &sim->s, "");
    struct render_opts o = opts_for(pp->view, 640, 480);
    o.pick = 1;
    struct renderer *r = renderer_create(640, 480, err, n);
    if (!r) return -1;
    uint8_t *img = draw(r, &snap, &o);
    double x, y;
    pp->part = -2;
    if (render_project(&o, &snap, sim->s.pad_point_m[PAD_TDP], &x, &y) == 0)
        pp->part = render_part_at(img, 640, 480, (int)x, (int)y);
    for (int i = 0; i < 640 * 480; i++) {
        int p = render_part_at(img, 640, 480, i % 640, i / 640);
        if (p >= 0) pp->drawn_parts[p]++;
    }
    pp->pinch_N = sim->s.pad_normal_N[PAD_TDP];
    /* the index phalanx nearest the contact point: how far the point is from its surface */
    pp->gap_m = 1e9;
    for (int i = 0; i < snap.ncapsules; i++) {
        const struct snap_capsule *c = &snap.capsules[i];
        if (c->part != SNAP_PART_INDEX) continue;
        const double *cp = sim->s.pad_point_m[PAD_TDP];
        double d[3], e[3], dd = 0, de = 0;
        for (int k = 0; k < 3; k++)
            d[k] = c->p1[k] - c->p0[k], e[k] = cp[k] - c->p0[k], dd += d[k] * d[k], de += d[k] * e[k];
        double t = de / dd, dist2 = 0;
        double along = t;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        for (int k = 0; k < 3; k++) dist2 += (e[k] - t * d[k]) * (e[k] - t * d[k]);
        double gap = sqrt(dist2) - (c->radius_m + t * (c->radius1_m - c->radius_m));
        if (fabs(gap) < fabs(pp->gap_m)) pp->gap_m = gap, pp->along = along;
    }
    pp->depth_m = sim->s.pad_depth_m[PAD_TDP];
    pp->called++;
    free(img);
    renderer_destroy(r);
    return 0;
}

/* The lateral pinch's default view shows the contact: the thumb distal pad's contact point, projected,
 * lands on a pixel drawn by the thumb or the index (not occluded by another body, no plane in
 * front of it), and the index finger is in the picture, drawn where the model's surface is: the
 * contact point lies on the surface of an index phalanx (within the pad's depth), although the
 * simulated index, unactuated and out of the contact, is elsewhere. The view is the one the run hands
 * the hook's picture callback (once, before the frame), which is its descriptor's: palmar. */
static void test_lateral_view_contact(void **state)
{
    (void)state;
    static struct scene sc;
    struct hs_error err = {0};
    assert_int_equal(scene_load("scenes/lateral_pinch.cfg", ".", &sc, &err), 0);
    assert_string_equal(present_view(&sc, picture_desc_of(sc.experiment)), "palmar");
    struct pick_probe pp = {.sc = &sc};
    struct run_opts opt;
    char dir[128];
    struct out *o = begin_run(&sc, "lateral", 0, &opt, dir);
    opt.only_case = "optimized";
    opt.frames.frame = probe_frame;
    opt.frames.ctx = &pp;
    opt.frames.picture = probe_picture;
    opt.frames.picture_ctx = &pp;
    opt.frames.at_s = 1.4; /* settled (settle_s 1.5) */
    assert_int_equal(experiment_run(&sc, &opt, o, &err), 0);
    out_abort(o);
    assert_int_equal(pp.called, 1);
    assert_int_equal(pp.pictures, 1); /* handed once, before the frame, the view drawn above */
    assert_true(pp.picture_first);
    assert_string_equal(pp.view, "palmar");
    assert_true(pp.pinch_N > 1.0); /* the pad presses: there is a contact to show */
    if (pp.part != SNAP_PART_THUMB && pp.part != SNAP_PART_INDEX)
        fail_msg("the contact point's pixel is drawn by part %d, not the thumb or the index", pp.part);
    assert_true(pp.drawn_parts[SNAP_PART_INDEX] > 2000); /* the index finger is visible */
    assert_true(pp.drawn_parts[SNAP_PART_THUMB] > 2000);
    assert_int_equal(pp.drawn_parts[SNAP_PART_OBJECT], 0); /* no plane standing in for the index */
    /* within the pad's depth into the surface, plus 1.5 mm: the middle phalanx is that much thinner than
     * the proximal one whose radial side the surface is */
    if (!(fabs(pp.gap_m) < pp.depth_m + 0.0015))
        fail_msg("the contact point is %.1f mm from the drawn index's surface (at %.2f of its phalanx; depth %.1f mm)",
                 1000 * pp.gap_m, pp.along, 1000 * pp.depth_m);
    scene_free(&sc);
}

/* Every scene's frames render: each scene's first case (or its only run) through the real frame hook
 * at 160x120, stopped after its first picture (the hook's error ends the run early, and is checked to
 * be ours). Scenes whose experiment draws no posture (isometric, sensitivity) call no hook. */
struct first_frame {
    struct frame_hook real;
    int pictures;
};

static int first_frame_only(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    struct first_frame *ff = ctx;
    if (ff->real.frame(ff->real.ctx, sim, case_name, index, err, n) != 0) return -1;
    ff->pictures++;
    snprintf(err, n, "test: enough");
    return -1;
}

static void test_every_scene_renders(void **state)
{
    (void)state;
    FILE *ls = popen("ls scenes/*.cfg", "r");
    assert_non_null(ls);
    char path[256];
    int scenes = 0, drawn = 0;
    while (fgets(path, sizeof path, ls)) {
        path[strcspn(path, "\n")] = '\0';
        static struct scene sc;
        struct hs_error err = {0};
        if (scene_load(path, ".", &sc, &err) != 0) fail_msg("%s: %s", path, err.msg);
        scenes++;
        char dir[128], msg[256] = "";
        struct run_opts opt;
        struct out *o = begin_run(&sc, "scene", scenes, &opt, dir);
        opt.only_case = sc.ncases > 0                                 ? sc.case_name[0]
                        : strcmp(sc.experiment, "lateral_pinch") == 0 ? "optimized"
                                                                      : NULL;
        struct first_frame ff = {{0}, 0};
        assert_int_equal(frames_hook_create(&ff.real, o, 160, 120, NULL, sc.fps, &sc, msg, sizeof msg), 0);
        opt.frames = ff.real;
        opt.frames.frame = first_frame_only;
        opt.frames.ctx = &ff;
        int rc = experiment_run(&sc, &opt, o, &err);
        frames_hook_destroy(&ff.real);
        out_abort(o);
        int draws = strcmp(sc.experiment, "isometric") != 0 && strcmp(sc.experiment, "sensitivity") != 0;
        if (draws) {
            if (ff.pictures != 1 || rc == 0 || !strstr(err.msg, "test: enough"))
                fail_msg("%s: %d pictures, status %d: %s", path, ff.pictures, rc, err.msg);
            drawn++;
        } else if (rc != 0 || ff.pictures != 0) {
            fail_msg("%s: status %d, %d pictures: %s", path, rc, ff.pictures, err.msg);
        }
        scene_free(&sc);
    }
    pclose(ls);
    assert_true(scenes >= 10 && drawn >= 8);
}

/* handsim render on a static experiment: --case alone gives the case's final posture; with --at the
 * frame of the confirming dynamic run at that time (one picture, not two); a dynamic experiment
 * without --at is an input error that says to give the time. */
static void test_still_requests(void **state)
{
    (void)state;
    static struct scene sc;
    struct hs_error err = {0};
    char png[128];
    snprintf(png, sizeof png, "/tmp/handsim_test_still_%ld/f.png", (long)getpid());
    assert_int_equal(scene_load("scenes/finger.cfg", ".", &sc, &err), 0);
    struct still_request rq = {.only_case = "3", .at_s = -1, .width = 96, .height = 72, .quiet = 1};
    for (int k = 0; k < 2; k++) {
        rq.at_s = k ? 1.0 : -1;
        remove(png);
        if (frames_still(&sc, &rq, png, &err) != 0) fail_msg("at %g: %s", rq.at_s, err.msg);
        int w, h;
        uint8_t *img;
        read_png(png, &w, &h, &img);
        assert_int_equal(w, 96);
        assert_int_equal(h, 72);
        free(img);
    }
    scene_free(&sc);
    assert_int_equal(scene_load("scenes/flex_demo.cfg", ".", &sc, &err), 0);
    rq.only_case = NULL;
    rq.at_s = -1;
    assert_int_equal(frames_still(&sc, &rq, png, &err), HS_EINPUT);
    assert_non_null(strstr(err.msg, "--at T"));
    scene_free(&sc);
    char cmd[200];
    snprintf(cmd, sizeof cmd, "rm -rf /tmp/handsim_test_still_%ld", (long)getpid());
    assert_int_equal(system(cmd), 0);
}

/* scripts/render-all on two short scenes (copies of flex_demo and darling_cole cut to 0.2 s, at
 * 96x72 px), between a scene that does not check and one whose run fails, reports both failures and
 * exits 1 after making an MP4 and a contact sheet for each good one, the sheet tiling the frames 4 per row with
 * 4 px between them (ffmpeg's tile: 4 * 96 + 3 * 4 px wide), the MP4 H.264 (ffprobe); and refuses to replace a
 * case folder holding a user's file. Skipped-by-success when ffmpeg is missing (the script needs it). */
static void test_render_all(void **state)
{
    (void)state;
    if (system("command -v ffmpeg >/dev/null 2>&1") != 0) {
        fprintf(stderr, "test_render_all: ffmpeg missing, not run\n");
        return;
    }
    char dir[64], cmd[2400], path[300];
    const char *bin = getenv("HANDSIM") && getenv("HANDSIM")[0] ? getenv("HANDSIM") : "./build/handsim";
    if (strlen(bin) > 200) fail_msg("$HANDSIM too long");
    snprintf(dir, sizeof dir, "/tmp/handsim_test_render_all_%ld", (long)getpid());
    snprintf(cmd, sizeof cmd,
             "set -e; rm -rf %s; mkdir -p %s/scenes; ln -s \"$PWD/scenes/hand\" %s/scenes/hand; "
             "sed 's/^duration_s = .*/duration_s = 0.2;/' scenes/flex_demo.cfg > %s/scenes/short_flex.cfg; "
             "sed 's/^duration_s = .*/duration_s = 0.2;/' scenes/darling_cole.cfg > %s/scenes/short_dc.cfg; "
             "echo 'experiment = \"no_such\";' > %s/scenes/bad.cfg; "
             "sed 's/^duration_s = .*/duration_s = 0.2; wall_limit_s = 0.000001;/' scenes/flex_demo.cfg > "
             "%s/scenes/slow.cfg; "
             "set +e; HANDSIM=%s OUT=%s/out SIZE=96x72 FPS=60 JOBS=2 bash scripts/render-all "
             "%s/scenes/bad.cfg %s/scenes/short_flex.cfg %s/scenes/slow.cfg %s/scenes/short_dc.cfg > %s/log 2>&1; "
             "echo $? > %s/status",
             dir, dir, dir, dir, dir, dir, dir, bin, dir, dir, dir, dir, dir, dir, dir);
    assert_int_equal(system(cmd), 0);
    /* two failures (a scene that does not check, a run that fails): both reported with their cause,
     * the other scenes done, and the status 1 only at the end */
    snprintf(cmd, sizeof cmd,
             "grep -q '^1$' %s/status && grep -q 'bad.cfg: does not check: .*no_such' %s/log && "
             "grep -q 'slow: handsim run failed: .*wall-clock' %s/log && grep -q '2 failures' %s/log",
             dir, dir, dir, dir);
    if (system(cmd) != 0) {
        snprintf(cmd, sizeof cmd, "cat %s/log %s/status >&2", dir, dir);
        assert_int_equal(system(cmd), 0);
        fail_msg("render-all did not report the two failures as expected");
    }
    static const char *const names[2][2] = {{"short_flex", "short_flex"}, {"short_dc", "short_dc"}};
    for (int i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "%s/out/%s/%s.mp4", dir, names[i][0], names[i][1]);
        FILE *mp4 = fopen(path, "rb");
        if (!mp4) fail_msg("no %s", path);
        fseek(mp4, 0, SEEK_END);
        assert_true(ftell(mp4) > 1000);
        fclose(mp4);
        /* H.264 in yuv420p at the frames' size (96 x 72, even): what browsers and presentation programs
         * play; ffprobe reads the stream, not the script's intent (Debian's ffmpeg has libx264) */
        snprintf(cmd, sizeof cmd,
                 "ffprobe -v error -select_streams v:0 -show_entries stream=codec_name,pix_fmt,width,height "
                 "-of default=noprint_wrappers=1 '%s' > %s/probe 2>&1",
                 path, dir);
        assert_int_equal(system(cmd), 0);
        snprintf(cmd, sizeof cmd,
                 "grep -qx codec_name=h264 %s/probe && grep -qx pix_fmt=yuv420p %s/probe && "
                 "grep -qx width=96 %s/probe && grep -qx height=72 %s/probe",
                 dir, dir, dir, dir);
        if (system(cmd) != 0) {
            snprintf(cmd, sizeof cmd, "cat %s/probe >&2", dir);
            assert_int_equal(system(cmd), 0);
            fail_msg("%s is not H.264 yuv420p 96x72", path);
        }
        snprintf(path, sizeof path, "%s/out/%s/%s/frame_00000.png", dir, names[i][0], names[i][1]);
        assert_int_equal(access(path, F_OK), 0); /* frame 0 is t = 0 */
        snprintf(path, sizeof path, "%s/out/%s/%s_sheet.png", dir, names[i][0], names[i][1]);
        int w, h;
        uint8_t *img;
        read_png(path, &w, &h, &img);
        free(img);
        /* 0.2 s at 60 frames/s: 13 frames; every 2nd (13 / 12 rounded up) picked: 7, 4 per row */
        assert_int_equal(w, 4 * 96 + 3 * 4);
        assert_int_equal(h, 2 * 72 + 1 * 4);
    }
    /* render-all replaces only what it wrote: a user's note in a case folder is kept and that case
     * refused (exit 1); without it the rerun replaces its own folder (exit 0) */
    snprintf(cmd, sizeof cmd,
             "echo mine > %s/out/short_flex/short_flex/notes.txt; HANDSIM=%s OUT=%s/out SIZE=96x72 FPS=60 JOBS=2 "
             "bash scripts/render-all %s/scenes/short_flex.cfg > %s/log2 2>&1; echo $? > %s/status2; "
             "grep -qx mine %s/out/short_flex/short_flex/notes.txt && grep -q '^1$' %s/status2 && "
             "grep -q 'not render-all' %s/log2",
             dir, bin, dir, dir, dir, dir, dir, dir, dir);
    assert_int_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd,
             "rm %s/out/short_flex/short_flex/notes.txt; HANDSIM=%s OUT=%s/out SIZE=96x72 FPS=60 JOBS=2 "
             "bash scripts/render-all %s/scenes/short_flex.cfg > %s/log2 2>&1",
             dir, bin, dir, dir, dir);
    assert_int_equal(system(cmd), 0);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* Captions give each experiment's headline figure from the state, and nothing it does not have:
 * the palmar grasp's grip (the index pads' normal forces: 1 + 2 + 3 N) and how far the cylinder has
 * moved (3, 4, 0 mm: 5.0 mm), the lateral pinch's thumb-pad force, the finger's angles against its
 * case's target_deg (case 7: MCP 90, PIP 0, DIP 0), and no grip where there is no object. */
static void test_captions(void **state)
{
    (void)state;
    static const char *const SCENES[] = {"scenes/palmar_dynamic.cfg", "scenes/lateral_pinch.cfg", "scenes/finger.cfg",
                                         "scenes/flex_demo.cfg"};
    static const char *const CASES[] = {"4", NULL, "7", NULL};
    static const char *const WANT[] = {
        "palmar_dynamic  case 4  t = 0.250 s  grip 6.00 N  cylinder moved 5.0 mm",
        "lateral_pinch  t = 0.250 s  pinch force 7.50 N",
        "finger  case 7  t = 0.250 s  MCP 45.0\xC2\xB0  PIP 0.0\xC2\xB0  DIP 0.0\xC2\xB0  "
        "(target 90\xC2\xB0/0\xC2\xB0/0\xC2\xB0)",
        "flex_demo  final posture  MCP 45.0\xC2\xB0  PIP 0.0\xC2\xB0  DIP 0.0\xC2\xB0"};
    const struct hand_model *m = load_model();
    for (int i = 0; i < 4; i++) {
        static struct scene sc;
        struct hs_error err = {0};
        assert_int_equal(scene_load(SCENES[i], ".", &sc, &err), 0);
        struct environment env;
        memset(&env, 0, sizeof env);
        if (sc.ncases > 0) assert_int_equal(scene_case_object(&sc, 0, &env, &err), 0);
        else env = sc.object;
        static struct sim sim;
        double q[DOF_COUNT] = {0};
        q[DOF_MCP_FLEX] = 45 * HS_DEG;
        assert_int_equal(sim_init(&sim, m, &env, q, NULL, &err), 0);
        sim.s.t_s = 0.25;
        sim.s.pad_normal_N[PAD_IPP] = 1, sim.s.pad_normal_N[PAD_IMP] = 2, sim.s.pad_normal_N[PAD_IDP] = 3;
        sim.s.pad_normal_N[PAD_TDP] = 7.5;
        for (int k = 0; k < 3; k++) sim.s.obj.centre_m[k] = env.centre_m[k] + (k == 0 ? 0.003 : k == 1 ? 0.004 : 0);
        char cap[256];
        static struct picture pic;
        struct run_opts opt = {.quiet = 1};
        assert_int_equal(experiment_picture(&sc, &opt, &pic, &err), 0);
        present_caption(&sc, &pic, CASES[i], &sim, i == 3 ? 0 : 1, cap, sizeof cap);
        assert_string_equal(cap, WANT[i]);
        sim_free(&sim);
        scene_free(&sc);
    }
}

/* The number of the first frame file docs/outputs.md names (frame_NNNNN.png), -1 when it names none. */
static int doc_first_frame(void)
{
    FILE *f = fopen("docs/outputs.md", "r");
    assert_non_null(f);
    char line[1024];
    int first = -1;
    while (first < 0 && fgets(line, sizeof line, f)) {
        const char *p = strstr(line, "frame_");
        if (p && sscanf(p, "frame_%5d.png", &first) != 1) first = -1;
    }
    fclose(f);
    return first;
}

/* The --frames path end to end in process: scenes/flex_demo.cfg at 4 frames per second and 96x64 px
 * writes frames/frame_00000.png (t = 0), frame_00001.png ..., each a PNG of that size; in at_s mode exactly
 * one frame. The first frame is the one docs/outputs.md names first ("### frames"). */
static void test_frames_hook_pngs(void **state)
{
    (void)state;
    char dir[128], path[600], msg[256] = "";
    static struct scene sc;
    struct hs_error err = {0};
    assert_int_equal(scene_load("scenes/flex_demo.cfg", ".", &sc, &err), 0);
    for (int mode = 0; mode < 2; mode++) {
        struct run_opts opt;
        struct out *o = begin_run(&sc, "frames", mode, &opt, dir);
        assert_int_equal(frames_hook_create(&opt.frames, o, 96, 64, "side", 4.0, &sc, msg, sizeof msg), 0);
        assert_true(opt.frames.at_s < 0); /* frames at fps unless asked otherwise */
        if (mode == 1) opt.frames.at_s = 0.7;
        int rc = experiment_run(&sc, &opt, o, &err);
        frames_hook_destroy(&opt.frames);
        assert_int_equal(rc, 0);
        assert_int_equal(out_commit(o, &err), 0);
        int n = 0;
        for (int i = 0; i < 100; i++) { /* frame_00000.png is t = 0 */
            snprintf(path, sizeof path, "%s/frames/frame_%05d.png", dir, i);
            if (access(path, F_OK) != 0) break;
            int w, h;
            uint8_t *img;
            read_png(path, &w, &h, &img);
            assert_int_equal(w, 96);
            assert_int_equal(h, 64);
            int ink = 0;
            for (int j = 0; j < w * h; j++) ink += !is_background(img + 4 * j);
            assert_true(ink > 100); /* the hand is in the picture */
            free(img);
            n++;
            remove(path);
        }
        /* flex_demo lasts 1.5 s: frames at 0, 0.25, ..., 1.5 s; one frame in at_s mode */
        assert_int_equal(n, mode == 0 ? 7 : 1);
        if (mode == 0) assert_int_equal(doc_first_frame(), 0); /* the doc's numbering is this one's */
        char cmd[400];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        assert_int_equal(system(cmd), 0);
    }
    scene_free(&sc);
}

/* ---- an experiment's picture handed to the hook (src/study/picture.h) ---------------------------- */

/* A made-up experiment (no row in picture.c, not in the registry) gets the default: the side view and
 * no figure; every row of picture.c names an experiment of the registry, once. */
static void test_picture_default_and_rows(void **state)
{
    (void)state;
    assert_ptr_equal(picture_desc_of("made_up_squeeze"), &picture_default);
    static struct picture pic;
    memset(&pic, 0x5a, sizeof pic);
    picture_fill("made_up_squeeze", NULL, &pic);
    assert_string_equal(pic.desc.view, "side");
    assert_int_equal(pic.desc.nfigures, 0);
    assert_int_equal(pic.ntargets, 0);
    int rows = 0;
    for (const char *e; (e = picture_row(rows)); rows++) {
        if (!experiment_describe(e)) fail_msg("picture.c's row %d names '%s', which is no experiment", rows, e);
        assert_ptr_not_equal(picture_desc_of(e), &picture_default);
        for (int j = 0; j < rows; j++) assert_string_not_equal(picture_row(j), e);
    }
    assert_true(rows >= 6);
}

/* Draw sim through a real frame hook of scene sc (handed pic first when pic is not NULL) and return the
 * PNG it wrote, read back (w x h RGBA). */
static uint8_t *hook_frame(const struct scene *sc, const struct picture *pic, const struct sim *sim, int n, int w,
                           int h)
{
    char dir[128], msg[256] = "", path[300];
    struct run_opts opt;
    struct hs_error err = {0};
    struct out *o = begin_run(sc, "picture", n, &opt, dir);
    assert_int_equal(frames_hook_create(&opt.frames, o, w, h, NULL, 1.0, sc, msg, sizeof msg), 0);
    assert_non_null(opt.frames.picture);
    if (pic) opt.frames.picture(opt.frames.picture_ctx, pic);
    if (opt.frames.frame(opt.frames.ctx, sim, NULL, 1, msg, sizeof msg) != 0) fail_msg("frame: %s", msg);
    frames_hook_destroy(&opt.frames);
    assert_int_equal(out_commit(o, &err), 0);
    snprintf(path, sizeof path, "%s/frames/frame_00000.png", dir);
    int pw, ph;
    uint8_t *img;
    read_png(path, &pw, &ph, &img);
    assert_int_equal(pw, w);
    assert_int_equal(ph, h);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
    return img;
}

/* The same sim drawn directly with the caption and view written out by hand. */
static uint8_t *expected_frame(struct renderer *r, const struct sim *sim, const char *caption, const char *view, int w,
                               int h)
{
    static struct snapshot snap;
    snapshot_fill(&snap, sim->m, &sim->env, &sim->s, caption);
    struct render_opts o = opts_for(view, w, h);
    return draw(r, &snap, &o);
}

/* A descriptor's view and figures reach the picture: a made-up experiment's scene (no outputs.view)
 * handed a descriptor (palmar; the thumb distal pad's force as "squeeze", FDS's activation) writes the
 * frame drawn from the palmar view with "made_up  t = 0.250 s  squeeze 7.50 N  FDS 40 %", pixel for
 * pixel, and not the side view's; handed nothing, the default: side, "made_up  t = 0.250 s". A scene
 * that sets outputs.view (flex_demo: side) keeps it whatever the descriptor says. */
static void test_picture_reaches_frame(void **state)
{
    (void)state;
    enum { PW = 200, PH = 150 };
    static const char text[] = "experiment = \"made_up_squeeze\";\nduration_s = 0.5;\n";
    static struct scene made_up, flex;
    struct hs_error err = {0};
    assert_int_equal(scene_load_text(text, strlen(text), "made_up.cfg", ".", ".", &made_up, &err), 0);
    assert_string_equal(made_up.name, "made_up");
    assert_int_equal(scene_load("scenes/flex_demo.cfg", ".", &flex, &err), 0);
    static struct picture pic;
    memset(&pic, 0, sizeof pic);
    pic.desc = (struct picture_desc){
        "palmar", 2, {{PIC_PAD_NORMAL_N, PAD_TDP, "squeeze"}, {PIC_ACTIVATION_PCT, MUS_FDS, "FDS"}}};
    static struct sim sim;
    double q[DOF_COUNT] = {0};
    q[DOF_MCP_FLEX] = 45 * HS_DEG;
    const struct environment none = environment_default();
    assert_int_equal(sim_init(&sim, load_model(), &none, q, NULL, &err), 0);
    sim.s.t_s = 0.25;
    sim.s.pad_normal_N[PAD_TDP] = 7.5;
    sim.s.act[MUS_FDS] = 0.4;
    char cap[256];
    present_caption(&made_up, &pic, NULL, &sim, 1, cap, sizeof cap);
    assert_string_equal(cap, "made_up  t = 0.250 s  squeeze 7.50 N  FDS 40 %");
    char msg[256] = "";
    struct renderer *r = renderer_create(PW, PH, msg, sizeof msg);
    assert_non_null(r);
    const size_t bytes = (size_t)PW * PH * 4;
    uint8_t *got = hook_frame(&made_up, &pic, &sim, 0, PW, PH);
    uint8_t *want = expected_frame(r, &sim, cap, "palmar", PW, PH);
    uint8_t *side = expected_frame(r, &sim, cap, "side", PW, PH);
    assert_memory_equal(got, want, bytes);
    assert_memory_not_equal(got, side, bytes); /* the view mattered */
    free(got), free(want), free(side);
    got = hook_frame(&made_up, NULL, &sim, 1, PW, PH);
    want = expected_frame(r, &sim, "made_up  t = 0.250 s", "side", PW, PH);
    uint8_t *captioned = expected_frame(r, &sim, cap, "side", PW, PH);
    assert_memory_equal(got, want, bytes);
    assert_memory_not_equal(got, captioned, bytes); /* the caption mattered */
    free(got), free(want), free(captioned);
    got = hook_frame(&flex, &pic, &sim, 2, PW, PH);
    want = expected_frame(r, &sim, "flex_demo  t = 0.250 s  squeeze 7.50 N  FDS 40 %", "side", PW, PH);
    assert_memory_equal(got, want, bytes);
    free(got), free(want);
    renderer_destroy(r);
    sim_free(&sim);
    scene_free(&made_up);
    scene_free(&flex);
}

/* The pinch meter between the digits is drawn (render/snapfill.c add_meter): in a frame of tip_pinch (side
 * view, while its pads press the faces) and of key_pinch (palmar view, 20 ms into its hold: both lose the
 * meter in their named cases, key pinch within 0.1 s) the snapshot holds the meter as the model has it, its
 * faces thickness apart along its slide about the block's current centre, of the faces' radius, and the
 * picture has pixels drawn by it (the object), as many as a visible face makes at this size: none before it
 * was drawn. */
struct meter_probe {
    struct pick_probe pp; /* first: probe_frame's context */
    int kind;
    double len_m, radius_m, off_centre_m, off_axis; /* the drawn meter against the environment's */
    double thickness_m, face_radius_m;
    double faces_N; /* the normal forces on its two faces: pressed, so between the digits */
};

static int meter_frame(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    struct meter_probe *mp = ctx;
    static struct snapshot snap;
    snapshot_fill(&snap, sim->m, &sim->env, &sim->s, "");
    mp->kind = snap.object;
    double d[3], len = 0, mid = 0, ax = 0;
    for (int k = 0; k < 3; k++) d[k] = snap.object_p1[k] - snap.object_p0[k], len += d[k] * d[k];
    len = sqrt(len);
    for (int k = 0; k < 3; k++) {
        double c = 0.5 * (snap.object_p0[k] + snap.object_p1[k]) - sim->s.obj.centre_m[k];
        double a = (len > 0 ? d[k] / len : 0) - sim->env.meter_axis[k];
        mid += c * c, ax += a * a;
    }
    mp->len_m = len, mp->radius_m = snap.object_radius_m, mp->off_centre_m = sqrt(mid), mp->off_axis = sqrt(ax);
    mp->thickness_m = sim->env.meter_thickness_m, mp->face_radius_m = sim->env.meter_face_radius_m;
    mp->faces_N = sim->s.meter_thumb_N + sim->s.meter_index_N;
    return probe_frame(ctx, sim, case_name, index, err, n);
}

static void test_meter_drawn(void **state)
{
    (void)state;
    static const struct {
        const char *scene, *case_name, *view;
        double at_s;
    } runs[] = {{"scenes/tip_pinch.cfg", "fused_AdP_0", "side", 0.02},
                {"scenes/key_pinch.cfg", "fused_AdP_20", "palmar", 0.02}};
    for (int r = 0; r < 2; r++) {
        static struct scene sc;
        struct hs_error err = {0};
        assert_int_equal(scene_load(runs[r].scene, ".", &sc, &err), 0);
        struct meter_probe mp = {.pp = {.sc = &sc}};
        struct run_opts opt;
        char dir[128];
        struct out *o = begin_run(&sc, "meter", r, &opt, dir);
        opt.only_case = runs[r].case_name;
        opt.frames.frame = meter_frame;
        opt.frames.ctx = &mp;
        opt.frames.picture = probe_picture;
        opt.frames.picture_ctx = &mp.pp;
        opt.frames.at_s = runs[r].at_s;
        if (experiment_run(&sc, &opt, o, &err)) fail_msg("%s: %s", runs[r].scene, err.msg);
        out_abort(o);
        assert_int_equal(mp.pp.called, 1);
        assert_string_equal(mp.pp.view, runs[r].view);
        assert_int_equal(mp.kind, SNAP_OBJECT_METER);
        assert_true(fabs(mp.len_m - mp.thickness_m) < 1e-12 && fabs(mp.radius_m - mp.face_radius_m) < 1e-15);
        assert_true(mp.off_centre_m < 1e-12 && mp.off_axis < 1e-12);
        assert_true(mp.faces_N > 0.5); /* a digit presses on it: the meter is between them (which one: the physics') */
        if (mp.pp.drawn_parts[SNAP_PART_OBJECT] < 300)
            fail_msg("%s at %.2f s: the meter draws %d pixels", runs[r].scene, runs[r].at_s,
                     mp.pp.drawn_parts[SNAP_PART_OBJECT]);
        print_message("%s at %.2f s: the meter draws %d of 640x480 pixels\n", runs[r].scene, runs[r].at_s,
                      mp.pp.drawn_parts[SNAP_PART_OBJECT]);
        scene_free(&sc);
    }
}

/* LeakSanitizer (make asan): Mesa's OSMesa keeps ~0.5 kB per context it has made current (its
 * framebuffer records) after OSMesaDestroyContext. Measured bounded: the same for 1 frame and for
 * 50 frames of one renderer, so it is not ours and does not grow. Only frames inside libOSMesa are
 * suppressed; a leak of ours still fails. Unused in a build without the sanitizer. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\n"; }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_captions),
        cmocka_unit_test(test_frames_hook_pngs),
        cmocka_unit_test(test_lateral_view_contact),
        cmocka_unit_test(test_meter_drawn),
        cmocka_unit_test(test_every_scene_renders),
        cmocka_unit_test(test_still_requests),
        cmocka_unit_test(test_render_all),
        cmocka_unit_test(test_picture_default_and_rows),
        cmocka_unit_test(test_picture_reaches_frame),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
