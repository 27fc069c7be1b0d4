/* test_spec.c: every experiment reads its scene into a typed spec before it computes
 * (experiment.h, exp_*.h). Two halves:
 *  - `handsim check` is that reading and nothing else: for bad scenes of every experiment (an
 *    unknown key, a case named "..", a start beyond the stops, a default duration shorter than the
 *    step, a case that lacks what its experiment needs) check and run fail alike, exit 2 with the
 *    same one line naming file, line and key, and run publishes nothing;
 *  - the readers resolve defaults and units: the specs hold, for small scenes read in-process,
 *    the values worked out by hand from the scene text (cm -> m, deg -> rad, cm/s -> m/s, the
 *    documented defaults), and a case that changes no hand key shares the scene's model.
 * The binary is $HANDSIM (tests/run-all sets it) or ./build/handsim. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "exp_basic.h"
#include "exp_lateral.h"
#include "exp_optim.h"
#include "exp_palmar.h"
#include "handsim_run.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static char tmpdir[256];
static const double PI = 3.14159265358979323846;

/* |got - want| <= tol, or a failure naming both */
#define assert_double_equal(got, want, tol) near_(#got, (got), (want), (tol), __FILE__, __LINE__)
static void near_(const char *what, double got, double want, double tol, const char *file, int line)
{
    if (!(fabs(got - want) <= tol)) {
        print_error("%s = %.17g, expected %.17g (within %g)\n", what, got, want, tol);
        _fail(file, line);
    }
}

static int setup(void **state)
{
    (void)state;
    (void)handsim_run; /* the header's runner: this test runs check and run through the shell */
    return make_tmp(tmpdir, sizeof tmpdir, "spec") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmpdir);
    return 0;
}

/* Run handsim with args, stderr into err[n]; the exit status. */
static int run(const char *args, char *err, size_t n)
{
    char errpath[512];
    snprintf(errpath, sizeof errpath, "%s/stderr.txt", tmpdir);
    return handsim_shell(args, errpath, err, n);
}

/* The scene text must make check and run fail with exit 2 and the same single line, which holds
 * "<name>:<want>"; run leaves no output folder. */
static void expect_same_refusal(const char *name, const char *text, const char *want)
{
    char path[512], out[600], args[1400], err_check[4096], err_run[4096], full[600];
    snprintf(path, sizeof path, "%s/%s", tmpdir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    snprintf(args, sizeof args, "check %s", path);
    int st_check = run(args, err_check, sizeof err_check);
    snprintf(out, sizeof out, "%s/%s.out", tmpdir, name);
    snprintf(args, sizeof args, "run %s -o %s -q", path, out);
    int st_run = run(args, err_run, sizeof err_run);
    snprintf(full, sizeof full, "%s:%s", name, want);
    if (st_check != 2 || st_run != 2 || strcmp(err_check, err_run) != 0 || !strstr(err_check, full))
        fail_msg("%s: check exit %d '%s', run exit %d '%s'; expected exit 2 and '%s' from both", name, st_check,
                 err_check, st_run, err_run, full);
    const char *nl = strchr(err_check, '\n');
    assert_true(nl && nl[1] == '\0');
    assert_int_not_equal(access(out, F_OK), 0);
}

#define SIM "experiment = \"simulate\";\nduration_s = 0.05;\n"
#define PLANE "object = { kind = \"plane\"; z_cm = 3.0; pads = [\"TDP\"]; lateral_pad = true; };\n"

static void test_simulate_refusals(void **state)
{
    (void)state;
    expect_same_refusal("sim_key.cfg", SIM "activation = ();\n", "3: activation: unknown key in the scene");
    expect_same_refusal("sim_dots.cfg", SIM "cases = (\n  { name = \"..\"; }\n);\n",
                        "4: cases[0].name: '..': a case name may not start with '.'");
    expect_same_refusal("sim_stops.cfg", SIM "initial_deg = { PIP_flex = 170.0; };\n",
                        "3: initial_deg.PIP_flex: starting angle 170 deg is outside the joint's stops");
    /* a case's start past the stops, in the second case: the reading covers every case */
    expect_same_refusal(
        "sim_case_stops.cfg",
        SIM "cases = (\n  { name = \"a\"; },\n  { name = \"b\"; initial_deg = { MCP_flex = -100.0; }; }\n);\n",
        "5: initial_deg.MCP_flex: starting angle -100 deg is outside the joint's stops");
    expect_same_refusal("sim_case_key.cfg", SIM "cases = (\n  { name = \"a\"; settle_s = 1.0; }\n);\n",
                        "4: cases[0].settle_s: unknown key in a case");
    /* the default duration (1 s) against a step of 1000 ms is fine; 0.5 s is not */
    expect_same_refusal("sim_step.cfg",
                        "experiment = \"simulate\";\ntime_step_ms = 1000.0;\n"
                        "cases = (\n  { name = \"a\"; duration_s = 0.5; }\n);\n",
                        "4: time_step_ms: a step of 1000 ms is longer than the run's duration of 0.5 s");
}

static void test_other_experiments_refusals(void **state)
{
    (void)state;
    expect_same_refusal("iso_key.cfg", "experiment = \"isometric\";\nsteps = 4;\n",
                        "2: steps: unknown key in the scene");
    /* a case's hand is loaded (and checked) even where the experiment makes its own cases */
    expect_same_refusal("iso_case_hand.cfg",
                        "experiment = \"isometric\";\ncases = (\n  { name = \"a\"; strength = 50.0; }\n);\n",
                        "3: cases[0].strength: 50 is out of range");
    expect_same_refusal("iso_muscle_set.cfg", "experiment = \"isometric\";\nhand = { muscle_set = \"jacobson\"; };\n",
                        "2: hand.muscle_set: 'jacobson' is not one of table2, thenar_jacobson1992");
    expect_same_refusal("sens_steps.cfg", "experiment = \"sensitivity\";\nsteps = 20.0;\n",
                        "2: steps: 20 is out of range");
    expect_same_refusal("finger_target.cfg",
                        "experiment = \"finger\";\ncases = (\n  { name = \"tip\"; muscles = [\"FDS\"]; }\n);\n",
                        "3: target_deg: case tip needs target_deg");
    expect_same_refusal("finger_dots.cfg",
                        "experiment = \"finger\";\ncases = (\n  { name = \"..\"; muscles = [\"FDS\"]; "
                        "target_deg = { MCP = 10.0; }; }\n);\n",
                        "3: cases[0].name: '..'");
    expect_same_refusal("lateral_key.cfg", "experiment = \"lateral_pinch\";\n" PLANE "settle = 1.0;\n",
                        "3: settle: unknown key in the scene");
    /* settle_s is the experiment's duration: shorter than the step, it would take none */
    expect_same_refusal("lateral_step.cfg",
                        "experiment = \"lateral_pinch\";\n" PLANE "time_step_ms = 1000.0;\nsettle_s = 0.5;\n",
                        "3: time_step_ms: a step of 1000 ms is longer than the run's duration of 0.5 s");
    expect_same_refusal(
        "fixed_key.cfg",
        "experiment = \"palmar_fixed\";\nobject = { kind = \"fixed_cylinder\"; length_cm = 12.0; };\n"
        "cases = (\n  { name = \"a\"; ei_act = 0.2; object = { diameter_cm = 4.0; mass_kg = 0.3; }; }\n);\n",
        "4: cases[0].ei_act: unknown key in a case");
    expect_same_refusal("dynamic_kind.cfg",
                        "experiment = \"palmar_dynamic\";\nobject = { kind = \"fixed_cylinder\"; length_cm = 12.0; };\n"
                        "cases = (\n  { name = \"a\"; object = { diameter_cm = 4.0; mass_kg = 0.3; }; }\n);\n",
                        "4: object.kind: palmar_dynamic needs a free_cylinder");
    expect_same_refusal("dynamic_key.cfg", "experiment = \"palmar_dynamic\";\nrest_speed = 1.0;\n",
                        "2: rest_speed: unknown key in the scene");
    /* darling_cole's default duration (0.3 s) is shorter than a 1000 ms step */
    expect_same_refusal("dc_step.cfg", "experiment = \"darling_cole\";\ntime_step_ms = 1000.0;\n",
                        "2: time_step_ms: a step of 1000 ms is longer than the run's duration of 0.3 s");
    expect_same_refusal("dc_integrator.cfg", "experiment = \"darling_cole\";\nintegrator = \"rk4\";\n",
                        "2: integrator: 'rk4' is not one of backward_euler, extrapolated_euler");
    expect_same_refusal("dc_integrator_type.cfg", "experiment = \"darling_cole\";\nintegrator = 2;\n",
                        "2: integrator: wrong type (expected a \"string\")");
    expect_same_refusal("dc_key.cfg", "experiment = \"darling_cole\";\nhand = { pasive = \"high\"; };\n",
                        "2: hand.pasive: unknown key in hand");
    expect_same_refusal("unknown.cfg", "experiment = \"grasp\";\n", "1: experiment: 'grasp' is not an experiment");
}

/* ---- the specs, in-process ------------------------------------------------------------------ */

static struct scene sc;
static struct exp_inputs in;

/* Load text as a scene and read its inputs under opt (NULL: no options). */
static void load(const char *text, const struct run_opts *opt)
{
    struct hs_error err = {0};
    struct run_opts none = {0};
    scene_free(&sc);
    memset(&sc, 0, sizeof sc);
    if (scene_load_text(text, strlen(text), "spec.cfg", ".", ".", &sc, &err) ||
        exp_inputs_read(&sc, opt ? opt : &none, &in, &err))
        fail_msg("%s:%d: %s: %s", err.file, err.line, err.key, err.msg);
}

static void unload(void)
{
    exp_inputs_free(&in);
    scene_free(&sc);
}

static void test_simulate_spec(void **state)
{
    (void)state;
    struct hs_error err = {0};
    load("experiment = \"simulate\";\ninitial_deg = { MCP_flex = 30.0; };\n"
         "activations = ( { muscle = \"FDS\"; t_s = [0.0, 0.1]; value = [0.0, 0.5]; } );\n"
         "cases = (\n  { name = \"same\"; },\n"
         "  { name = \"weak\"; strength = 0.8; duration_s = 0.25; initial_deg = { PIP_flex = -10.0; }; }\n);\n",
         NULL);
    static struct exp_simulate_spec s;
    memset(&s, 0, sizeof s);
    assert_int_equal(exp_simulate_read(&in, &s, &err), 0);
    assert_int_equal(s.ncases, 2);
    assert_string_equal(s.c[0].name, "same");
    assert_true(s.c[0].own_trajectory);
    /* no hand key: the scene's model; strength: a model of its own */
    assert_ptr_equal(s.c[0].m, in.hand);
    assert_ptr_not_equal(s.c[1].m, in.hand);
    assert_ptr_equal(s.c[1].m, in.case_hand[1]);
    /* 30 deg = pi / 6 rad; the case's PIP over the scene's MCP */
    assert_double_equal(s.c[0].q0_rad[DOF_MCP_FLEX], PI / 6, 1e-15);
    assert_double_equal(s.c[1].q0_rad[DOF_MCP_FLEX], PI / 6, 1e-15);
    assert_double_equal(s.c[1].q0_rad[DOF_PIP_FLEX], -PI / 18, 1e-15);
    assert_double_equal(s.c[0].q0_rad[DOF_DIP_FLEX], 0, 0);
    /* the default duration is 1 s; the case's own 0.25 s */
    assert_double_equal(s.c[0].duration_s, 1.0, 0);
    assert_double_equal(s.c[1].duration_s, 0.25, 0);
    /* FDS's two knots, the other muscles held */
    assert_int_equal(s.c[1].S.n[MUS_FDS], 2);
    assert_double_equal(s.c[1].S.t_s[MUS_FDS][1], 0.1, 0);
    assert_double_equal(s.c[1].S.a[MUS_FDS][1], 0.5, 0);
    assert_int_equal(s.c[1].S.n[MUS_FDP], 0);
    exp_simulate_free(&s);
    unload();
    /* a scene without cases: its one run, "run", into trajectory.* */
    load("experiment = \"simulate\";\nduration_s = 0.5;\n", NULL);
    memset(&s, 0, sizeof s);
    assert_int_equal(exp_simulate_read(&in, &s, &err), 0);
    assert_int_equal(s.ncases, 1);
    assert_false(s.from_cases);
    assert_string_equal(s.c[0].name, "run");
    assert_false(s.c[0].own_trajectory);
    assert_double_equal(s.c[0].duration_s, 0.5, 0);
    exp_simulate_free(&s);
    unload();
}

/* Cases whose hand keys give equal specs share one load: the hand a case gets is, byte for byte, the model
 * its own spec loads (scene_case_hand, model_load), whether it was loaded for it or copied from the scene's or
 * an earlier case's; a case whose spec differs (another passive level, strength) gets its own. */
static void test_equal_case_hands_are_the_loaded_ones(void **state)
{
    (void)state;
    load("experiment = \"simulate\";\nduration_s = 0.1;\ncases = (\n  { name = \"a\"; passive = \"normal\"; },\n"
         "  { name = \"b\"; passive = \"high\"; },\n  { name = \"c\"; passive = \"high\"; },\n"
         "  { name = \"d\"; strength = 0.8; passive = \"high\"; }\n);\n",
         NULL);
    struct hand_model *own = calloc(1, sizeof *own);
    assert_non_null(own);
    for (int c = 0; c < 4; c++) {
        struct model_spec spec;
        struct hs_error err = {0};
        memset(&spec, 0, sizeof spec);
        memset(own, 0, sizeof *own);
        assert_int_equal(scene_case_hand(&sc, c, &spec, &err), 0);
        assert_int_equal(model_load(own, &spec, &err), 0);
        assert_ptr_not_equal(in.case_hand[c], in.hand); /* each case sets a hand key */
        assert_memory_equal(in.case_hand[c], own, sizeof *own);
    }
    /* not one model copied for all: the levels and the strength differ */
    assert_true(memcmp(in.case_hand[0]->passive, in.case_hand[1]->passive, sizeof in.case_hand[0]->passive) != 0);
    assert_true(in.case_hand[3]->muscle[MUS_FDS].F0_N < in.case_hand[2]->muscle[MUS_FDS].F0_N);
    free(own);
    unload();
}

static void test_common_settings(void **state)
{
    (void)state;
    /* --dt and --wall-limit over the scene's; the scene's when they are not given */
    struct run_opts opt = {.dt_s = 0.0005, .wall_limit_s = 7};
    load("experiment = \"darling_cole\";\ntime_step_ms = 2.0;\nwall_limit_s = 30.0;\ntitle = \"T\";\n", &opt);
    assert_double_equal(in.com.dt_s, 0.0005, 0);
    assert_double_equal(in.com.wall_limit_s, 7, 0);
    assert_string_equal(in.com.title, "T");
    assert_string_equal(in.com.scene_name, "spec");
    unload();
    load("experiment = \"darling_cole\";\ntime_step_ms = 2.0;\nwall_limit_s = 30.0;\n", NULL);
    assert_double_equal(in.com.dt_s, 0.002, 1e-18);
    assert_double_equal(in.com.wall_limit_s, 30, 0);
    assert_double_equal(in.com.traj_rate_hz, 200, 0); /* outputs.trajectory_rate_hz's default */
    struct hs_error err = {0};
    struct exp_darling_cole_spec d;
    assert_int_equal(exp_darling_cole_read(&in, &d, &err), 0);
    assert_double_equal(d.duration_s, 0.3, 0); /* darling_cole's default duration */
    assert_ptr_equal(d.m, in.hand);
    unload();
}

static void test_palmar_specs(void **state)
{
    (void)state;
    struct hs_error err = {0};
    load("experiment = \"palmar_dynamic\";\nrest_speed_cm_s = 2.0;\n"
         "thumb_apb_act = 0.5;\nobject = { kind = \"free_cylinder\"; length_cm = 10.0; z_cm = 3.0; };\n"
         "cases = (\n  { name = \"a\"; act_max = 0.4; object = { diameter_cm = 6.0; mass_kg = 0.9; x_cm = 10.5; y_cm = "
         "4.8; }; }\n);\n",
         NULL);
    static struct exp_palmar_dynamic_spec s;
    assert_int_equal(exp_palmar_dynamic_read(&in, &s, &err), 0);
    assert_double_equal(s.c[0].env.length_m, 0.10, 1e-15); /* the object's own length and height */
    assert_double_equal(s.c[0].env.centre_m[2], 0.03, 1e-15);
    assert_double_equal(s.ps.tp.epb, 0.79, 0); /* default: the opening criterion's level */
    assert_double_equal(s.ps.tp.apb, 0.5, 0);
    assert_double_equal(s.rest_speed_m_s, 0.02, 1e-15);
    assert_double_equal(s.duration_s, 2.0, 0); /* palmar_dynamic's default duration */
    assert_int_equal(s.ncases, 1);
    assert_double_equal(s.c[0].act_max, 0.4, 0);
    assert_double_equal(s.c[0].ei_act, 0, 0); /* default: EI off */
    assert_int_equal(s.c[0].env.kind, ENV_FREE_CYLINDER);
    assert_double_equal(s.c[0].env.radius_m, 0.03, 1e-15);
    assert_double_equal(s.c[0].env.centre_m[0], 0.105, 1e-15);
    assert_ptr_equal(s.c[0].m, in.hand);
    unload();
    load("experiment = \"palmar_fixed\";\nobject = { kind = \"fixed_cylinder\"; length_cm = 12.0; z_cm = 2.5; pads = "
         "[\"IPP\"]; };\n"
         "cases = (\n  { name = \"a\"; object = { diameter_cm = 4.0; mass_kg = 0.3; }; }\n);\n",
         NULL);
    static struct exp_palmar_fixed_spec f;
    assert_int_equal(exp_palmar_fixed_read(&in, &f, &err), 0);
    assert_double_equal(f.c[0].env.length_m, 0.12, 1e-15); /* palmar_fixed honours the object's keys */
    assert_double_equal(f.c[0].env.centre_m[2], 0.025, 1e-15);
    assert_int_equal(f.c[0].env.pad_enabled[PAD_IPP], 1);
    assert_int_equal(f.c[0].env.pad_enabled[PAD_WEB], 0);
    assert_double_equal(f.c[0].act_max, 1, 0);
    assert_double_equal(f.c[0].env.mass_kg, 0.3, 0);
    unload();
}

static void test_optimizer_specs(void **state)
{
    (void)state;
    struct hs_error err = {0};
    load("experiment = \"lateral_pinch\";\n" PLANE "starts = 3.0;\n", NULL);
    struct exp_lateral_pinch_spec l;
    assert_int_equal(exp_lateral_pinch_read(&in, &l, &err), 0);
    assert_int_equal(l.nangles, 5); /* 0, 10, 20, 30, 40 deg */
    assert_double_equal(l.fusion_deg[4], 40, 0);
    assert_double_equal(l.fusion_rad[2], PI / 9, 1e-15);
    assert_double_equal(l.settle_s, 1.5, 0);
    assert_int_equal(l.nstarts, 3);
    assert_int_equal(l.seed, 1);
    assert_int_equal(l.nfree, 6);
    assert_int_equal(l.free_muscle[0], MUS_FPL);
    assert_int_equal(l.free_muscle[5], MUS_EPL);
    assert_double_equal(l.env.plane_point_m[2], 0.03, 1e-15);
    unload();
    load("experiment = \"finger\";\nstarts = 4.0;\n"
         "cases = (\n  { name = \"tip\"; muscles = [\"FDS\", \"EI\"]; act_max = 0.5; target_deg = { MCP = 45.0; DIP = "
         "-9.0; }; },\n"
         "  { name = \"all\"; muscles = [\"all\"]; target_deg = { PIP = 90.0; }; }\n);\n",
         NULL);
    static struct exp_finger_spec fs;
    assert_int_equal(exp_finger_read(&in, &fs, &err), 0);
    assert_int_equal(fs.ncases, 2);
    const struct opt_task *t = &fs.c[0].task;
    assert_int_equal(t->kind, OPT_POSITION);
    assert_int_equal(t->nfree, 2);
    assert_int_equal(t->free_muscle[0], MUS_FDS);
    assert_int_equal(t->free_muscle[1], MUS_EI);
    assert_double_equal(t->act_max, 0.5, 0);
    assert_double_equal(t->base_act[MUS_APL], 0.3, 0); /* thumb_apl_act's default */
    assert_int_equal(t->nstarts, 4);
    assert_double_equal(t->quality_tol, 1.0, 0);
    assert_true(t->target[DOF_MCP_FLEX] && t->target[DOF_DIP_FLEX] && !t->target[DOF_PIP_FLEX]);
    assert_double_equal(t->target_rad[DOF_MCP_FLEX], PI / 4, 1e-15);
    assert_double_equal(t->target_rad[DOF_DIP_FLEX], -PI / 20, 1e-15);
    assert_int_equal(fs.c[1].task.nfree, MUS_COUNT);
    assert_double_equal(fs.c[1].task.act_max, 1, 0);
    unload();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_simulate_refusals),
        cmocka_unit_test(test_other_experiments_refusals),
        cmocka_unit_test(test_simulate_spec),
        cmocka_unit_test(test_common_settings),
        cmocka_unit_test(test_equal_case_hands_are_the_loaded_ones),
        cmocka_unit_test(test_palmar_specs),
        cmocka_unit_test(test_optimizer_specs),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
