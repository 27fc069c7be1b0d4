/* test_plan_meter.c: the plan's pinch tasks on the pinch meter (key_pinch_meter, tip_pinch_meter; src/app/plan_*.c,
 * docs/plan.md, "Pinch on the meter"). Nothing here depends on which case holds the meter with today's physics:
 *  - a constructed case with a known ranking: five key-pinch units whose sweep tables are written here, read by the
 *    plan's own reader and summarized by its own ranking. "steady" holds the meter with the index stable in every draw
 *    (4.0 + 0.1 k N, draw 5 failed); "close" reads as steady where its index holds (8 of 12 draws) and gives way in
 *    4; "gives_way" reads 9 N, more than any, but its index leaves its range in every draw; "squeezed" loses the
 *    meter; "no_pattern" is an optimized case none of whose patterns held it (feasible = 0, no force row). By the
 *    rule a clinic's reading needs the index stable, the last three score 0 N in every draw: equal to one another
 *    (probability 1/2 exactly, no clear difference), and below steady in its 11 draws (Wilson lower bound
 *    11 / (11 + z^2) = 0.74 > 1/2) and below close in its 8 (p = (8 + 4/2) / 12 = 0.83, Wilson [0.55, 0.95]:
 *    decisive). steady against close: better in 4 of 11, equal in 7: p = 0.68, Wilson [0.39, 0.88], no clear
 *    difference. So the ranks are 1, 1, 3, 3, 3; a plan that took the raw reading would put gives_way first, one
 *    that dropped the unstable draws would leave its comparisons empty, one that read another case's rows (a
 *    stable 50 N "alternative" in gives_way's table) would rank it first;
 *  - the generated unit of a meter task: the shipped key_pinch protocol, the intervention's one fusion angle and case
 *    (fused_AdP_20; optimized without a fusion), no seed (the experiment takes none), every quantity collected;
 *  - a small plan run through handsim: each draw's figure in the plan is the run's own pinch_force x index_stable
 *    (read here from the draws' results.tsv), and two identical interventions compare at exactly 1/2. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "handsim_run.h"
#include "plan_internal.h"
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

static char tmp[512];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "plan_meter") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

#define ND 12
enum { STEADY, CLOSE, GIVES_WAY, SQUEEZED, NO_PATTERN, NIV };

/* One unit's sweep table (variant, status, one parameter, experiment, case, quantity, value, unit) for case cs. */
static void write_unit(const char *path, int which, const char *cs)
{
    char text[16384];
    size_t n = (size_t)snprintf(text, sizeof text,
                                "variant\tstatus\thand.hand_length_cm\texperiment\tcase\tquantity\tvalue\tunit\n");
    for (int v = 0; v < ND; v++) {
        const double len = 18 + 0.1 * v, f = 4.0 + 0.1 * v;
        double force = f, stable = 1, held = 1;
        if (which == STEADY && v == 5) { /* a failed run: one row, no figures */
            n += (size_t)snprintf(text + n, sizeof text - n, "%04d\tfailed\t%g\t\t\t\t\t\n", v, len);
            continue;
        }
        if (which == CLOSE && v >= 8) stable = 0;
        if (which == GIVES_WAY) force = 9.0, stable = 0;
        if (which == SQUEEZED) force = 0, stable = 0, held = 0;
        if (which == NO_PATTERN) {
            n += (size_t)snprintf(text + n, sizeof text - n, "%04d\tok\t%g\tkey_pinch\t%s\tfeasible\t0\tbool\n", v, len,
                                  cs);
            continue;
        }
        n += (size_t)snprintf(
            text + n, sizeof text - n,
            "%04d\tok\t%g\tkey_pinch\t%s\tpinch_force\t%g\tN\n%04d\tok\t%g\tkey_pinch\t%s\tindex_stable\t%g\tbool\n"
            "%04d\tok\t%g\tkey_pinch\t%s\tmeter_held\t%g\tbool\n",
            v, len, cs, force, v, len, cs, stable, v, len, cs, held);
        if (which == CLOSE) /* held in every draw; in the last two by another part of the digits than the pads */
            n += (size_t)snprintf(text + n, sizeof text - n, "%04d\tok\t%g\tkey_pinch\t%s\ton_pads\t%d\tbool\n", v, len,
                                  cs, v < 10);
        if (which == GIVES_WAY) /* another case of the scene, which the unit does not read */
            n += (size_t)snprintf(text + n, sizeof text - n,
                                  "%04d\tok\t%g\tkey_pinch\talternative\tpinch_force\t50\tN\n"
                                  "%04d\tok\t%g\tkey_pinch\talternative\tindex_stable\t1\tbool\n",
                                  v, len, v, len);
    }
    write_text_or_fail(path, text);
}

static void test_constructed_meter_case_ranks_as_known(void **state)
{
    (void)state;
    static struct plan p;
    static struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS];
    static struct plan_summary s;
    memset(&p, 0, sizeof p);
    memset(unit, 0, sizeof unit);
    p.nint = NIV, p.ntask = 1, p.ndraws = ND;
    p.task[0].kind = KIND_KEY_METER, p.task[0].ndraws = ND, p.task[0].draws = ND;
    snprintf(p.task[0].name, sizeof p.task[0].name, "key_pinch_meter");
    static const char *const names[NIV] = {"steady", "close", "gives_way", "squeezed", "no_pattern"};
    for (int i = 0; i < NIV; i++) {
        struct intervention *iv = &p.iv[i];
        snprintf(iv->name, sizeof iv->name, "%s", names[i]);
        if (i == NO_PATTERN) snprintf(iv->pattern, sizeof iv->pattern, "optimized");
        else iv->ip_fused = 1, iv->ip_angle_deg = 20, snprintf(iv->pattern, sizeof iv->pattern, "AdP");
        char path[700], cs[64];
        plan_lateral_case(&p.task[0], iv, cs, sizeof cs);
        assert_string_equal(cs, i == NO_PATTERN ? "optimized" : "fused_AdP_20");
        snprintf(path, sizeof path, "%s/%s.tsv", tmp, names[i]);
        write_unit(path, i, cs);
        struct hs_error err = {0};
        assert_int_equal(plan_read_unit(path, &p.task[0], iv, ND, 0, &unit[0][i], &err), HS_OK);
        plan_finish_unit(&p.task[0], ND, &unit[0][i]);
    }
    /* the figures by the rule: the reading with the index stable, else 0 N; a failed run has none */
    for (int v = 0; v < ND; v++) {
        const double f = 4.0 + 0.1 * v;
        if (v == 5) assert_true(isnan(unit[0][STEADY].fig[v]));
        else assert_float_equal(unit[0][STEADY].fig[v], f, 1e-12);
        assert_float_equal(unit[0][CLOSE].fig[v], v < 8 ? f : 0, 1e-12);
        assert_float_equal(unit[0][GIVES_WAY].fig[v], 0, 0);
        assert_float_equal(unit[0][SQUEEZED].fig[v], 0, 0);
        assert_float_equal(unit[0][NO_PATTERN].fig[v], 0, 0);
    }
    assert_int_equal(unit[0][STEADY].nfailed, 1);
    assert_int_equal(unit[0][STEADY].nruns_failed, 1);
    assert_int_equal(unit[0][NO_PATTERN].nfailed, 0);
    /* each zero counted by why */
    assert_int_equal(unit[0][CLOSE].n_unstable, 2); /* held on the pads, an index joint out of its range */
    assert_int_equal(unit[0][CLOSE].n_off_pads, 2);
    assert_int_equal(unit[0][GIVES_WAY].n_unstable, ND);
    assert_int_equal(unit[0][SQUEEZED].n_not_held, ND);
    assert_int_equal(unit[0][NO_PATTERN].n_no_pattern, ND);
    assert_int_equal(unit[0][STEADY].n_unstable + unit[0][STEADY].n_not_held + unit[0][STEADY].n_no_pattern +
                         unit[0][STEADY].n_off_pads,
                     0);

    plan_summarize(&p, unit, &s);
    const struct plan_pair *sc = &s.pair[0][STEADY][CLOSE];
    assert_int_equal(sc->n, 11);
    assert_int_equal(sc->a_better, 4 - 0); /* draws 8..11 (none failed there) */
    assert_int_equal(sc->equal, 7);
    assert_float_equal(sc->p, 7.5 / 11, 1e-12);
    assert_int_equal(sc->verdict, 0);
    const struct plan_pair *cg = &s.pair[0][CLOSE][GIVES_WAY];
    assert_int_equal(cg->n, ND);
    assert_int_equal(cg->a_better, 8);
    assert_int_equal(cg->equal, 4);
    assert_true(cg->lo > 0.5);
    assert_int_equal(cg->verdict, 1);
    for (int z = GIVES_WAY; z <= NO_PATTERN; z++) {
        const struct plan_pair *pz = &s.pair[0][STEADY][z];
        assert_int_equal(pz->n, 11);
        assert_int_equal(pz->a_better, 11);
        assert_float_equal(pz->lo, 11 / (11 + 1.959963984540054 * 1.959963984540054), 1e-9);
        assert_int_equal(pz->verdict, 1);
        for (int y = GIVES_WAY; y <= NO_PATTERN; y++) {
            if (y == z) continue;
            assert_int_equal(s.pair[0][z][y].equal, ND);
            assert_float_equal(s.pair[0][z][y].p, 0.5, 0);
            assert_int_equal(s.pair[0][z][y].verdict, 0);
        }
    }
    static const int want_rank[NIV] = {1, 1, 3, 3, 3};
    for (int i = 0; i < NIV; i++) assert_int_equal(s.rank[0][i], want_rank[i]);
    assert_float_equal(s.med[0][GIVES_WAY], 0, 0);
    assert_float_equal(s.med[0][STEADY], 4.0 + 0.1 * 6, 1e-12); /* the median of draws 0..11 less 5: draw 6 */
    for (int i = 0; i < NIV; i++) free(unit[0][i].fig), free(unit[0][i].par), free(unit[0][i].raw);
}

/* A run that stops numerically is a lost draw of its unit, counted with its why, not a failed run: unit "a" holds
 * 5 N stable in every draw but three: draw 3 stopped with exit 3 (a pad beyond its data, error.txt as the sweep
 * writes it), draw 7 ran but lost its one case to the same stop at another time and depth (log.txt's lost line, no
 * rows), draw 9 failed otherwise (exit 1). "b" holds 4 N in every draw. So a has 2 lost runs under one reason (numbers
 * written #) and 1 failed, its comparison with b rests on the 9 draws both computed (a better in all 9: Wilson's lower
 * end 9 / (9 + z^2) = 0.70, decisive), and the technical part lists the lost draws with their reason. */
static void test_lost_draws_are_counted_not_failed(void **state)
{
    (void)state;
    static struct plan p;
    static struct unit unit[PLAN_MAX_TASKS][PLAN_MAX_INTERVENTIONS];
    static struct plan_summary s;
    memset(&p, 0, sizeof p);
    memset(unit, 0, sizeof unit);
    p.nint = 2, p.ntask = 1, p.ndraws = ND;
    p.task[0].kind = KIND_KEY_METER, p.task[0].ndraws = ND, p.task[0].draws = ND;
    snprintf(p.task[0].name, sizeof p.task[0].name, "key_pinch_meter");
    char dir[700], path[800], text[8192];
    for (int i = 0; i < 2; i++) {
        struct intervention *iv = &p.iv[i];
        snprintf(iv->name, sizeof iv->name, "%s", i ? "b" : "a");
        iv->ip_fused = 1, iv->ip_angle_deg = 20, snprintf(iv->pattern, sizeof iv->pattern, "AdP");
        snprintf(dir, sizeof dir, "%s/%s", tmp, iv->name);
        assert_int_equal(mkdir(dir, 0777), 0);
        size_t n = (size_t)snprintf(text, sizeof text,
                                    "variant\tstatus\thand.hand_length_cm\texperiment\tcase\tquantity\tvalue\tunit\n");
        for (int v = 0; v < ND; v++) {
            snprintf(path, sizeof path, "%s/runs", dir);
            mkdir(path, 0777);
            snprintf(path, sizeof path, "%s/runs/%04d", dir, v);
            assert_int_equal(mkdir(path, 0777), 0);
            if (i == 0 && (v == 3 || v == 9)) {
                n += (size_t)snprintf(text + n, sizeof text - n, "%04d\tfailed\t18\t\t\t\t\t\n", v);
                snprintf(path, sizeof path, "%s/runs/%04d/error.txt", dir, v);
                write_text_or_fail(path, v == 3 ? "handsim: IDP: at t = 0.0790 s the IDP pad is 0.81 cm deep into "
                                                  "the object, far beyond its data\nhandsim sweep: `handsim run` of "
                                                  "variant 0003 exited with status 3\n"
                                                : "handsim: cannot write out/results.tsv\nhandsim sweep: `handsim "
                                                  "run` of variant 0009 exited with status 1\n");
                continue;
            }
            if (i == 0 && v == 7) {
                snprintf(path, sizeof path, "%s/runs/%04d/log.txt", dir, v);
                write_text_or_fail(path, "handsim: case fused_AdP_20 lost: IDP: at t = 1.2 s the IDP pad is 1.5 cm "
                                         "deep into the object, far beyond its data\n");
                continue;
            }
            n += (size_t)snprintf(text + n, sizeof text - n,
                                  "%04d\tok\t18\tkey_pinch\tfused_AdP_20\tpinch_force\t%g\tN\n"
                                  "%04d\tok\t18\tkey_pinch\tfused_AdP_20\tindex_stable\t1\tbool\n"
                                  "%04d\tok\t18\tkey_pinch\tfused_AdP_20\tmeter_held\t1\tbool\n",
                                  v, i ? 4.0 : 5.0, v, v);
        }
        snprintf(path, sizeof path, "%s/sweep.tsv", dir);
        write_text_or_fail(path, text);
        struct hs_error err = {0};
        assert_int_equal(plan_read_unit(path, &p.task[0], iv, ND, 0, &unit[0][i], &err), HS_OK);
        plan_finish_unit(&p.task[0], ND, &unit[0][i]);
    }
    const struct unit *a = &unit[0][0];
    assert_int_equal(a->nruns_lost, 2);
    assert_int_equal(a->nruns_failed, 1);
    assert_int_equal(a->nfailed, 3);
    assert_int_equal(a->nlost_why, 1);
    assert_int_equal(a->lost[0].n, 2);
    assert_string_equal(a->lost[0].why,
                        "IDP: at t = # s the IDP pad is # cm deep into the object, far beyond its data");
    assert_int_equal(unit[0][1].nruns_lost + unit[0][1].nruns_failed, 0);
    for (int v = 0; v < ND; v++)
        if (v == 3 || v == 7 || v == 9) assert_true(isnan(a->fig[v]));
        else assert_float_equal(a->fig[v], 5.0, 0);
    plan_summarize(&p, unit, &s);
    const struct plan_pair *ab = &s.pair[0][0][1];
    assert_int_equal(ab->n, ND - 3);
    assert_int_equal(ab->a_better, ND - 3);
    assert_float_equal(ab->lo, 9 / (9 + 1.959963984540054 * 1.959963984540054), 1e-9);
    assert_int_equal(ab->verdict, 1);
    struct sbuf md = {0};
    plan_lost_section(&p, unit, &md);
    assert_false(md.oom);
    assert_non_null(md.p);
    assert_non_null(
        strstr(md.p, "| key_pinch_meter | a | 2 of 12 runs | 2 x IDP: at t = # s the IDP pad is # cm deep"));
    assert_null(strstr(md.p, "| key_pinch_meter | b |"));
    free(md.p);
    memset(&md, 0, sizeof md);
    plan_bottom_line(&p, unit, &s, &md);
    assert_non_null(md.p);
    assert_non_null(strstr(md.p, "In 2 of the task's 24 draws over its interventions the model stopped numerically"));
    assert_non_null(strstr(md.p, "1 of the task's 24 runs failed"));
    assert_non_null(strstr(md.p, "in all 9 draws both computed, of 12"));
    free(md.p);
    for (int i = 0; i < 2; i++) free(unit[0][i].fig), free(unit[0][i].par), free(unit[0][i].raw);
}

/* The generated unit of a meter task from the shipped protocol (the repository's scenes). */
static void test_meter_unit_text(void **state)
{
    (void)state;
    static struct plan p;
    memset(&p, 0, sizeof p);
    struct hs_error err = {0};
    assert_int_equal(plan_read_protocols(".", &p, &err), HS_OK);
    p.nint = 2, p.ntask = 2, p.registry = 1, p.draws = 8;
    p.iv[0].ip_fused = 1, p.iv[0].ip_angle_deg = 20, snprintf(p.iv[0].pattern, 16, "AdP"),
    snprintf(p.iv[0].name, 48, "f20");
    snprintf(p.iv[1].pattern, 16, "optimized"), snprintf(p.iv[1].name, 48, "none");
    for (int t = 0; t < 2; t++) {
        p.task[t].kind = t ? KIND_TIP_METER : KIND_KEY_METER, p.task[t].starts = 3, p.task[t].draws = 5;
        snprintf(p.task[t].name, 48, "%s", plan_kind_names[p.task[t].kind]);
    }
    assert_string_equal(plan_kind_experiment(KIND_KEY_METER), "key_pinch");
    assert_string_equal(plan_kind_experiment(KIND_TIP_METER), "tip_pinch");
    for (int t = 0; t < 2; t++)
        for (int i = 0; i < 2; i++) {
            struct sbuf sc = {0}, sw = {0};
            plan_scene_text(&p, &p.task[t], &p.iv[i], 0, &sc);
            plan_sweep_text(&p, &p.task[t], &p.iv[i], &sw);
            assert_false(sc.oom || sw.oom);
            assert_non_null(strstr(sc.p, t ? "experiment = \"tip_pinch\";" : "experiment = \"key_pinch\";"));
            assert_non_null(strstr(sc.p, "meter"));
            assert_non_null(strstr(sc.p, i == 0 ? "fusion_angles_deg = [20.0];" : "fusion_angles_deg = [0.0];"));
            assert_non_null(strstr(sc.p, "starts = 3;"));
            assert_null(strstr(sc.p, "seed ="));      /* key_pinch and tip_pinch take no seed */
            assert_null(strstr(sc.p, "[0.0, 20.0]")); /* the scene's own angles replaced */
            assert_non_null(strstr(sw.p, i == 0 ? "case = \"fused_AdP_20\";" : "case = \"optimized\";"));
            assert_non_null(strstr(sw.p, "draws = 5;")); /* the task's own count */
            assert_null(strstr(sw.p, "collect"));
            free(sc.p), free(sw.p);
        }
    /* optimize = false: the intervention whose pattern is the optimized one runs the alternative, and is told so; the
     * fused one keeps its pattern */
    p.task[0].no_search = 1;
    for (int i = 0; i < 2; i++) {
        struct sbuf sw = {0};
        plan_sweep_text(&p, &p.task[0], &p.iv[i], &sw);
        assert_non_null(strstr(sw.p, i == 0 ? "case = \"fused_AdP_20\";" : "case = \"alternative\";"));
        free(sw.p);
        char w[512];
        plan_iv_words(&p, &p.task[0], i, w, sizeof w);
        assert_non_null(strstr(w, i == 0 ? "pinch by the adductor" : "the alternative pattern"));
    }
    /* effort = "strongest_held": the scene asks the experiment for it, and the registry's rows that would place the
     * index (key_pinch_index_start, tip_pinch_index_pip) are not drawn, as the effort places the meter where the
     * index stands under the pattern's own hold; the profile's fixed rows stay fixed; without it they are drawn */
    assert_int_equal(plan_registry_fix(".", &p, &err), HS_OK);
    snprintf(p.fix[p.nfix++], sizeof p.fix[0], "hand_size");
    for (int e = 0; e < 2; e++)
        for (int t = 0; t < 2; t++) {
            p.task[t].effort_search = e;
            struct sbuf sc = {0}, sw = {0};
            plan_scene_text(&p, &p.task[t], &p.iv[0], 0, &sc);
            plan_sweep_text(&p, &p.task[t], &p.iv[0], &sw);
            assert_false(sc.oom || sw.oom);
            assert_true(!strstr(sc.p, "effort = \"strongest_held\";") == !e);
            assert_non_null(strstr(sw.p, "fix = [\"hand_size\""));
            assert_true(!strstr(sw.p, "\"key_pinch_index_start\"") == !e);
            assert_true(!strstr(sw.p, "\"tip_pinch_index_pip\"") == !e);
            free(sc.p), free(sw.p);
        }
    plan_free(&p);
}

/* the value of (case, quantity) in a results.tsv text; NaN when absent */
static double result_of(const char *tsv, const char *cs, const char *q)
{
    char pat[256];
    snprintf(pat, sizeof pat, "\t%s\t%s\t", cs, q);
    const char *at = tsv ? strstr(tsv, pat) : NULL;
    return at ? strtod(at + strlen(pat), NULL) : NAN;
}

static void test_small_meter_plan_reads_its_runs(void **state)
{
    (void)state;
    char prof[700], plan[700], out[700], errp[700], path[900];
    snprintf(prof, sizeof prof, "%s/profile.cfg", tmp);
    snprintf(plan, sizeof plan, "%s/plan.cfg", tmp);
    snprintf(out, sizeof out, "%s/out", tmp);
    snprintf(errp, sizeof errp, "%s/plan.err", tmp);
    write_text_or_fail(
        prof, "hand = { hand_length_cm = 19.0; hand_breadth_cm = 9.0; passive = \"normal\"; strength = 1.0; };\n");
    write_text_or_fail(
        plan, "title = \"meter\";\ndraws = 3;\nseed = 3;\n"
              "interventions = (\n"
              "  { name = \"a\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 20.0; } ); },\n"
              "  { name = \"b\"; surgeries = ( { kind = \"fusion\"; dof = \"IP_flex\"; angle_deg = 20.0; } ); },\n"
              "  { name = \"c\"; lateral_pattern = \"alternative\"; } );\n"
              "tasks = ( { kind = \"key_pinch_meter\"; } );\n"
              "parameters = ( { key = \"hand.hand_length_cm\"; range = [18.5, 19.5]; } );\n");
    const char *args[] = {"plan", prof, plan, "-o", out, "--quiet", NULL};
    int rc = handsim_run(args, errp, 600);
    char *e = read_all(errp, NULL);
    if (rc != 0) fail_msg("handsim plan exited %d: %s", rc, e ? e : "");
    free(e);
    /* each draw's figure, from the runs themselves: the median of a, recomputed; b is a under another name, whose
     * unit repeats a's and reads its runs (same_as.txt) */
    static const char *const ivs[3] = {"a", "b", "c"};
    snprintf(path, sizeof path, "%s/units/key_pinch_meter/b/same_as.txt", out);
    assert_int_equal(access(path, F_OK), 0);
    double med[3];
    for (int i = 0; i < 3; i++) {
        double f[3];
        for (int v = 0; v < 3; v++) {
            snprintf(path, sizeof path, "%s/units/key_pinch_meter/%s/sweep/runs/%04d/out/results.tsv", out,
                     ivs[i == 1 ? 0 : i], v);
            char *t = read_all(path, NULL);
            assert_non_null(t);
            const char *cs = i < 2 ? "fused_AdP_20" : "alternative";
            const double force = result_of(t, cs, "pinch_force"), stable = result_of(t, cs, "index_stable");
            assert_true(isfinite(force) && (stable == 0 || stable == 1));
            assert_true(
                isnan(result_of(t, i < 2 ? "alternative" : "fused_AdP_20", "pinch_force"))); /* its case alone */
            f[v] = force * stable;
            free(t);
        }
        /* the median of three */
        double lo = fmin(f[0], fmin(f[1], f[2])), hi = fmax(f[0], fmax(f[1], f[2]));
        med[i] = f[0] + f[1] + f[2] - lo - hi;
    }
    snprintf(path, sizeof path, "%s/results.tsv", out);
    char *res = read_all(path, NULL);
    assert_non_null(res);
    for (int i = 0; i < 3; i++) {
        char pat[128];
        snprintf(pat, sizeof pat, "plan\t%s\tkey_pinch_meter_median\t", ivs[i]);
        const char *at = strstr(res, pat);
        assert_non_null(at);
        assert_float_equal(strtod(at + strlen(pat), NULL), med[i], 1e-4 + 1e-5 * fabs(med[i]));
    }
    free(res);
    snprintf(path, sizeof path, "%s/comparisons.tsv", out);
    char *cmp = read_all(path, NULL);
    assert_non_null(cmp);
    /* two identical interventions: equal in every draw, 1/2 exactly, no clear difference */
    assert_non_null(strstr(cmp, "key_pinch_meter\ta\tb\t3\t0\t3\t0\t0.500000\t"));
    assert_non_null(strstr(strstr(cmp, "key_pinch_meter\ta\tb\t"), "no_clear_difference"));
    free(cmp);
    snprintf(path, sizeof path, "%s/PLAN.md", out);
    char *md = read_all(path, NULL);
    assert_non_null(md);
    assert_non_null(strstr(md, "Key pinch on the pinch meter"));
    free(md);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_constructed_meter_case_ranks_as_known),
        cmocka_unit_test(test_lost_draws_are_counted_not_failed),
        cmocka_unit_test(test_meter_unit_text),
        cmocka_unit_test(test_small_meter_plan_reads_its_runs),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
