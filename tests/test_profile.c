/* test_profile.c: a patient profile (a hand group in its own file, @included by a scene): hand size,
 * the passive level of the whole hand, levels per DoF (hand.passive_dof) and rows fitted to one person
 * (hand.passive_rows, resolved beside the profile); the model built from it holds exactly those rows.
 * A muscle's activation bound (hand.activation_max): the statics, the time step and the optimizer see
 * exactly the capped activation (a capped unit commanded to 1 is the uncapped unit at its cap; a
 * denervated unit is absent). Bad profiles give file:line: key and exit 2 from handsim check. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "handsim_run.h"
#include "model.h"
#include "optimize.h"
#include "passive.h"
#include "scene.h"
#include "sim.h"
#include "statics.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

static char tmp[512];
static struct passive_params table[PASSIVE_LEVEL_COUNT][DOF_COUNT];

static int setup(void **state)
{
    (void)state;
    struct hs_error err = {0};
    if (!make_tmp(tmp, sizeof tmp, "profile")) return -1;
    return passive_load("scenes/hand/passive.tsv", table, &err);
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static int same_params(const struct passive_params *a, const struct passive_params *b)
{
    return memcmp(a, b, sizeof *a) == 0;
}

static void test_example_profile(void **state)
{
    (void)state;
    static struct scene sc;
    static struct hand_model m;
    struct hs_error err = {0};
    int rc = scene_load("tests/scenes/profile_example.cfg", ".", &sc, &err);
    if (!rc) rc = model_load(&m, &sc.hand, &err);
    if (rc) print_error("%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    assert_int_equal(rc, HS_OK);
    assert_true(fabs(m.hand_length_m - 0.18) < 1e-12 && fabs(m.hand_breadth_m - 0.085) < 1e-12);
    /* the fitted MCP row, read on its own */
    struct passive_params rows[DOF_COUNT];
    int have[DOF_COUNT] = {0};
    assert_int_equal(passive_load_rows("scenes/hand/examples/mcp_high_fit.tsv", rows, have, &err), HS_OK);
    for (int d = 0; d < DOF_COUNT; d++) assert_int_equal(have[d], d == DOF_MCP_FLEX);
    for (int d = 0; d < DOF_COUNT; d++) {
        const struct passive_params *want = d == DOF_MCP_FLEX                        ? &rows[d]
                                            : d == DOF_PIP_FLEX || d == DOF_DIP_FLEX ? &table[PASSIVE_INTERMEDIATE][d]
                                                                                     : &table[PASSIVE_HIGH][d];
        assert_true(same_params(&m.passive[d], want));
    }
    /* the fitted row is not the table's high row it was generated from (it is a fit to noisy data) */
    assert_false(same_params(&rows[DOF_MCP_FLEX], &table[PASSIVE_HIGH][DOF_MCP_FLEX]));
    /* the activation bounds: FDS 0.4, EPL denervated, every other unit free */
    for (int u = 0; u < MUS_COUNT; u++) {
        assert_int_equal(m.act_cap_set[u], u == MUS_FDS || u == MUS_EPL);
        assert_true(model_activation(&m, u, 1.0) == (u == MUS_FDS ? 0.4 : u == MUS_EPL ? 0.0 : 1.0));
        assert_true(model_activation(&m, u, 0.3) == (u == MUS_EPL ? 0.0 : 0.3));
    }
    scene_free(&sc);
}


/* Unit u capped at cap; everything else as the default hand. */
static void capped_model(struct hand_model *m, int u, double cap)
{
    struct model_spec sp;
    model_spec_default(&sp);
    if (u >= 0) sp.act_cap_set[u] = 1, sp.act_cap[u] = cap;
    struct hs_error err = {0};
    assert_int_equal(model_load(m, &sp, &err), HS_OK);
}

static struct static_result settle(const struct hand_model *m, const double act[MUS_COUNT])
{
    double q0[DOF_COUNT] = {0};
    struct static_result r;
    struct hs_error err = {0};
    assert_int_equal(statics_solve(m, NULL, act, q0, &r, &err), HS_OK);
    assert_true(r.converged);
    return r;
}

static void test_activation_cap_statics_and_step(void **state)
{
    (void)state;
    static struct hand_model free_m, capped, denerv;
    capped_model(&free_m, -1, 0);
    capped_model(&capped, MUS_FDS, 0.4);
    capped_model(&denerv, MUS_FDP, 0);
    double full[MUS_COUNT] = {0}, at_cap[MUS_COUNT] = {0};
    full[MUS_FDS] = full[MUS_FDP] = 1;
    at_cap[MUS_FDS] = 0.4, at_cap[MUS_FDP] = 1;
    /* FDS capped at 0.4 and commanded to 1 is the free hand with FDS at 0.4, to the last bit */
    struct static_result a = settle(&capped, full), b = settle(&free_m, at_cap), c = settle(&free_m, full);
    assert_memory_equal(a.q_rad, b.q_rad, sizeof a.q_rad);
    assert_true(a.muscle_force_N[MUS_FDS] == b.muscle_force_N[MUS_FDS]);
    assert_true(fabs(a.q_rad[DOF_PIP_FLEX] - c.q_rad[DOF_PIP_FLEX]) > 1 * HS_DEG); /* and the cap matters */
    /* a denervated FDP: no force, the posture of FDS alone */
    double fds_only[MUS_COUNT] = {0};
    fds_only[MUS_FDS] = 1;
    struct static_result d = settle(&denerv, full), e = settle(&free_m, fds_only);
    assert_true(d.muscle_force_N[MUS_FDP] == 0);
    assert_memory_equal(d.q_rad, e.q_rad, sizeof d.q_rad);
    /* the time step: the capped unit's activation rises to its cap, never beyond */
    static struct sim sim;
    struct hs_error err = {0};
    double q0[DOF_COUNT] = {0};
    struct environment env;
    memset(&env, 0, sizeof env); /* ENV_NONE: free motion */
    assert_int_equal(sim_init(&sim, &capped, &env, q0, full, &err), HS_OK);
    assert_true(sim.s.act[MUS_FDS] == 0.4 && sim.s.act[MUS_FDP] == 1);
    for (int k = 0; k < 50; k++) assert_int_equal(sim_step(&sim, 1e-3, &err), HS_OK);
    assert_true(sim.s.act[MUS_FDS] <= 0.4 + 1e-15 && sim.s.act[MUS_FDS] > 0.399);
    assert_true(sim.s.alpha[MUS_FDS] == 1); /* the command is kept as given */
    sim_free(&sim);
}

static void test_activation_cap_optimizer(void **state)
{
    (void)state;
    static struct hand_model denerv;
    struct model_spec sp;
    model_spec_default(&sp);
    sp.act_cap_set[MUS_FDP] = 1, sp.act_cap[MUS_FDP] = 0;
    sp.act_cap_set[MUS_APL] = 1, sp.act_cap[MUS_APL] = 0.1; /* a held muscle, commanded above its cap */
    struct hs_error err = {0};
    assert_int_equal(model_load(&denerv, &sp, &err), HS_OK);
    /* a flexed index posture that FDP and FDS together reach; with FDP denervated the optimizer may use
     * only FDS (and the others), and must report FDP at 0 */
    struct opt_task t;
    t = opt_task_default(OPT_POSITION);
    t.m = &denerv;
    const int mus[] = {MUS_FDS, MUS_FDP, MUS_EI, MUS_EDC};
    t.nfree = 4;
    for (int i = 0; i < 4; i++) t.free_muscle[i] = mus[i];
    t.act_max = 1;
    t.target[DOF_MCP_FLEX] = t.target[DOF_PIP_FLEX] = t.target[DOF_DIP_FLEX] = 1;
    t.target_rad[DOF_MCP_FLEX] = 30 * HS_DEG, t.target_rad[DOF_PIP_FLEX] = 40 * HS_DEG,
    t.target_rad[DOF_DIP_FLEX] = 20 * HS_DEG;
    t.nstarts = 2;
    t.base_act[MUS_APL] = 0.3;
    struct opt_result r;
    assert_int_equal(opt_solve(&t, &r, &err), HS_OK);
    assert_true(r.act[MUS_FDP] == 0);
    assert_true(r.act[MUS_APL] == 0.1); /* reported as reached, not as commanded */
    /* the reported posture is the statics at the reported activations */
    struct static_result sr = settle(&denerv, r.act);
    for (int d = 0; d < DOF_COUNT; d++) assert_true(fabs(sr.q_rad[d] - r.q_rad[d]) < 1e-6);
    assert_true(fabs(r.total_act - (r.act[MUS_FDS] + r.act[MUS_EI] + r.act[MUS_EDC])) < 1e-9);
}

struct bad {
    const char *name, *profile, *rows; /* profile text (hand group), rows file text or NULL */
    const char *where;                 /* "profile" or "rows": the file the error must name */
    int line;
    const char *key;
};

static void test_bad_profiles(void **state)
{
    (void)state;
    static char rows_bad_r[8192], rows_dup[8192];
    size_t n;
    char *fit = read_all("scenes/hand/examples/mcp_high_fit.tsv", &n);
    assert_non_null(fit);
    /* the fitted row with r = 1 (a rate term that does not saturate), on the file's last line */
    char *row = strstr(fit, "\nhigh\tMCP_flex\t");
    assert_non_null(row);
    int row_line = 2;
    for (char *p = fit; p < row; p++) row_line += *p == '\n';
    char *cell = row + 1;
    for (int k = 0; k < 11; k++) cell = strchr(cell, '\t') + 1; /* column 12: r */
    char *cell_end = strchr(cell, '\t');
    snprintf(rows_bad_r, sizeof rows_bad_r, "%.*s1%s", (int)(cell - fit), fit, cell_end);
    snprintf(rows_dup, sizeof rows_dup, "%s%s", fit, row + 1); /* the row twice */
    const struct bad cases[] = {
        {"dof", "hand = {\n  passive = \"high\";\n  passive_dof = {\n    MCP_flx = \"normal\";\n  };\n};\n", NULL,
         "profile", 4, "passive_dof.MCP_flx"},
        {"level", "hand = {\n  passive_dof = { PIP_flex = \"severe\"; };\n};\n", NULL, "profile", 2,
         "passive_dof.PIP_flex"},
        {"missing", "hand = {\n  passive = \"high\";\n  passive_rows = \"nothere.tsv\";\n};\n", NULL, "profile", 3,
         "hand.passive_rows"},
        {"rows_r", "hand = {\n  passive_rows = \"rows.tsv\";\n};\n", rows_bad_r, "rows", row_line, "r"},
        {"rows_dup", "hand = {\n  passive_rows = \"rows.tsv\";\n};\n", rows_dup, "rows", row_line + 1, "dof"},
        {"muscle", "hand = {\n  activation_max = {\n    FDX = 0.4;\n  };\n};\n", NULL, "profile", 3,
         "activation_max.FDX"},
        {"cap", "hand = {\n  activation_max = { EPL = 1.5; };\n};\n", NULL, "profile", 2, "activation_max.EPL"},
    };
    for (unsigned k = 0; k < sizeof cases / sizeof *cases; k++) {
        const struct bad *c = &cases[k];
        char dir[700], prof[800], rows[800], scene[800], errp[800];
        snprintf(dir, sizeof dir, "%s/%s", tmp, c->name);
        assert_int_equal(mkdir(dir, 0700), 0);
        snprintf(prof, sizeof prof, "%s/profile.cfg", dir);
        snprintf(rows, sizeof rows, "%s/rows.tsv", dir);
        snprintf(scene, sizeof scene, "%s/scene.cfg", dir);
        snprintf(errp, sizeof errp, "%s/err.txt", dir);
        write_text_or_fail(prof, c->profile);
        if (c->rows) write_text_or_fail(rows, c->rows);
        write_text_or_fail(scene, "experiment = \"isometric\";\n@include \"profile.cfg\"\n");
        static struct scene sc;
        static struct hand_model m;
        struct hs_error err = {0};
        int rc = scene_load(scene, ".", &sc, &err);
        if (!rc) rc = model_load(&m, &sc.hand, &err);
        scene_free(&sc);
        const char *want_file = strcmp(c->where, "rows") == 0 ? "rows.tsv" : "profile.cfg";
        const char *base = strrchr(err.file, '/');
        base = base ? base + 1 : err.file;
        if (rc != HS_EINPUT || err.line != c->line || strcmp(err.key, c->key) || strcmp(base, want_file))
            print_error("%s: rc %d %s:%d: %s: %s\n", c->name, rc, err.file, err.line, err.key, err.msg);
        assert_int_equal(rc, HS_EINPUT);
        assert_string_equal(base, want_file);
        assert_int_equal(err.line, c->line);
        assert_string_equal(err.key, c->key);
        /* the command says the same and exits 2 */
        const char *args[] = {"check", scene, NULL};
        assert_int_equal(handsim_run(args, errp, 60), 2);
        char *e = read_all(errp, &n), want[900];
        snprintf(want, sizeof want, "%s:%d: %s: ", want_file, c->line, c->key);
        if (!strstr(e, want)) print_error("%s: got %s", c->name, e);
        assert_non_null(strstr(e, want));
        free(e);
    }
    free(fit);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_example_profile),
        cmocka_unit_test(test_activation_cap_statics_and_step),
        cmocka_unit_test(test_activation_cap_optimizer),
        cmocka_unit_test(test_bad_profiles),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
