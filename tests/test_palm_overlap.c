/* test_palm_overlap.c: a cylinder that starts inside the palm is an input error (exit 2) naming the
 * scene file, the line and key of its position, and how deep it is in the palm; one that touches the
 * palm (up to ENV_PALM_TOUCH_M deep) is accepted; the shipped palmar scenes pass. The geometry
 * (contact_box_zcylinder_depth, env_palm_box) against hand calculations; the refusal through the
 * handsim binary ($HANDSIM, default ./build/handsim), by `check` and by `run`. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "handsim_run.h"
#include "contact.h"
#include "env.h"
#include "model.h"
#include "scene.h"
#include <math.h>
#include <sys/stat.h>

static char dir[256];

static int setup(void **state)
{
    (void)state;
    return make_tmp(dir, sizeof dir, "palm") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(dir);
    return 0;
}

/* The unit box [0, 1]^3 against cylinders along Z, each worked by hand (the formulas of contact.h). */
static void test_box_cylinder_by_hand(void **state)
{
    (void)state;
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    int ax = -1;
    /* axis point (2, 2) off the corner (1, 1) by sqrt 2, radius 2: 2 - sqrt 2 deep, out along X (dx = dy) */
    assert_true(fabs(contact_box_zcylinder_depth(lo, hi, 2, 2, 2, 0, 1, &ax) - (2 - sqrt(2))) < 1e-12);
    assert_int_equal(ax, 0);
    /* axis point inside, 0.3 from the side y = 0, radius 0.1: 0.4 to clear that side */
    assert_true(fabs(contact_box_zcylinder_depth(lo, hi, 0.5, 0.3, 0.1, -5, 5, &ax) - 0.4) < 1e-12);
    assert_int_equal(ax, 1);
    /* deep in X-Y (0.6) but only z 0.9..1 shared: 0.1 along Z */
    assert_true(fabs(contact_box_zcylinder_depth(lo, hi, 0.5, 0.5, 0.1, 0.9, 3, &ax) - 0.1) < 1e-12);
    assert_int_equal(ax, 2);
    /* 1 apart in X-Y and 1 apart in Z: -sqrt 2 */
    assert_true(fabs(contact_box_zcylinder_depth(lo, hi, 3, 0.5, 1, 2, 3, &ax) + sqrt(2)) < 1e-12);
    /* surface on the face x = 1: exactly 0 */
    assert_true(fabs(contact_box_zcylinder_depth(lo, hi, 1.5, 0.5, 0.5, 0, 1, &ax)) < 1e-12);
    assert_int_equal(ax, 0);
}

/* The palm box from the tables: index MCP x 9.1 cm (bases.tsv), web palm point (8.3, 1.0, 2.9) cm
 * (contact.tsv), HB 9 cm; a hand 1.2 times the reference (22.8 x 10.8 cm) scales every face. */
static void test_palm_box_from_tables(void **state)
{
    (void)state;
    static struct hand_model m;
    struct model_spec spec;
    model_spec_default(&spec);
    struct hs_error err = {0};
    const double want[2][6] = {{0, 9.1, -1.0, 1.0, 2.9 - 9.0, 2.9},
                               {0, 9.1 * 1.2, -1.2, 1.2, 2.9 * 1.2 - 10.8, 2.9 * 1.2}};
    for (int k = 0; k < 2; k++) {
        if (k) spec.hand_length_m = 0.228, spec.hand_breadth_m = 0.108;
        assert_int_equal(model_load(&m, &spec, &err), HS_OK);
        double lo[3], hi[3];
        env_palm_box(&m, lo, hi);
        for (int i = 0; i < 3; i++) {
            assert_true(fabs(100 * lo[i] - want[k][2 * i]) < 1e-9);
            assert_true(fabs(100 * hi[i] - want[k][2 * i + 1]) < 1e-9);
        }
    }
    /* a plane is not checked */
    struct environment e = environment_default();
    e.kind = ENV_PLANE;
    int ax = 0;
    assert_true(env_palm_overlap(&m, &e, &ax) == -INFINITY);
    assert_int_equal(ax, -1);
}

/* The shipped scenes with a user-placed cylinder start clear of the palm; measured, the nearest is
 * palmar_dynamic case 1 (4 cm at (9.5, 3.8) cm: 3.8 - 2 - 1.0 = 0.8 cm above the palmar surface, 0.83
 * cm from the box's corner). And `handsim check` accepts every scenes/palmar_*.cfg. */
static void test_shipped_scenes_clear(void **state)
{
    (void)state;
    static const char *const scenes[] = {"scenes/palmar_dynamic.cfg", "scenes/palmar_replay.cfg"};
    double nearest_m = INFINITY;
    for (size_t i = 0; i < sizeof scenes / sizeof *scenes; i++) {
        static struct scene sc;
        struct hs_error err = {0};
        assert_int_equal(scene_load(scenes[i], ".", &sc, &err), HS_OK);
        for (int c = 0; c < (sc.ncases ? sc.ncases : 1); c++) {
            struct model_spec spec = sc.hand;
            struct environment env = sc.object;
            if (sc.ncases) {
                assert_int_equal(scene_case_hand(&sc, c, &spec, &err), HS_OK);
                assert_int_equal(scene_case_object(&sc, c, &env, &err), HS_OK);
            }
            static struct hand_model m;
            assert_int_equal(model_load(&m, &spec, &err), HS_OK);
            double d = env_palm_overlap(&m, &env, NULL);
            assert_true(d < -ENV_PALM_TOUCH_M);
            if (-d < nearest_m) nearest_m = -d;
        }
        scene_free(&sc);
    }
    /* palmar_dynamic case 1: sqrt(0.4^2 + 2.8^2) - 2 = 0.8284 cm */
    assert_true(fabs(100 * nearest_m - (hypot(0.4, 2.8) - 2)) < 1e-9);
    static const char *const checked[] = {"scenes/palmar_dynamic.cfg", "scenes/palmar_fixed.cfg",
                                          "scenes/palmar_replay.cfg"};
    char errf[400];
    snprintf(errf, sizeof errf, "%s/check.err", dir);
    for (size_t i = 0; i < sizeof checked / sizeof *checked; i++) {
        const char *args[] = {"check", checked[i], NULL};
        assert_int_equal(handsim_run(args, errf, 60), 0);
    }
}

/* A palmar_dynamic scene with extra keys in the scene's object (line 3) and in its one case's object
 * (line 5), written to dir/name. */
static void write_scene(const char *name, const char *scene_obj, const char *case_obj, char *path, size_t n)
{
    snprintf(path, n, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f,
            "experiment = \"palmar_dynamic\";\n"
            "@include \"hand/default.cfg\"\n"
            "object = { kind = \"free_cylinder\"; length_cm = 12.0; z_cm = 2.0; %s };\n"
            "cases = (\n"
            "  { name = \"a\"; ei_act = 0.1; object = { diameter_cm = 4.0; mass_kg = 0.3; %s }; }\n"
            ");\n",
            scene_obj, case_obj);
    assert_int_equal(fclose(f), 0);
}

/* handsim `cmd` on the scene; its exit status, stderr into *msg (caller frees) */
static int run_on(const char *cmd, const char *scene, char **msg)
{
    char errf[400], out[400];
    snprintf(errf, sizeof errf, "%s/run.err", dir);
    snprintf(out, sizeof out, "%s/out", dir);
    const char *check[] = {"check", scene, NULL}, *run[] = {"run", scene, "-o", out, NULL};
    int rc = handsim_run(strcmp(cmd, "check") == 0 ? check : run, errf, 120);
    *msg = read_all(errf, NULL);
    assert_non_null(*msg);
    return rc;
}

/* The 4 cm cylinder at x = 7 cm over the palm (palmar surface Y = 1.0 cm): its lowest line at
 * y_cm - 2 cm. 0.2 and 0.15 cm deep are refused at the case's y_cm (line 5), naming the depth; 0.05
 * cm deep (half a millimetre: within the 1 mm of touching) and exactly touching are accepted. */
static void test_refused_at_the_key(void **state)
{
    (void)state;
    static const struct {
        const char *y;
        int status;
        const char *depth;
    } c[] = {
        {"2.8", HS_EINPUT, "0.20 cm deep inside the palm"},
        {"2.85", HS_EINPUT, "0.15 cm deep inside the palm"},
        {"2.95", HS_OK, NULL},
        {"3.0", HS_OK, NULL},
    };
    for (size_t i = 0; i < sizeof c / sizeof *c; i++) {
        char path[400], obj[64], *msg;
        snprintf(obj, sizeof obj, "x_cm = 7.0; y_cm = %s;", c[i].y);
        write_scene("placed.cfg", "", obj, path, sizeof path);
        int rc = run_on("check", path, &msg);
        if (rc != (int)c[i].status) print_error("y_cm = %s: exit %d, stderr: %s\n", c[i].y, rc, msg);
        assert_int_equal(rc, c[i].status);
        if (c[i].depth) {
            char where[480];
            snprintf(where, sizeof where, "%s:5: object.y_cm: ", path);
            if (!strstr(msg, where) || !strstr(msg, c[i].depth)) print_error("stderr: %s\n", msg);
            assert_non_null(strstr(msg, where));
            assert_non_null(strstr(msg, c[i].depth));
        }
        free(msg);
    }
}

/* The position set at the scene level (line 3) is named there; none set at all (the centre at the
 * wrist, x = y = 0: 2 cm deep, the shortest way out along X past the wrist's face) names x_cm at
 * the case's object group. `run` refuses as `check` does, before publishing anything. */
static void test_refused_where_the_position_is(void **state)
{
    (void)state;
    char path[400], where[480], *msg;
    write_scene("scene_level.cfg", "x_cm = 7.0; y_cm = 2.5;", "", path, sizeof path);
    assert_int_equal(run_on("check", path, &msg), HS_EINPUT);
    snprintf(where, sizeof where, "%s:3: object.y_cm: ", path);
    if (!strstr(msg, where)) print_error("stderr: %s\n", msg);
    assert_non_null(strstr(msg, where));
    assert_non_null(strstr(msg, "0.50 cm deep inside the palm"));
    free(msg);
    write_scene("unplaced.cfg", "", "", path, sizeof path);
    assert_int_equal(run_on("check", path, &msg), HS_EINPUT);
    snprintf(where, sizeof where, "%s:5: object.x_cm: ", path);
    if (!strstr(msg, where)) print_error("stderr: %s\n", msg);
    assert_non_null(strstr(msg, where));
    assert_non_null(strstr(msg, "2.00 cm deep inside the palm"));
    free(msg);
    write_scene("run.cfg", "", "x_cm = 7.0; y_cm = 2.8;", path, sizeof path);
    assert_int_equal(run_on("run", path, &msg), HS_EINPUT);
    assert_non_null(strstr(msg, "0.20 cm deep inside the palm"));
    free(msg);
    char out[400];
    snprintf(out, sizeof out, "%s/out", dir);
    struct stat st;
    assert_true(stat(out, &st) != 0);
}


/* A simulate scene's cylinder (no cases: the scene's object) is checked the same way, at its line. */
static void test_simulate_refused_too(void **state)
{
    (void)state;
    char path[400], where[480], *msg;
    snprintf(path, sizeof path, "%s/sim.cfg", dir);
    write_text_or_fail(
        path, "experiment = \"simulate\";\nduration_s = 0.1;\nobject = { kind = \"free_cylinder\"; "
              "diameter_cm = 4.0; length_cm = 12.0; mass_kg = 0.2;\n  x_cm = 7.0; y_cm = 2.5; z_cm = 2.0; };\n");
    assert_int_equal(run_on("check", path, &msg), HS_EINPUT);
    snprintf(where, sizeof where, "%s:4: object.y_cm: the scene's object: ", path);
    if (!strstr(msg, where)) print_error("stderr: %s\n", msg);
    assert_non_null(strstr(msg, where));
    assert_non_null(strstr(msg, "0.50 cm deep inside the palm"));
    free(msg);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_cylinder_by_hand),          cmocka_unit_test(test_palm_box_from_tables),
        cmocka_unit_test(test_shipped_scenes_clear),          cmocka_unit_test(test_refused_at_the_key),
        cmocka_unit_test(test_refused_where_the_position_is), cmocka_unit_test(test_simulate_refused_too),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
