/* test_sweep.c: parameter sweeps (sweep.h), the sweep file and its expansion: a grid into variants with the
 * right values in their scene.cfg; data-table targets in a private copy of the data folder (the originals never
 * written); reproducible random draws; errors naming the sweep file's line; a folder the sweep did not write
 * refused; the case key. The running of a sweep is test_sweep_run.c. The base scene is scenes/isometric.cfg
 * (milliseconds per run). Every test works in its own mkdtemp folder, removed afterwards. */
#define _XOPEN_SOURCE 700 /* mkdtemp, realpath */

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "sweep_fixture.h"


static void test_grid_expands_to_nine_scenes(void **state)
{
    struct fx *f = *state;
    write_grid(f, "0.5, 1.0, 2.0");
    static struct sweep sw;
    struct hs_error err = {0};
    assert_int_equal(sweep_load(f->sweep, g_repo, &sw, &err), HS_OK);
    assert_int_equal(sw.nvariants, 9);
    assert_int_equal(sw.nparams, 2);
    const double S[3] = {0.5, 1.0, 2.0}, L[3] = {17, 19, 21};
    int seen[3][3] = {{0}};
    for (int v = 0; v < 9; v++) {
        char dir[256], path[300];
        snprintf(dir, sizeof dir, "%s/runs/%04d", f->out, v);
        int changed = 0;
        assert_int_equal(sweep_write_variant(&sw, v, dir, g_repo, &changed, &err), HS_OK);
        assert_int_equal(changed, 1);
        /* the written scene, read back as a scene reader would */
        config_t c;
        config_init(&c);
        snprintf(path, sizeof path, "%s/scene.cfg", dir);
        assert_int_equal(config_read_file(&c, path), CONFIG_TRUE);
        double s = cfg_num(&c, "hand.strength"), l = cfg_num(&c, "hand.hand_length_cm");
        assert_double_equal(cfg_num(&c, "hand.hand_breadth_cm"), 9.0, 0); /* the base's other keys kept */
        config_destroy(&c);
        /* grid order: the first parameter outermost */
        assert_double_equal(s, S[v / 3], 0);
        assert_double_equal(l, L[v % 3], 1e-12);
        assert_double_equal(sweep_value_of(&sw, v, 0)->num, s, 0);
        seen[v / 3][v % 3]++;
        /* rewriting the same variant changes nothing (what restart relies on) */
        assert_int_equal(sweep_write_variant(&sw, v, dir, g_repo, &changed, &err), HS_OK);
        assert_int_equal(changed, 0);
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) assert_int_equal(seen[i][j], 1);
    sweep_free(&sw);
}

static void test_scene_paths_create_and_reach_lists(void **state)
{
    struct fx *f = *state;
    char text[4096];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/palmar_dynamic.cfg\";\n"
             "parameters = (\n"
             "  { key = \"cases.*.object.diameter_cm\"; name = \"dd\"; op = \"add\"; values = [1.0];\n"
             "    with = ( { key = \"cases.*.object.y_cm\"; op = \"add\"; gain = 0.5; } ); },\n"
             "  { key = \"cases.[2].act_max\"; values = [0.5]; },\n"
             "  { key = \"hand.passive\"; values = [\"high\"]; },\n"
             "  { key = \"wall_limit_s\"; values = [100]; }\n"
             ");\n",
             g_repo);
    write_file(f->sweep, text);
    static struct sweep sw;
    struct hs_error err = {0};
    int rc = sweep_load(f->sweep, g_repo, &sw, &err);
    if (rc) fprintf(stderr, "%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    assert_int_equal(rc, HS_OK);
    char dir[256], path[300];
    snprintf(dir, sizeof dir, "%s/v0", f->root);
    int changed;
    assert_int_equal(sweep_write_variant(&sw, 0, dir, g_repo, &changed, &err), HS_OK);
    config_t c;
    config_init(&c);
    snprintf(path, sizeof path, "%s/scene.cfg", dir);
    assert_int_equal(config_read_file(&c, path), CONFIG_TRUE);
    /* case 1 (index 0): 4 cm at y 3.8 -> 5 cm at y 4.3; case 6 (index 5): 8 cm -> 9 cm, y 5.8 -> 6.3 */
    assert_double_equal(cfg_num(&c, "cases.[0].object.diameter_cm"), 5.0, 1e-12);
    assert_double_equal(cfg_num(&c, "cases.[0].object.y_cm"), 4.3, 1e-12);
    assert_double_equal(cfg_num(&c, "cases.[5].object.diameter_cm"), 9.0, 1e-12);
    assert_double_equal(cfg_num(&c, "cases.[5].object.y_cm"), 6.3, 1e-12);
    assert_double_equal(cfg_num(&c, "cases.[0].object.x_cm"), 9.5, 1e-12); /* untouched */
    assert_double_equal(cfg_num(&c, "cases.[2].act_max"), 0.5, 0);
    assert_double_equal(cfg_num(&c, "cases.[1].act_max"), 1.0, 0);
    assert_string_equal(config_setting_get_string(config_lookup(&c, "hand.passive")), "high");
    assert_double_equal(cfg_num(&c, "wall_limit_s"), 100, 0); /* created at the root */
    config_destroy(&c);
    sweep_free(&sw);
}

/* Errors name the sweep file and the line of the offending key. */
static void test_bad_paths_name_the_line(void **state)
{
    struct fx *f = *state;
    static const struct {
        const char *param, *msg;
    } bad[] = {
        {"{ key = \"objekt.z_cm\"; values = [1.0]; }", "no such group"},
        {"{ key = \"cases.[0].act_max\"; values = [1.0]; }", "no such group"}, /* isometric has no cases */
        {"{ key = \"hand\"; values = [1.0]; }", "group or list"},
        {"{ key = \"hand.nonesuch\"; op = \"scale\"; values = [1.0]; }", "nothing to scale"},
        {"{ key = \"data:muscles/moment_arms.tsv:XYZ:dof1\"; values = [1.0]; }", "no row 'XYZ'"},
        {"{ key = \"data:muscles/moment_arms.tsv:FPL:dof9\"; values = [1.0]; }", "no column 'dof9'"},
        {"{ key = \"hand.strength\"; distribution = \"normal\"; mean = 1.0; sd = 0.1; }", "mode = \"random\""},
        {"{ key = \"hand.strength\"; range = [0.5, 1.0]; }", "steps"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        char text[4096];
        snprintf(text, sizeof text,
                 "base = \"%s/scenes/isometric.cfg\";\nparameters = (\n  { key = \"hand.strength\"; values = [1.0]; "
                 "},\n  %s\n);\n",
                 g_repo, bad[i].param);
        write_file(f->sweep, text);
        static struct sweep sw;
        struct hs_error err = {0};
        assert_int_equal(sweep_load(f->sweep, g_repo, &sw, &err), HS_EINPUT);
        if (!strstr(err.msg, bad[i].msg)) fprintf(stderr, "case %zu: %s\n", i, err.msg);
        assert_non_null(strstr(err.msg, bad[i].msg));
        assert_string_equal(err.file, f->sweep);
        assert_int_equal(err.line, 4);
    }
    /* a key the scene does not know (created by the sweep, refused by handsim check): exit 2 at its line */
    char text[4096], errf[160];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nparameters = (\n\n  { key = \"hand.strenght\"; values = [1.0, 2.0]; "
             "}\n);\n",
             g_repo);
    write_file(f->sweep, text);
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, f->out), 2);
    char *e = fs_read_whole_file(errf, NULL), want[256];
    snprintf(want, sizeof want, "%s:4: hand.strenght:", f->sweep);
    assert_non_null(e);
    if (!strstr(e, want)) fprintf(stderr, "%s", e);
    assert_non_null(strstr(e, want));
    free(e);
}

static void test_data_targets_use_a_private_copy(void **state)
{
    struct fx *f = *state;
    char text[4096];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\n"
             "parameters = (\n"
             "  { key = \"data:muscles/moment_arms.tsv:FPL:*\"; name = \"FPL\"; op = \"scale\"; values = [1.2]; },\n"
             "  { key = \"data:scenes/hand/contact.tsv:lateral_centre_x_cm:value\"; name = \"dx\"; op = \"add\"; "
             "values = [-0.2]; },\n"
             "  { key = \"data:muscles/muscles.tsv:abbr=FDS:F0_N\"; name = \"FDS_F0\"; values = [12.5]; }\n"
             ");\n",
             g_repo);
    write_file(f->sweep, text);
    char orig_arms[PATH_MAX + 32], orig_contact[PATH_MAX + 32];
    snprintf(orig_arms, sizeof orig_arms, "%s/muscles/moment_arms.tsv", g_repo);
    snprintf(orig_contact, sizeof orig_contact, "%s/scenes/hand/contact.tsv", g_repo);
    char *before_a = fs_read_whole_file(orig_arms, NULL), *before_c = fs_read_whole_file(orig_contact, NULL);
    assert_non_null(before_a);
    static struct sweep sw;
    struct hs_error err = {0};
    assert_int_equal(sweep_load(f->sweep, g_repo, &sw, &err), HS_OK);
    char dir[256], path[400];
    snprintf(dir, sizeof dir, "%s/v0", f->root);
    int changed;
    assert_int_equal(sweep_write_variant(&sw, 0, dir, g_repo, &changed, &err), HS_OK);
    /* FPL 0.83 0.85 1.0 0.98 x 1.2; FDP untouched; the note column and comments kept */
    snprintf(path, sizeof path, "%s/data/muscles/moment_arms.tsv", dir);
    char *a = fs_read_whole_file(path, NULL);
    assert_non_null(a);
    assert_non_null(strstr(a, "\nFPL\t0.996\t1.02\t1.2\t1.176\t"));
    assert_non_null(strstr(a, "\nFDP\t1.11\t0.11\t0.79\t0.41\t"));
    assert_non_null(strstr(a, "transcription loss"));
    assert_int_equal(strlen(a),
                     strlen(before_a) + 2); /* "0.83" -> "0.996", "0.85" -> "1.02", "1.0" -> "1.2", "0.98" -> "1.176" */
    snprintf(path, sizeof path, "%s/data/scenes/hand/contact.tsv", dir);
    char *c = fs_read_whole_file(path, NULL);
    assert_non_null(strstr(c, "\nlateral_centre_x_cm\t1.1\tdocs/model.md"));
    /* a row chosen by another column than the first */
    snprintf(path, sizeof path, "%s/data/muscles/muscles.tsv", dir);
    char *m = fs_read_whole_file(path, NULL);
    assert_non_null(m);
    const char *fds = strstr(m, "\tFDS\tindex\t");
    assert_non_null(fds);
    int tabs = 0;
    const char *q = fds;
    for (; *q && tabs < 6; q++) tabs += *q == '\t'; /* abbr digit a b C | F0_N */
    assert_true(strncmp(q, "12.5\t", 5) == 0);
    free(m);
    /* the rest of the data folder: links to the originals */
    struct stat st;
    snprintf(path, sizeof path, "%s/data/muscles/muscles.tsv", dir);
    assert_int_equal(lstat(path, &st), 0);
    assert_true(S_ISREG(st.st_mode)); /* rewritten */
    snprintf(path, sizeof path, "%s/data/muscles/tendons.tsv", dir);
    assert_int_equal(lstat(path, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    snprintf(path, sizeof path, "%s/data/scenes/hand/segments.tsv", dir);
    assert_int_equal(lstat(path, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    /* and the originals are as they were */
    char *after_a = fs_read_whole_file(orig_arms, NULL), *after_c = fs_read_whole_file(orig_contact, NULL);
    assert_string_equal(after_a, before_a);
    assert_string_equal(after_c, before_c);
    free(a);
    free(c);
    free(before_a);
    free(before_c);
    free(after_a);
    free(after_c);
    sweep_free(&sw);
}

static void test_random_draws_are_reproducible(void **state)
{
    struct fx *f = *state;
    char text[4096];
    for (int seed = 1; seed <= 2; seed++) {
        snprintf(text, sizeof text,
                 "base = \"%s/scenes/isometric.cfg\";\nmode = \"random\"; draws = 400; seed = %d;\n"
                 "parameters = (\n"
                 "  { key = \"hand.hand_length_cm\"; distribution = \"normal\"; mean = 19.0; sd = 1.0; min = 17.0; },\n"
                 "  { key = \"hand.strength\"; range = [0.8, 1.2]; },\n"
                 "  { key = \"hand.passive\"; values = [\"normal\", \"high\"]; }\n);\n",
                 g_repo, seed);
        write_file(f->sweep, text);
        static struct sweep a, b;
        struct hs_error err = {0};
        assert_int_equal(sweep_load(f->sweep, g_repo, &a, &err), HS_OK);
        assert_int_equal(sweep_load(f->sweep, g_repo, &b, &err), HS_OK);
        assert_int_equal(a.nvariants, 400);
        double m = 0, s2 = 0, lo = 1e9;
        int high = 0;
        for (int v = 0; v < 400; v++) {
            for (int p = 0; p < 3; p++) {
                assert_memory_equal(sweep_value_of(&a, v, p), sweep_value_of(&b, v, p), sizeof(struct sweep_value));
            }
            double x = sweep_value_of(&a, v, 0)->num, y = sweep_value_of(&a, v, 1)->num;
            m += x / 400, s2 += x * x / 400;
            if (x < lo) lo = x;
            assert_true(y >= 0.8 && y <= 1.2);
            high += strcmp(sweep_value_of(&a, v, 2)->str, "high") == 0;
        }
        assert_true(lo >= 17.0);           /* truncated */
        assert_true(fabs(m - 19.0) < 0.2); /* a normal of sd 1, truncated 2 sd below: mean ~19.06 */
        assert_true(fabs(sqrt(s2 - m * m) - 1.0) < 0.15);
        assert_true(high > 150 && high < 250);
        static double first;
        if (seed == 1) first = sweep_value_of(&a, 0, 0)->num;
        else assert_true(first != sweep_value_of(&a, 0, 0)->num); /* another seed, other draws */
        sweep_free(&a);
        sweep_free(&b);
    }
}

/* ---- the whole program ---------------------------------------------------------------------- */

/* results.tsv of variant v: the FDP force */
static void test_sweep_file_errors_named(void **state)
{
    struct fx *f = *state;
    char errf[160], text[1024];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    struct {
        const char *sweep, *want;
    } cases[] = {
        {"base = \"s.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n",
         "s.cfg:1: base: names this sweep file itself"},
        {"base = \"base.cfg\";\nparameters = ( { key = \"title\"; values = [\"a\\tb\"]; } );\n",
         "s.cfg:2: values: entry 1 is not a number, bool or string (< 64 characters, no tab or line break)"},
        {"base = \"base.cfg\";\nparameters = ( { key = \"title\"; values = [\"a\\nb\"]; } );\n",
         "s.cfg:2: values: entry 1"},
        {"base = \"inc.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n",
         "inc.cfg:2: @include: 'folder' is a folder"},
        {"base = \"none.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n",
         "s.cfg:1: base: cannot open the base scene (looked for "},
    };
    char path[300];
    snprintf(path, sizeof path, "%s/base.cfg", f->root);
    write_file(path, "experiment = \"isometric\";\nhand = { strength = 1.0; };\n");
    snprintf(path, sizeof path, "%s/inc.cfg", f->root);
    write_file(path, "experiment = \"isometric\";\n@include \"folder\"\n");
    snprintf(path, sizeof path, "%s/folder", f->root);
    assert_int_equal(mkdir(path, 0777), 0);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        snprintf(text, sizeof text, "%s", cases[i].sweep);
        write_file(f->sweep, text);
        assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, f->out), 2);
        char *e = fs_read_whole_file(errf, NULL);
        if (!strstr(e, cases[i].want)) fprintf(stderr, "case %zu: %s\n", i, e);
        assert_non_null(strstr(e, cases[i].want));
        assert_int_equal(strchr(e, '\n') - e + 1, (long)strlen(e)); /* one line */
        free(e);
    }
}

/* A sweep writes only into a new, empty or sweep folder: -o naming a project folder is refused
 * (exit 2) and nothing is added to it; the sweep's own folder is reused. */
static void test_sweep_refuses_a_foreign_folder(void **state)
{
    struct fx *f = *state;
    write_grid(f, "1.0");
    char proj[200], path[300];
    snprintf(proj, sizeof proj, "%s/proj", f->root);
    assert_int_equal(mkdir(proj, 0777), 0);
    snprintf(path, sizeof path, "%s/thesis.tex", proj);
    write_file(path, "years of work");
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s -q", f->sweep, proj), 2);
    file_has(errf, "holds 'thesis.tex', which is not this sweep's", NULL);
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --slurm", f->sweep, proj), 2);
    DIR *d = opendir(proj);
    int n = 0;
    for (struct dirent *de; (de = readdir(d));) n += de->d_name[0] != '.';
    closedir(d);
    assert_int_equal(n, 1); /* thesis.tex only */
    assert_int_equal(sh(NULL, "$H sweep %s -o %s -q && $H sweep %s -o %s -q", f->sweep, f->out, f->sweep, f->out), 0);
}

/* case = NAME: every variant runs that case alone (run --case), so sweep.tsv holds its rows and no other
 * case's; a case that names nothing is refused at its line. */
static void test_case_key_runs_one_case(void **state)
{
    struct fx *f = *state;
    char text[2048];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/lateral_pinch.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "case = \"alternative\";\n",
             g_repo);
    write_file(f->sweep, text);
    assert_int_equal(sh(NULL, "$H sweep %s -o %s --jobs 1 -q", f->sweep, f->out), 0);
    char path[300];
    snprintf(path, sizeof path, "%s/sweep.tsv", f->out);
    char *tsv = fs_read_whole_file(path, NULL);
    assert_non_null(tsv);
    int rows = 0, other = 0;
    for (char *line = strtok(tsv, "\n"); line; line = strtok(NULL, "\n")) {
        if (strncmp(line, "0000\tok\t", 8) != 0) continue;
        rows++;
        other += strstr(line, "\talternative\t") == NULL;
    }
    free(tsv);
    assert_true(rows > 0);
    assert_int_equal(other, 0);
    snprintf(text, sizeof text,
             "base = \"%s/scenes/lateral_pinch.cfg\";\nparameters = ( { key = \"hand.strength\"; values = [1.0]; } );\n"
             "case = \"\";\n",
             g_repo);
    write_file(f->sweep, text);
    char errf[160];
    snprintf(errf, sizeof errf, "%s/err.txt", f->root);
    assert_int_equal(sh(errf, "$H sweep %s -o %s/bad -q", f->sweep, f->root), 2);
    char *e = fs_read_whole_file(errf, NULL);
    assert_non_null(e);
    assert_non_null(strstr(e, ":3: case: "));
    free(e);
}

/* A case the model cannot compute is lost, not the run (src/io/lost_line.h), and a registry sweep says why
 * each figure failed. The finger scene's thumb is held aside by APL alone: at a strength of 2.5 and APL 1.0 on
 * the normal passive level it rests on its abduction stop (CMC_add -43 deg). A case whose free muscles include
 * one that crosses the thumb (EPB) keeps the thumb's stops as constraints, and EPB only abducts further: no
 * pattern is feasible and the case is lost. The index-only case does not constrain the thumb it cannot move
 * and is solved (before, the thumb's stop made it infeasible too, and the first case's failure lost the run). */
int main(void)
{
    if (!getcwd(g_repo, sizeof g_repo)) return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_grid_expands_to_nine_scenes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_scene_paths_create_and_reach_lists, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_paths_name_the_line, setup, teardown),
        cmocka_unit_test_setup_teardown(test_data_targets_use_a_private_copy, setup, teardown),
        cmocka_unit_test_setup_teardown(test_random_draws_are_reproducible, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sweep_file_errors_named, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sweep_refuses_a_foreign_folder, setup, teardown),
        cmocka_unit_test_setup_teardown(test_case_key_runs_one_case, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}