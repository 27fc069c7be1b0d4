/* test_api.c: the public interface (include/handsim.h) as a program sees it. The shared library
 * exports exactly the functions the header declares, with the soname of VERSION's major number;
 * errors carry the very line the command line prints; a simulation held at a static posture stays
 * there, and one left to settle reaches it; a saved state resumes bit for bit and two simulations in
 * two threads give what they give one after the other; the palmar grasp stepped through the
 * interface grips as `handsim run` reports, and less with its flexor denervated; hs_run leaves
 * nothing behind without an output folder and publishes one with it. Links -pthread. */
#define _XOPEN_SOURCE 700 /* realpath */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "../include/handsim.h"
#include "handsim_run.h"
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <sys/stat.h>

#define DT 1e-3
#define PI 3.14159265358979323846

static char tmp[256];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "api") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

/* The shared library of the build under test: beside $HANDSIM (./build/handsim, ./build-asan/handsim). */
static const char *shared_lib(void)
{
    static char path[600];
    const char *bin = handsim_bin(), *slash = strrchr(bin, '/');
    snprintf(path, sizeof path, "%.*slibhandsim.so", slash ? (int)(slash - bin + 1) : 0, bin);
    return path;
}

static int contains(const char *text, const char *word) { return text && strstr(text, word) != NULL; }

/* VERSION, the header's macros, hs_version() and the shared library's soname agree. */
static void test_version_and_soname(void **state)
{
    (void)state;
    char *v = read_all("VERSION", NULL);
    assert_non_null(v);
    v[strcspn(v, "\n")] = '\0';
    assert_string_equal(v, HS_VERSION_STRING);
    assert_string_equal(hs_version(), HS_VERSION_STRING);
    char want[64], cmd[512], path[300];
    snprintf(want, sizeof want, "%d.%d.%d", HS_VERSION_MAJOR, HS_VERSION_MINOR, HS_VERSION_PATCH);
    assert_string_equal(v, want);
    free(v);
    snprintf(path, sizeof path, "%s/soname.txt", tmp);
    snprintf(cmd, sizeof cmd, "readelf -d '%s' > '%s' 2>&1", shared_lib(), path);
    assert_int_equal(system(cmd), 0);
    char *d = read_all(path, NULL);
    snprintf(want, sizeof want, "Library soname: [libhandsim.so.%d]", HS_VERSION_MAJOR);
    if (!contains(d, want)) fail_msg("%s has no %s:\n%s", shared_lib(), want, d ? d : "");
    free(d);
}

/* The names the header declares with HS_API, in order of appearance. */
static int declared(char names[][64], int max)
{
    char *h = read_all("include/handsim.h", NULL);
    assert_non_null(h);
    int n = 0;
    for (char *p = h; (p = strstr(p, "HS_API ")) && n < max; p++) {
        char *paren = strchr(p, '(');
        char *name = paren;
        while (name > p && (name[-1] == '_' || (name[-1] >= 'a' && name[-1] <= 'z') ||
                            (name[-1] >= 'A' && name[-1] <= 'Z') || (name[-1] >= '0' && name[-1] <= '9')))
            name--;
        if (!paren || paren - name <= 3 || strncmp(name, "hs_", 3) != 0) continue; /* the macro's own definition */
        snprintf(names[n++], 64, "%.*s", (int)(paren - name), name);
    }
    free(h);
    return n;
}

/* Every function the library exports is a declared hs_ function, and every declared one is exported. */
static void test_exports_only_the_interface(void **state)
{
    (void)state;
    static char decl[128][64];
    int nd = declared(decl, 128);
    assert_true(nd > 30); /* the header's functions were found at all */
    char cmd[512], path[300];
    snprintf(path, sizeof path, "%s/nm.txt", tmp);
    snprintf(cmd, sizeof cmd, "nm -D --defined-only '%s' > '%s'", shared_lib(), path);
    assert_int_equal(system(cmd), 0);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[256];
    int seen[128] = {0}, nexp = 0;
    while (fgets(line, sizeof line, f)) {
        char addr[64], type[8], name[128];
        if (sscanf(line, "%63s %7s %127s", addr, type, name) != 3) continue;
        /* the linker's own markers of the data segment's end are in every shared library */
        if (!strcmp(name, "__bss_start") || !strcmp(name, "_edata") || !strcmp(name, "_end")) continue;
        int k = 0;
        while (k < nd && strcmp(decl[k], name) != 0) k++;
        if (k == nd) fail_msg("%s exports %s (%s), which include/handsim.h does not declare", shared_lib(), name, type);
        seen[k] = 1, nexp++;
    }
    fclose(f);
    for (int k = 0; k < nd; k++)
        if (!seen[k]) fail_msg("include/handsim.h declares %s, which %s does not export", decl[k], shared_lib());
    assert_int_equal(nexp, nd);
}

static void test_names(void **state)
{
    (void)state;
    assert_string_equal(hs_name_of(HS_KIND_DOF, HS_DOF_MCP_FLEX), "MCP_flex");
    assert_string_equal(hs_name_of(HS_KIND_DOF, HS_DOF_CMC_ADD), "CMC_add");
    assert_string_equal(hs_name_of(HS_KIND_MUSCLE, HS_MUSCLE_FDS), "FDS");
    assert_string_equal(hs_name_of(HS_KIND_MUSCLE, HS_MUSCLE_DI1T), "DI1t");
    assert_string_equal(hs_name_of(HS_KIND_PAD, HS_PAD_IDP), "IDP");
    assert_string_equal(hs_name_of(HS_KIND_PAD, HS_PAD_WEB), "web");
    const int count[3] = {HS_DOF_COUNT, HS_MUSCLE_COUNT, HS_PAD_COUNT};
    for (int kind = HS_KIND_DOF; kind <= HS_KIND_PAD; kind++) {
        for (int i = 0; i < count[kind]; i++) assert_int_equal(hs_index_of(kind, hs_name_of(kind, i)), i);
        assert_null(hs_name_of(kind, count[kind]));
        assert_null(hs_name_of(kind, -1));
    }
    assert_int_equal(hs_index_of(HS_KIND_MUSCLE, "FDX"), -1);
    assert_int_equal(hs_index_of(HS_KIND_MUSCLE, NULL), -1);
    assert_null(hs_name_of(7, 0));
}

/* A bad key: the interface's message is the line `handsim check` prints after "handsim: ". */
static void test_errors_as_the_command_line(void **state)
{
    (void)state;
    char root[PATH_MAX], scene[400], text[PATH_MAX + 400], log[400];
    assert_non_null(realpath(".", root));
    snprintf(scene, sizeof scene, "%s/bad.cfg", tmp);
    snprintf(text, sizeof text,
             "experiment = \"isometric\";\n@include \"%s/scenes/hand/default.cfg\"\ntime_step_ms = -1.0;\n", root);
    write_text_or_fail(scene, text);
    assert_null(hs_scene_load(scene));
    assert_int_equal(hs_error_status(), HS_STATUS_INPUT);
    assert_string_equal(hs_error_file(), scene);
    assert_int_equal(hs_error_line(), 3);
    assert_string_equal(hs_error_key(), "time_step_ms");
    snprintf(log, sizeof log, "%s/bad.log", tmp);
    const char *args[] = {"check", scene, NULL};
    assert_int_equal(handsim_run(args, log, 30), 2);
    char *cli = read_all(log, NULL);
    assert_non_null(cli);
    cli[strcspn(cli, "\n")] = '\0';
    char want[2000];
    snprintf(want, sizeof want, "handsim: %s", hs_error_message());
    assert_string_equal(cli, want);
    free(cli);
    /* a case key the experiment does not know: the scene loads, its check refuses it as handsim check does */
    snprintf(scene, sizeof scene, "%s/case.cfg", tmp);
    snprintf(text, sizeof text,
             "experiment = \"palmar_fixed\";\n@include \"%s/scenes/hand/default.cfg\"\n"
             "object = { kind = \"fixed_cylinder\"; length_cm = 12.0; };\ncases = (\n"
             "  { name = \"a\"; object = { diameter_cm = 4.0; mass_kg = 0.3; }; act_maxx = 1.0; }\n);\n",
             root);
    write_text_or_fail(scene, text);
    hs_scene *sc = hs_scene_load(scene);
    if (!sc) fail_msg("%s", hs_error_message());
    assert_int_equal(hs_scene_check(sc), HS_STATUS_INPUT);
    assert_string_equal(hs_error_key(), "cases[0].act_maxx");
    assert_int_equal(hs_error_line(), 5);
    assert_int_equal(handsim_run(args, log, 30), 2);
    cli = read_all(log, NULL);
    assert_non_null(cli);
    cli[strcspn(cli, "\n")] = '\0';
    snprintf(want, sizeof want, "handsim: %s", hs_error_message());
    assert_string_equal(cli, want);
    free(cli);
    assert_null(hs_run(sc, NULL, NULL)); /* a run reads the same before it computes */
    assert_string_equal(hs_error_key(), "cases[0].act_maxx");
    hs_scene_free(sc);
    sc = hs_scene_load("scenes/palmar_fixed.cfg");
    assert_non_null(sc);
    assert_int_equal(hs_scene_check(sc), HS_STATUS_OK);
    /* its scene-level cylinder has no diameter (each case gives one): no simulation of it alone */
    hs_model *hand = hs_model_from_scene(sc, -1);
    assert_non_null(hand);
    assert_null(hs_sim_create(hand, sc, -1, NULL, NULL));
    assert_string_equal(hs_error_key(), "object");
    assert_null(hs_sim_create(hand, sc, 18, NULL, NULL));
    assert_string_equal(hs_error_key(), "case_index");
    hs_sim *one = hs_sim_create(hand, sc, 0, NULL, NULL);
    assert_non_null(one);
    hs_sim_free(one);
    hs_model_free(hand);
    hs_scene_free(sc);
    /* a missing file, then misuse of a call: the record follows the last failure */
    snprintf(scene, sizeof scene, "%s/none.cfg", tmp);
    assert_null(hs_scene_load(scene));
    assert_true(contains(hs_error_message(), "none.cfg"));
    hs_model *m = hs_model_load(NULL);
    assert_non_null(m);
    hs_sim *s = hs_sim_create(m, NULL, 0, NULL, NULL);
    assert_non_null(s);
    assert_int_equal(hs_sim_step(s, 0, 1), HS_STATUS_INPUT);
    assert_string_equal(hs_error_key(), "dt_s");
    assert_int_equal(hs_sim_set_excitation(s, HS_MUSCLE_FDS, 1.5), HS_STATUS_INPUT);
    assert_string_equal(hs_error_key(), "FDS");
    assert_int_equal(hs_sim_set_excitation(s, HS_MUSCLE_COUNT, 0.5), HS_STATUS_INPUT);
    assert_int_equal(hs_model_set_activation_max(m, HS_MUSCLE_EI, -0.1), HS_STATUS_INPUT);
    double bent[HS_DOF_COUNT] = {0};
    bent[HS_DOF_PIP_FLEX] = 3.0; /* 172 deg: beyond the PIP's stop */
    assert_null(hs_sim_create(m, NULL, -1, bent, NULL));
    assert_string_equal(hs_error_key(), "PIP_flex");
    assert_true(contains(hs_error_message(), "outside the hard stops"));
    assert_int_equal(hs_sim_reset(s, bent, NULL), HS_STATUS_INPUT);
    hs_state *st0 = hs_state_create();
    assert_int_equal(hs_sim_restore(s, st0), HS_STATUS_INPUT);
    assert_true(contains(hs_error_message(), "never saved"));
    hs_state_free(st0);
    hs_sim_free(s);
    hs_model_free(m);
}

/* The statics' balance is the dynamics' rest: started at the static posture of FDS at 20% and EI at
 * 10% (steady activations), the hand stays put; started straight, it settles there. */
static void test_static_posture_is_the_rest(void **state)
{
    (void)state;
    hs_model *m = hs_model_load(NULL);
    assert_non_null(m);
    double act[HS_MUSCLE_COUNT] = {0}, q[HS_DOF_COUNT], q1[HS_DOF_COUNT], qd[HS_DOF_COUNT];
    act[HS_MUSCLE_FDS] = 0.2, act[HS_MUSCLE_EI] = 0.1;
    assert_int_equal(hs_static_posture(m, NULL, -1, act, NULL, q), HS_STATUS_OK);
    assert_true(q[HS_DOF_PIP_FLEX] > 10 * PI / 180); /* FDS flexes the PIP */
    hs_sim *s = hs_sim_create(m, NULL, -1, q, act);
    assert_non_null(s);
    assert_int_equal(hs_sim_step(s, DT, 200), HS_STATUS_OK);
    assert_true(fabs(hs_sim_time_s(s) - 0.2) < 1e-9);
    hs_sim_angles_rad(s, q1);
    hs_sim_rates_rad_s(s, qd);
    for (int d = 0; d < HS_DOF_COUNT; d++) {
        if (fabs(q1[d] - q[d]) > 2e-3)
            fail_msg("%s moved %g rad from its static posture", hs_name_of(HS_KIND_DOF, d), q1[d] - q[d]);
        assert_true(fabs(qd[d]) < 0.05);
    }
    /* from straight, the activations stepping from 0 to act: the same posture once settled */
    assert_int_equal(hs_sim_reset(s, NULL, NULL), HS_STATUS_OK);
    assert_true(hs_sim_time_s(s) == 0);
    assert_int_equal(hs_sim_set_excitations(s, act), HS_STATUS_OK);
    assert_int_equal(hs_sim_step(s, DT, 1500), HS_STATUS_OK);
    hs_sim_angles_rad(s, q1);
    for (int d = 0; d < HS_DOF_COUNT; d++)
        if (fabs(q1[d] - q[d]) > 1 * PI / 180)
            fail_msg("%s settled at %g deg, the statics say %g deg", hs_name_of(HS_KIND_DOF, d), q1[d] * 180 / PI,
                     q[d] * 180 / PI);
    double a[HS_MUSCLE_COUNT], e[HS_MUSCLE_COUNT], f[HS_MUSCLE_COUNT];
    hs_sim_activations(s, a);
    hs_sim_excitations(s, e);
    hs_sim_muscle_forces_N(s, f);
    assert_true(fabs(a[HS_MUSCLE_FDS] - 0.2) < 1e-6 && e[HS_MUSCLE_FDS] == 0.2 && a[HS_MUSCLE_FDP] == 0);
    assert_true(f[HS_MUSCLE_FDS] > 1 && f[HS_MUSCLE_FDS] < 60.9); /* pulling, below its full isometric force */
    hs_sim_free(s);
    hs_model_free(m);
}

/* The index finger flexing into the 2 cm cylinder of tests/scenes/api_cylinder.cfg, free on its table. */
static hs_scene *cylinder_scene(void)
{
    hs_scene *sc = hs_scene_load("tests/scenes/api_cylinder.cfg");
    if (!sc) fail_msg("%s", hs_error_message());
    return sc;
}

static hs_sim *flexing(const hs_model *m, const hs_scene *sc, double fds)
{
    hs_sim *s = hs_sim_create(m, sc, -1, NULL, NULL);
    assert_non_null(s);
    assert_int_equal(hs_sim_set_excitation(s, HS_MUSCLE_FDS, fds), HS_STATUS_OK);
    return s;
}

struct snapshot {
    double t, q[HS_DOF_COUNT], qd[HS_DOF_COUNT], act[HS_MUSCLE_COUNT], pads[HS_PAD_COUNT], obj[3];
};

static void snap(const hs_sim *s, struct snapshot *out)
{
    memset(out, 0, sizeof *out);
    out->t = hs_sim_time_s(s);
    hs_sim_angles_rad(s, out->q);
    hs_sim_rates_rad_s(s, out->qd);
    hs_sim_activations(s, out->act);
    hs_sim_pad_normal_forces_N(s, out->pads);
    hs_sim_object_centre_m(s, out->obj);
}

static void test_save_restore(void **state)
{
    (void)state;
    hs_scene *sc = cylinder_scene();
    hs_model *m = hs_model_from_scene(sc, -1);
    assert_non_null(m);
    hs_sim *a = flexing(m, sc, 0.3), *b = flexing(m, sc, 0.0);
    hs_model_free(m); /* each simulation holds its own copy */
    assert_int_equal(hs_sim_step(a, DT, 60), HS_STATUS_OK);
    assert_true(hs_sim_grip_N(a) > 0); /* in contact */
    hs_state *st = hs_state_create();
    hs_sim_save(a, st);
    assert_int_equal(hs_sim_step(a, DT, 120), HS_STATUS_OK);
    struct snapshot after, again, other;
    snap(a, &after);
    assert_int_equal(hs_sim_restore(a, st), HS_STATUS_OK);
    assert_true(fabs(hs_sim_time_s(a) - 0.06) < 1e-12);
    assert_int_equal(hs_sim_step(a, DT, 120), HS_STATUS_OK);
    snap(a, &again);
    assert_memory_equal(&again, &after, sizeof after);
    assert_int_equal(hs_sim_restore(b, st), HS_STATUS_OK); /* into another simulation of the same scene */
    assert_int_equal(hs_sim_step(b, DT, 120), HS_STATUS_OK);
    snap(b, &other);
    assert_memory_equal(&other, &after, sizeof after);
    assert_true(fabs(after.obj[0] - 0.14) > 1e-3); /* the finger has pushed the object */
    hs_state_free(st);
    hs_sim_free(a);
    hs_sim_free(b);
    hs_scene_free(sc);
}

struct job {
    const hs_model *m;
    const hs_scene *sc;
    double fds;
    int rc;
    struct snapshot end;
};

static void *job_run(void *arg)
{
    struct job *j = arg;
    hs_sim *s = hs_sim_create(j->m, j->sc, -1, NULL, NULL);
    j->rc = s ? hs_sim_set_excitation(s, HS_MUSCLE_FDS, j->fds) : -1;
    if (!j->rc) j->rc = hs_sim_step(s, DT, 200);
    if (s) snap(s, &j->end);
    hs_sim_free(s);
    return NULL;
}

/* One model and one scene shared by two simulations in two threads: each gives what it gives alone. */
static void test_two_threads(void **state)
{
    (void)state;
    hs_scene *sc = cylinder_scene();
    hs_model *m = hs_model_from_scene(sc, -1);
    assert_non_null(m);
    struct job seq[2], par[2];
    memset(seq, 0, sizeof seq);
    seq[0].m = seq[1].m = m, seq[0].sc = seq[1].sc = sc;
    seq[0].fds = 0.3, seq[1].fds = 0.45;
    memcpy(par, seq, sizeof par);
    for (int k = 0; k < 2; k++) job_run(&seq[k]);
    pthread_t th[2];
    for (int k = 0; k < 2; k++) assert_int_equal(pthread_create(&th[k], NULL, job_run, &par[k]), 0);
    for (int k = 0; k < 2; k++) assert_int_equal(pthread_join(th[k], NULL), 0);
    for (int k = 0; k < 2; k++) {
        assert_int_equal(seq[k].rc, 0);
        assert_int_equal(par[k].rc, 0);
        assert_memory_equal(&par[k].end, &seq[k].end, sizeof seq[k].end);
    }
    assert_true(memcmp(&seq[0].end, &seq[1].end, sizeof seq[0].end) != 0);
    hs_model_free(m);
    hs_scene_free(sc);
}

static void *fail_elsewhere(void *arg)
{
    (void)arg;
    static int status;
    status = hs_sim_step(NULL, DT, 1); /* a misuse in this thread only */
    return &status;
}

/* Each thread has its own error record: a failure in one leaves the other's last error as it was. */
static void test_error_record_per_thread(void **state)
{
    (void)state;
    hs_model *m = hs_model_load(NULL);
    assert_non_null(m);
    assert_int_equal(hs_model_set_activation_max(m, HS_MUSCLE_FPL, 2.0), HS_STATUS_INPUT);
    char mine[600];
    snprintf(mine, sizeof mine, "%s", hs_error_message());
    pthread_t th;
    void *got;
    assert_int_equal(pthread_create(&th, NULL, fail_elsewhere, NULL), 0);
    assert_int_equal(pthread_join(th, &got), 0);
    assert_int_equal(*(int *)got, HS_STATUS_INTERNAL);
    assert_string_equal(hs_error_message(), mine);
    assert_string_equal(hs_error_key(), "FPL");
    hs_model_free(m);
}

/* Case 1 of scenes/palmar_dynamic.cfg stepped through the interface as the experiment runs it: the
 * hand opened by EPB, APB (full) and EI (8%), resting against the cylinder where it would overlap it;
 * then FDS steps to the activation palmar_fixed finds for that cylinder, EI relaxes, 2 s of 1 ms. */
static double palmar_grip(const hs_scene *sc, const hs_model *m, double fds, double fdp)
{
    double act[HS_MUSCLE_COUNT] = {0}, open[HS_DOF_COUNT], q[HS_DOF_COUNT];
    act[HS_MUSCLE_EPB] = 0.79, act[HS_MUSCLE_APB] = 0.79, act[HS_MUSCLE_EI] = 0.08; /* the scenes' opening */
    int c = hs_scene_case_index(sc, "1");
    assert_true(c >= 0);
    assert_int_equal(hs_static_posture(m, NULL, -1, act, NULL, open), HS_STATUS_OK);
    assert_int_equal(hs_static_posture(m, sc, c, act, open, q), HS_STATUS_OK);
    hs_sim *s = hs_sim_create(m, sc, c, q, act);
    assert_non_null(s);
    act[HS_MUSCLE_EI] = 0, act[HS_MUSCLE_FDS] = fds, act[HS_MUSCLE_FDP] = fdp;
    assert_int_equal(hs_sim_set_excitations(s, act), HS_STATUS_OK);
    assert_int_equal(
        hs_sim_step(s, hs_scene_time_step_s(sc), (int)lround(hs_scene_duration_s(sc) / hs_scene_time_step_s(sc))),
        HS_STATUS_OK);
    double grip = hs_sim_grip_N(s), pads[HS_PAD_COUNT];
    hs_sim_pad_normal_forces_N(s, pads);
    assert_true(fabs(grip - (pads[HS_PAD_IPP] + pads[HS_PAD_IMP] + pads[HS_PAD_IDP])) < 1e-9 * (1 + grip));
    hs_sim_free(s);
    return grip;
}

static void test_palmar_grasp(void **state)
{
    (void)state;
    hs_scene *fixed = hs_scene_load("scenes/palmar_fixed.cfg"), *dyn = hs_scene_load("scenes/palmar_dynamic.cfg");
    assert_non_null(fixed);
    assert_non_null(dyn);
    assert_string_equal(hs_scene_experiment(dyn), "palmar_dynamic");
    assert_int_equal(hs_scene_case_count(dyn), 8);
    assert_true(hs_scene_time_step_s(dyn) == 1e-3 && hs_scene_duration_s(dyn) == 2.0);
    hs_results *rf = hs_run(fixed, "d4_m0.3_lim100", NULL), *rd = hs_run(dyn, "1", NULL);
    if (!rf || !rd) fail_msg("%s", hs_error_message());
    double fds_pct, fdp_pct, grip_run;
    assert_int_equal(hs_results_find(rf, "d4_m0.3_lim100", "FDS", &fds_pct), HS_STATUS_OK);
    assert_int_equal(hs_results_find(rf, "d4_m0.3_lim100", "FDP", &fdp_pct), HS_STATUS_OK);
    assert_int_equal(hs_results_find(rd, "1", "grip", &grip_run), HS_STATUS_OK);
    assert_int_equal(hs_results_find(rd, "1", "nothing", NULL), HS_STATUS_INPUT);
    assert_true(fds_pct > 0 && fdp_pct == 0); /* FDS alone suffices for this light cylinder */
    hs_model *m = hs_model_from_scene(dyn, hs_scene_case_index(dyn, "1"));
    assert_non_null(m);
    double grip = palmar_grip(dyn, m, fds_pct / 100, 0);
    /* the same laws and steps as the experiment's run (the FDS figure passes through a percentage) */
    if (!(grip > 0.5 && fabs(grip - grip_run) < 5e-3 * grip_run))
        fail_msg("grip %g N stepped through the interface, %g N reported by the run", grip, grip_run);
    /* FDS denervated: the same command moves nothing; the opened finger does not close on the cylinder */
    assert_int_equal(hs_model_set_activation_max(m, HS_MUSCLE_FDS, 0), HS_STATUS_OK);
    double weak = palmar_grip(dyn, m, fds_pct / 100, 0);
    if (!(weak < 0.5 * grip)) fail_msg("grip %g N with FDS denervated, %g N intact", weak, grip);
    hs_model_free(m);
    hs_results_free(rf);
    hs_results_free(rd);
    hs_scene_free(fixed);
    hs_scene_free(dyn);
}

static int count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

/* Without an output folder nothing stays on disk; with one, it is published as `handsim run -o`
 * publishes it, with the same figures. */
static void test_run_outputs(void **state)
{
    (void)state;
    char tdir[400], out[400], path[500];
    snprintf(tdir, sizeof tdir, "%s/tmpdir", tmp);
    assert_int_equal(mkdir(tdir, 0700), 0);
    const char *old = getenv("TMPDIR");
    char *saved = old ? strdup(old) : NULL;
    setenv("TMPDIR", tdir, 1);
    hs_scene *sc = hs_scene_load("scenes/flex_demo.cfg");
    assert_non_null(sc);
    hs_results *r = hs_run(sc, NULL, NULL);
    if (saved) setenv("TMPDIR", saved, 1), free(saved);
    else unsetenv("TMPDIR");
    if (!r) fail_msg("%s", hs_error_message());
    assert_int_equal(count_entries(tdir), 0);
    assert_true(hs_results_count(r) > 0);
    snprintf(out, sizeof out, "%s/flex", tmp);
    hs_results *w = hs_run(sc, NULL, out);
    if (!w) fail_msg("%s", hs_error_message());
    assert_int_equal(hs_results_count(w), hs_results_count(r));
    snprintf(path, sizeof path, "%s/results.tsv", out);
    char *tsv = read_all(path, NULL);
    assert_non_null(tsv);
    for (int i = 0; i < hs_results_count(w); i++) {
        const char *c, *q, *u;
        double v, v0;
        assert_int_equal(hs_results_get(w, i, &c, &q, &v, &u), HS_STATUS_OK);
        assert_int_equal(hs_results_find(r, c, q, &v0), HS_STATUS_OK);
        assert_true(v == v0); /* the same run, with or without a folder */
        char row[300];
        snprintf(row, sizeof row, "\t%s\t%s\t", c, q);
        if (!contains(tsv, row)) fail_msg("results.tsv has no row %s %s", c, q);
    }
    free(tsv);
    assert_int_equal(hs_results_get(w, hs_results_count(w), NULL, NULL, NULL, NULL), HS_STATUS_INPUT);
    snprintf(path, sizeof path, "%s/run.cfg", out);
    assert_int_equal(access(path, R_OK), 0);
    /* an unknown case: the command line's --case message */
    assert_null(hs_run(sc, "nope", NULL));
    assert_int_equal(hs_error_status(), HS_STATUS_INPUT);
    assert_true(contains(hs_error_message(), "nope"));
    hs_results_free(r);
    hs_results_free(w);
    hs_scene_free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_version_and_soname),
        cmocka_unit_test(test_exports_only_the_interface),
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_errors_as_the_command_line),
        cmocka_unit_test(test_static_posture_is_the_rest),
        cmocka_unit_test(test_save_restore),
        cmocka_unit_test(test_two_threads),
        cmocka_unit_test(test_error_record_per_thread),
        cmocka_unit_test(test_palmar_grasp),
        cmocka_unit_test(test_run_outputs),
    };
    return cmocka_run_group_tests_name("api", tests, setup, teardown);
}
