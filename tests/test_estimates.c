/* test_estimates.c: the registry of estimates (src/io/estimates.h, scenes/estimates/).
 *  - the reader: a good file read as written, and each kind of bad row refused with file:line: column;
 *  - its experiment names are `handsim list`'s;
 *  - coverage: every value a data file marks as an estimate ("# estimate: ROW:COLUMN" in a table, a scene key
 *    in a .cfg) is driven by a row of the registry;
 *  - every row reaches the model: in a copy of the data (HANDSIM_DATA), each row moved alone (a registry
 *    sweep of design "oat") moves some figure of one of the experiments it applies to, the cheapest first;
 *    a row added to the copy that drives a cell no law reads (a fibre length) is found moving nothing;
 *  - the band of a linear function through a whole registry sweep: the isometric force is F_iso times the
 *    drawn scale, so its quantiles are analytic (error bound as in tests/test_stats.c), and the nominal is
 *    the shipped scene's own figure. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "estimates.h"
#include "experiment.h"
#include "handsim_run.h"
#include "passive.h"
#include "table.h"

static char tmp[512], repo[1024];

static int setup(void **state)
{
    (void)state;
    if (!getcwd(repo, sizeof repo)) return -1;
    return make_tmp(tmp, sizeof tmp, "estimates") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static const char HDR[] = "name\tapplies\tkey\top\tnominal\tdistribution\ta\tb\tunit\tsource\n";

/* Load a one-file registry holding text; the status, and the error formatted into msg. */
static int load_text(const char *name, const char *text, char *msg, size_t n)
{
    char dir[700], path[800];
    snprintf(dir, sizeof dir, "%s/%s", tmp, name);
    mkdir(dir, 0700);
    snprintf(path, sizeof path, "%s/model.tsv", dir);
    write_text_or_fail(path, text);
    struct est_registry reg;
    struct hs_error err = {0};
    int rc = est_load_dir(dir, &reg, &err);
    hs_error_format(&err, msg, n);
    if (!rc) est_free(&reg);
    return rc;
}

static void refused(const char *name, const char *row, const char *says)
{
    char text[2000], msg[1500];
    snprintf(text, sizeof text, "# a comment\n%s%s", HDR, row);
    assert_int_equal(load_text(name, text, msg, sizeof msg), HS_EINPUT);
    /* the row is line 3 of its file */
    char where[800];
    snprintf(where, sizeof where, "%s/model.tsv:3: ", name);
    if (!strstr(msg, where) || !strstr(msg, says))
        fail_msg("%s: expected \"%s\" and \"%s\" in: %s", name, where, says, msg);
}

static void test_reader(void **state)
{
    (void)state;
    char dir[700], path[800];
    snprintf(dir, sizeof dir, "%s/good", tmp);
    mkdir(dir, 0700);
    snprintf(path, sizeof path, "%s/a.tsv", dir);
    write_text_or_fail(path,
                       "# rows\nname\tapplies\tkey\top\tnominal\tdistribution\ta\tb\tunit\tsource\n"
                       "size\t*\thand.hand_length_cm + hand.hand_breadth_cm\tscale\t1\tnormal\t1\t0.05\t1\tPheasant\n"
                       "mu\tpalmar_dynamic,finger\tdata:scenes/hand/"
                       "friction.tsv:*:mu_table\tset\t0.5\tuniform\t0.2\t0.7\t1\treasoning: x\n");
    snprintf(path, sizeof path, "%s/b.tsv", dir);
    write_text_or_fail(
        path,
        "name\tapplies\tkey\top\tnominal\tdistribution\ta\tb\tunit\tsource\n"
        "set\tlateral_pinch\thand.muscle_set\tset\ttable2\tchoice\ttable2|thenar_jacobson1992|x\t-\t1\tmodel form\n"
        "k\t*\tdata:scenes/hand/passive.tsv:dof=MCP_flex:load_k_flex_Nm\tscale\t1\tloguniform\t0.5\t2\t1\tr\n");
    snprintf(path, sizeof path, "%s/notes.md", dir); /* not a .tsv: not read */
    write_text_or_fail(path, "name\n");
    struct est_registry reg;
    struct hs_error err = {0};
    assert_int_equal(est_load_dir(dir, &reg, &err), HS_OK);
    assert_int_equal(reg.nrows, 4);
    const struct est_row *r = est_find(&reg, "size");
    assert_non_null(r);
    assert_int_equal(r->nkeys, 2);
    assert_string_equal(r->key[1], "hand.hand_breadth_cm");
    assert_int_equal(r->line, 3);
    assert_true(r->op == EST_SCALE && r->dist == EST_NORMAL && r->a == 1 && r->b == 0.05);
    /* the inverse distribution functions, by hand */
    assert_true(fabs(est_value_at(r, 0.5).num - 1) < 1e-12);                                 /* the normal's median */
    assert_true(est_value_at(r, 1e-300).num >= 1 - 3 * 0.05 - 1e-9);                         /* truncated at -3 sd */
    assert_true(fabs(est_value_at(r, 0.8413447460685429).num - (1 + 0.05 * 0.9974)) < 2e-3); /* about +1 sd */
    r = est_find(&reg, "mu");
    assert_true(fabs(est_value_at(r, 0.25).num - (0.2 + 0.25 * 0.5)) < 1e-12);
    assert_true(est_applies(r, "finger") && est_applies(r, "palmar_dynamic") && !est_applies(r, "palmar_fixed") &&
                !est_applies(r, "palmar"));
    r = est_find(&reg, "k");
    assert_true(fabs(est_value_at(r, 0.5).num - 1) < 1e-12 && fabs(est_value_at(r, 0.75).num - sqrt(2)) < 1e-12);
    r = est_find(&reg, "set");
    assert_int_equal(r->nchoices, 3);
    assert_true(est_value_at(r, 0.2).choice == 0 && est_value_at(r, 0.5).choice == 1 &&
                est_value_at(r, 0.99).choice == 2);
    char txt[64];
    struct est_value nv = est_nominal(r);
    est_value_text(r, &nv, txt, sizeof txt);
    assert_string_equal(txt, "table2");
    est_free(&reg);

    refused("name", "Hand\t*\thand.strength\tscale\t1\tuniform\t0.5\t2\t1\tr\n", "name: 'Hand'");
    refused("applies", "h\tpalmer_fixed\thand.strength\tscale\t1\tuniform\t0.5\t2\t1\tr\n",
            "applies: 'palmer_fixed' is not an experiment");
    refused("key", "h\t*\tdata:scenes/hand/pads.tsv:web\tscale\t1\tuniform\t0.5\t2\t1\tr\n",
            "key: 'data:scenes/hand/pads.tsv:web'");
    refused("op", "h\t*\thand.strength\ttimes\t1\tuniform\t0.5\t2\t1\tr\n", "op: 'times'");
    refused("scale1", "h\t*\thand.strength\tscale\t1.2\tuniform\t0.5\t2\t1\tr\n", "nominal: a scale's nominal is 1");
    refused("outside", "h\t*\thand.strength\tset\t3\tuniform\t0.5\t2\t1\tr\n", "nominal: 3 lies outside [a, b]");
    refused("dist", "h\t*\thand.strength\tscale\t1\tgaussian\t1\t0.1\t1\tr\n", "distribution: 'gaussian'");
    refused("logneg", "h\t*\thand.strength\tscale\t1\tloguniform\t0\t2\t1\tr\n",
            "a: a loguniform's low end is above 0");
    refused("sd", "h\t*\thand.strength\tscale\t1\tnormal\t1\t0\t1\tr\n", "b: a normal's sd is above 0");
    refused("choice", "h\t*\thand.muscle_set\tset\tthenar\tchoice\ttable2|thenar\t-\t1\tr\n",
            "nominal: a choice's nominal is its first");
    refused("source", "h\t*\thand.strength\tscale\t1\tuniform\t0.5\t2\t1\t \n", "source: empty");
    refused("number", "h\t*\thand.strength\tscale\t1\tuniform\tlow\t2\t1\tr\n",
            "a: expected a finite number, not 'low'");
    char msg[1500];
    assert_int_equal(load_text("cols", "name\tapplies\tkey\n", msg, sizeof msg), HS_EINPUT);
    assert_non_null(strstr(msg, "expected the 10 columns"));
    snprintf(dir, sizeof dir, "%s/empty", tmp);
    mkdir(dir, 0700);
    assert_int_equal(est_load_dir(dir, &reg, &err), HS_EINPUT);
    assert_non_null(strstr(err.msg, "no *.tsv"));
}

static void test_duplicate_name_names_both_lines(void **state)
{
    (void)state;
    char text[600], msg[1500];
    snprintf(text, sizeof text,
             "%sh\t*\thand.strength\tscale\t1\tuniform\t0.5\t2\t1\tr\nh\t*\thand.strength\tscale\t1\tuniform\t0."
             "5\t2\t1\tr\n",
             HDR);
    assert_int_equal(load_text("dup2", text, msg, sizeof msg), HS_EINPUT);
    assert_non_null(strstr(msg, "dup2/model.tsv:3: name: 'h' is already a row at "));
    assert_non_null(strstr(msg, "model.tsv:2"));
}

static void test_experiment_names_are_handsims(void **state)
{
    (void)state;
    int n = 0;
    for (; experiment_names[n]; n++) {
        int found = 0;
        for (int k = 0; est_experiments[k]; k++) found |= strcmp(est_experiments[k], experiment_names[n]) == 0;
        if (!found) fail_msg("experiment %s is missing from est_experiments", experiment_names[n]);
    }
    int m = 0;
    while (est_experiments[m]) m++;
    assert_int_equal(m, n);
}

/* ---- coverage: the marks of the data files ------------------------------------------------------ */

/* Cells of table t that pattern ROW:COLUMN names (the data keys' grammar): set in hit[nrows * ncols]. The
 * number of cells named. */
static int cells(const struct table *t, const char *row, const char *col, unsigned char *hit)
{
    int keycol = 0, n = 0;
    const char *rowval = row, *eq = strchr(row, '=');
    if (eq) {
        keycol = -1;
        for (int i = 0; i < t->ncols; i++)
            if (strlen(t->cols[i]) == (size_t)(eq - row) && strncmp(t->cols[i], row, (size_t)(eq - row)) == 0)
                keycol = i;
        if (keycol < 0) return 0;
        rowval = eq + 1;
    }
    for (int r = 0; r < t->nrows; r++) {
        if (strcmp(row, "*") != 0 && strcmp(table_cell(t, r, keycol), rowval) != 0) continue;
        for (int c = 1; c < t->ncols; c++) {
            if (strcmp(col, "*") == 0) {
                char *end;
                const char *s = table_cell(t, r, c);
                strtod(s, &end);
                if (!s[0] || *end) continue; /* '*': the numeric cells */
            } else if (strcmp(t->cols[c], col) != 0) continue;
            hit[r * t->ncols + c] = 1, n++;
        }
    }
    return n;
}

/* The patterns of the "# estimate:" lines of text, each into pat[], up to max; their count. */
static int marks(const char *text, char (*pat)[128], int max)
{
    int n = 0;
    for (const char *s = text; s && *s; s = strchr(s, '\n') ? strchr(s, '\n') + 1 : NULL) {
        if (strncmp(s, "# estimate:", 11) != 0) continue;
        const char *p = s + 11, *eol = strchr(p, '\n');
        if (!eol) eol = p + strlen(p);
        while (p < eol && n < max) {
            while (p < eol && *p == ' ') p++;
            if (p >= eol || *p == '(') break; /* "(...)": a remark */
            size_t k = strcspn(p, " \n");
            snprintf(pat[n++], 128, "%.*s", (int)(k < 127 ? k : 127), p);
            p += k;
        }
    }
    return n;
}

struct coverage {
    const struct est_registry *reg;
    int nmarks, uncovered;
    char first[600];
};

static void cover_file(const char *rel, struct coverage *cv)
{
    char *text = read_all(rel, NULL);
    assert_non_null(text);
    static char pat[64][128];
    int np = marks(text, pat, 64);
    free(text);
    if (!np) return;
    size_t L = strlen(rel);
    if (L > 4 && strcmp(rel + L - 4, ".cfg") == 0) { /* scene keys: a row with that key */
        for (int i = 0; i < np; i++) {
            int ok = 0;
            cv->nmarks++;
            for (int r = 0; r < cv->reg->nrows && !ok; r++)
                for (int k = 0; k < cv->reg->row[r].nkeys; k++) ok |= strcmp(cv->reg->row[r].key[k], pat[i]) == 0;
            if (!ok && !cv->uncovered++) snprintf(cv->first, sizeof cv->first, "%.300s: %.127s", rel, pat[i]);
        }
        return;
    }
    struct table *t = NULL;
    struct hs_error err = {0};
    assert_int_equal(table_load(rel, &t, &err), HS_OK);
    size_t nc = (size_t)t->nrows * (size_t)t->ncols;
    unsigned char *want = calloc(nc + 1, 1), *have = calloc(nc + 1, 1);
    assert_non_null(want), assert_non_null(have);
    for (int i = 0; i < np; i++) {
        char row[128], *col = strchr(strcpy(row, pat[i]), ':');
        if (!col || cells(t, row, (*col = '\0', col + 1), want) == 0)
            fail_msg("%s: the mark %s names no cell", rel, pat[i]);
        cv->nmarks++;
    }
    /* the registry's data keys into this table */
    for (int r = 0; r < cv->reg->nrows; r++)
        for (int k = 0; k < cv->reg->row[r].nkeys; k++) {
            const char *key = cv->reg->row[r].key[k];
            char buf[256];
            if (strncmp(key, "data:", 5) != 0) continue;
            snprintf(buf, sizeof buf, "%s", key + 5);
            char *a = strchr(buf, ':'), *b = a ? strchr(a + 1, ':') : NULL;
            if (!a || !b) continue;
            *a = *b = '\0';
            if (strcmp(buf, rel) == 0) cells(t, a + 1, b + 1, have);
        }
    for (size_t c = 0; c < nc; c++)
        if (want[c] && !have[c] && !cv->uncovered++)
            snprintf(cv->first, sizeof cv->first, "%s: row %s, column %s", rel, table_cell(t, (int)(c / t->ncols), 0),
                     t->cols[c % t->ncols]);
    free(want), free(have);
    table_free(t);
}

static void walk(const char *dir, struct coverage *cv)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        char p[1024];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        struct stat st;
        if (stat(p, &st) != 0) continue;
        if (S_ISDIR(st.st_mode)) {
            if (strcmp(p, "scenes/estimates") != 0) walk(p, cv);
            continue;
        }
        size_t L = strlen(p);
        if (L > 4 && (strcmp(p + L - 4, ".tsv") == 0 || strcmp(p + L - 4, ".cfg") == 0)) cover_file(p, cv);
    }
    closedir(d);
}

static void test_every_marked_estimate_is_in_the_registry(void **state)
{
    (void)state;
    struct est_registry reg;
    struct hs_error err = {0};
    if (est_load_dir("scenes/estimates", &reg, &err)) fail_msg("%s:%d: %s: %s", err.file, err.line, err.key, err.msg);
    struct coverage cv = {&reg, 0, 0, ""};
    walk("muscles", &cv);
    walk("scenes", &cv);
    est_free(&reg);
    assert_true(cv.nmarks >= 30); /* the shipped files mark their estimates (passive.tsv alone ten columns) */
    if (cv.uncovered) fail_msg("%d marked estimates are in no registry row; the first: %s", cv.uncovered, cv.first);
}

static void test_a_mark_without_a_row_is_found(void **state)
{
    (void)state;
    /* the check itself: a registry without the table friction row leaves friction.tsv's mark uncovered */
    char dir[700], path[800];
    snprintf(dir, sizeof dir, "%s/partial", tmp);
    mkdir(dir, 0700);
    snprintf(path, sizeof path, "%s/model.tsv", dir);
    char *all = read_all("scenes/estimates/model.tsv", NULL);
    assert_non_null(all);
    char *row = strstr(all, "\ntable_friction\t");
    assert_non_null(row);
    *strchr(row + 1, '\n') = '\0', *row = '\n', row[1] = '\0';
    write_text_or_fail(path, all);
    free(all);
    struct est_registry reg;
    struct hs_error err = {0};
    assert_int_equal(est_load_dir(dir, &reg, &err), HS_OK);
    struct coverage cv = {&reg, 0, 0, ""};
    cover_file("scenes/hand/friction.tsv", &cv);
    est_free(&reg);
    assert_int_equal(cv.uncovered, 1);
    assert_non_null(strstr(cv.first, "mu_table"));
}

/* ---- every row reaches the model ---------------------------------------------------------------- */

/* The experiments, cheapest first, the shipped scene of each, and the one case to run ("": all). The pinch
 * experiments' optimized case searches for about a minute per run, its named cases take a fraction of a second:
 * a row goes to the whole experiment only when no named case moved a figure. */
static const char *const order[][3] = {
    {"isometric", "isometric", ""},
    {"darling_cole", "darling_cole", ""},
    {"simulate", "flex_demo", ""},
    {"sensitivity", "sensitivity", ""},
    {"palmar_fixed", "palmar_fixed", ""},
    {"lateral_pinch", "lateral_pinch", ""},
    {"palmar_dynamic", "palmar_dynamic", ""},
    {"finger", "finger", ""},
    {"key_pinch", "key_pinch", "alternative"},
    {"tip_pinch", "tip_pinch", "alternative"},
    {"key_pinch", "key_pinch", ""},
    {"tip_pinch", "tip_pinch", ""},
};

/* Rows of effects.tsv that moved some figure: moved[row] = 1. */
static void read_effects(const char *path, const struct est_registry *reg, int *moved)
{
    struct table *t = NULL;
    struct hs_error err = {0};
    if (table_load(path, &t, &err)) fail_msg("%s: %s", path, err.msg);
    for (int r = 0; r < t->nrows; r++) {
        const char *ch = table_cell(t, r, 8), *nom = table_cell(t, r, 6);
        if (!ch[0]) continue;
        double c = strtod(ch, NULL), x = strtod(nom, NULL);
        if (fabs(c) <= 1e-9 * (1 + fabs(x))) continue;
        for (int i = 0; i < reg->nrows; i++)
            if (strcmp(reg->row[i].name, table_cell(t, r, 0)) == 0) moved[i] = 1;
    }
    table_free(t);
}

static void test_every_row_reaches_the_model(void **state)
{
    (void)state;
    char data[700], cmd[3000];
    snprintf(data, sizeof data, "%s/data", tmp);
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && cp -R muscles scenes '%s'/", data, data);
    assert_int_equal(system(cmd), 0);
    /* and one row that reaches nothing, to show the check can fail: fibre lengths are for reporting only
     * (muscles/tendons.tsv); every other row must move a figure, this one must not */
    char noop[900];
    snprintf(noop, sizeof noop, "%s/scenes/estimates/zz_test_noop.tsv", data);
    write_text_or_fail(
        noop, "name\tapplies\tkey\top\tnominal\tdistribution\ta\tb\tunit\tsource\n"
              "test_noop\tisometric\tdata:muscles/tendons.tsv:FDP:fibre_length_cm\tscale\t1\tuniform\t0.5\t2\t1\t"
              "reasoning: reported only, read by no law\n");
    struct est_registry reg;
    struct hs_error err = {0};
    snprintf(cmd, sizeof cmd, "%s/scenes/estimates", data);
    assert_int_equal(est_load_dir(cmd, &reg, &err), HS_OK);
    int *moved = calloc((size_t)reg.nrows, sizeof *moved);
    assert_non_null(moved);
    setenv("HANDSIM_DATA", data, 1);
    for (size_t e = 0; e < sizeof order / sizeof order[0]; e++) {
        char rows[8000] = "";
        size_t o = 0;
        for (int i = 0; i < reg.nrows; i++)
            if (!moved[i] && est_applies(&reg.row[i], order[e][0]))
                o += (size_t)snprintf(rows + o, sizeof rows - o, "%s\"%s\"", o ? ", " : "", reg.row[i].name);
        if (!o) continue;
        char sweep[800], out[800], errp[800], eff[900];
        snprintf(sweep, sizeof sweep, "%s/oat_%zu_%s.cfg", tmp, e, order[e][0]);
        snprintf(out, sizeof out, "%s/oat_%zu_%s", tmp, e, order[e][0]);
        snprintf(errp, sizeof errp, "%s/oat_%zu_%s.err", tmp, e, order[e][0]);
        char only[96] = "";
        if (order[e][2][0]) snprintf(only, sizeof only, "case = \"%s\";\n", order[e][2]);
        snprintf(cmd, sizeof cmd,
                 "base = \"%s/scenes/%s.cfg\";\nmode = \"registry\";\ndesign = \"oat\";\n%srows = [%s];\n", data,
                 order[e][1], only, rows);
        write_text_or_fail(sweep, cmd);
        const char *args[] = {"sweep", sweep, "-o", out, "--quiet", "--jobs", "2", NULL};
        int rc = handsim_run(args, errp, 900);
        if (rc != 0 && rc != 1) { /* 1: some variant failed; its row then simply moved nothing here */
            char *m = read_all(errp, NULL);
            fail_msg("the oat sweep of %s exited %d: %s", order[e][0], rc, m ? m : "");
        }
        snprintf(eff, sizeof eff, "%s/effects.tsv", out);
        read_effects(eff, &reg, moved);
    }
    unsetenv("HANDSIM_DATA");
    char list[4000] = "";
    size_t o = 0;
    int noop_moved = 1;
    for (int i = 0; i < reg.nrows; i++) {
        if (strcmp(reg.row[i].name, "test_noop") == 0) {
            noop_moved = moved[i];
            continue;
        }
        if (!moved[i]) o += (size_t)snprintf(list + o, sizeof list - o, " %s", reg.row[i].name);
    }
    free(moved);
    est_free(&reg);
    if (o) fail_msg("registry rows that move no figure of any experiment they apply to:%s", list);
    assert_int_equal(noop_moved, 0);
}

/* ---- the passive levels stay ordered over the whole drawn box ------------------------------------- */

/* The shipped passive table with DoF dof's rest moved by s deg (op rest, or a plain add when plain) and every
 * q scaled by c (passive_steepness's scale); the loader's status, its message in msg. */
static int drawn_passive(const char *dof, double s, double c, int plain, char *msg, size_t n)
{
    struct table *t = NULL;
    struct hs_error err = {0};
    assert_int_equal(table_load("scenes/hand/passive.tsv", &t, &err), HS_OK);
    int crest = table_col(t, "rest_deg", &err), cdof = table_col(t, "dof", &err);
    static const char *const q[4] = {"load_q_flex_per_rad", "load_q_ext_per_rad", "unload_q_flex_per_rad",
                                     "unload_q_ext_per_rad"};
    char txt[64];
    for (int r = 0; r < t->nrows; r++) {
        if (strcmp(table_cell(t, r, cdof), dof) == 0) {
            double rest0 = strtod(table_cell(t, r, crest), NULL);
            snprintf(txt, sizeof txt, "%.10g", rest0 + s);
            assert_int_equal(table_set(t, r, crest, txt, &err), HS_OK);
            if (!plain) assert_int_equal(est_rest_move(t, r, rest0, s, &err), HS_OK);
        }
        for (int i = 0; i < 4; i++) {
            int col = table_col(t, q[i], &err);
            snprintf(txt, sizeof txt, "%.10g", c * strtod(table_cell(t, r, col), NULL));
            assert_int_equal(table_set(t, r, col, txt, &err), HS_OK);
        }
    }
    struct passive_params out[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    memset(&err, 0, sizeof err);
    int rc = passive_load_table(t, out, &err);
    hs_error_format(&err, msg, n);
    table_free(t);
    return rc;
}

/* Every passive rest row (op rest for the thumb's, a plain add for the index's) with passive_steepness, on a
 * 9 x 5 grid over their drawn ranges, ends included: the loader's ordering check (normal <= intermediate <= high)
 * and dissipation check pass, so no draw of the registry is a refused input. The k rows scale every level of a
 * DoF alike and cannot reorder them; the other rows do not touch the table. And the check can fail: the plain
 * add at a thumb IP draw that make plan-example had refused (rest +14.3 deg, steepness x1.19) is refused. */
static void test_passive_draws_keep_the_levels_ordered(void **state)
{
    (void)state;
    struct est_registry reg;
    struct hs_error err = {0};
    assert_int_equal(est_load_dir("scenes/estimates", &reg, &err), HS_OK);
    const struct est_row *st = est_find(&reg, "passive_steepness");
    assert_non_null(st);
    double c0 = est_value_at(st, 0).num, c1 = est_value_at(st, 1).num;
    assert_true(c0 < 1 && c1 > 1);
    char msg[1500];
    int nrest = 0;
    for (int i = 0; i < reg.nrows; i++) {
        const struct est_row *r = &reg.row[i];
        if (strncmp(r->name, "passive_rest_", 13) != 0) continue;
        assert_true(r->op == EST_REST || r->op == EST_ADD);
        const char *d = strstr(r->key[0], "dof=");
        assert_non_null(d);
        char dof[32];
        snprintf(dof, sizeof dof, "%.*s", (int)strcspn(d + 4, ":"), d + 4);
        double s0 = est_value_at(r, 0).num, s1 = est_value_at(r, 1).num;
        for (int a = 0; a <= 8; a++)
            for (int b = 0; b <= 4; b++) {
                double s = s0 + a / 8.0 * (s1 - s0), c = c0 + b / 4.0 * (c1 - c0);
                if (drawn_passive(dof, s, c, r->op == EST_ADD, msg, sizeof msg) != HS_OK)
                    fail_msg("%s = %g with passive_steepness = %g: %s", r->name, s, c, msg);
            }
        nrest++;
    }
    assert_int_equal(nrest, 8); /* one rest row per degree of freedom */
    est_free(&reg);
    /* op rest keeps what the recipe states: each row's mean moment at its range's ends (the loop's two
     * branches averaged), here by hand from the cells, for the thumb IP moved by +20 deg */
    struct table *t = NULL;
    assert_int_equal(table_load("scenes/hand/passive.tsv", &t, &err), HS_OK);
    const char *names[] = {"rest_deg",        "rom_min_deg",         "rom_max_deg",
                           "load_k_flex_Nm",  "unload_k_flex_Nm",    "load_k_ext_Nm",
                           "unload_k_ext_Nm", "load_q_flex_per_rad", "load_q_ext_per_rad"};
    int col[9];
    for (int i = 0; i < 9; i++) col[i] = table_col(t, names[i], &err);
    for (int r = 0; r < t->nrows; r++) {
        if (strcmp(table_cell(t, r, 1), "IP_flex") != 0) continue;
        double v[2][9];
        for (int pass = 0; pass < 2; pass++) {
            for (int i = 0; i < 9; i++) v[pass][i] = strtod(table_cell(t, r, col[i]), NULL);
            if (pass) break;
            char txt[64];
            snprintf(txt, sizeof txt, "%.10g", v[0][0] + 20);
            assert_int_equal(table_set(t, r, col[0], txt, &err), HS_OK);
            assert_int_equal(est_rest_move(t, r, v[0][0], 20, &err), HS_OK);
        }
        for (int end = 1; end <= 2; end++) {
            double m[2];
            for (int pass = 0; pass < 2; pass++) {
                const double *x = v[pass];
                double d = (x[end] - x[0]) * (3.14159265358979323846 / 180), kf = 0.5 * (x[3] + x[4]),
                       ke = 0.5 * (x[5] + x[6]);
                m[pass] = ke * expm1(-x[8] * d) - kf * expm1(x[7] * d);
            }
            if (fabs(m[1] - m[0]) > 1e-6 * fabs(m[0]))
                fail_msg("%s IP_flex: the mean moment at %s moved from %g to %g N m", table_cell(t, r, 0), names[end],
                         m[0], m[1]);
        }
        assert_true(v[1][8] < v[0][8] &&
                    v[1][7] > v[0][7]); /* the extension side is longer, the flexion side shorter */
    }
    table_free(t);
    assert_int_equal(drawn_passive("IP_flex", 14.296875, 1.18671875, 1, msg, sizeof msg), HS_EINPUT);
    assert_non_null(strstr(msg, "levels not ordered at IP_flex"));
    assert_int_equal(drawn_passive("IP_flex", 14.296875, 1.18671875, 0, msg, sizeof msg), HS_OK);
}

/* ---- the band of a linear function through a registry sweep -------------------------------------- */

static void test_band_of_a_linear_function_through_a_sweep(void **state)
{
    (void)state;
    char reg[700], path[1000], sweep[800], out[800], errp[800];
    snprintf(reg, sizeof reg, "%s/linreg", tmp);
    mkdir(reg, 0700);
    snprintf(path, sizeof path, "%s/one.tsv", reg);
    write_text_or_fail(
        path, "name\tapplies\tkey\top\tnominal\tdistribution\ta\tb\tunit\tsource\n"
              "strength\tisometric\tdata:muscles/muscles.tsv:*:F0_N + data:muscles/muscles.tsv:*:Fiso_N\tscale\t1\t"
              "uniform\t0.5\t1.5\t1\ttest\n");
    snprintf(sweep, sizeof sweep, "%s/lin.cfg", tmp);
    char text[3000];
    snprintf(text, sizeof text,
             "base = \"%s/scenes/isometric.cfg\";\nmode = \"registry\";\nregistry = \"%s\";\ndraws = 64;\n", repo, reg);
    write_text_or_fail(sweep, text);
    snprintf(out, sizeof out, "%s/lin", tmp);
    snprintf(errp, sizeof errp, "%s/lin.err", tmp);
    const char *args[] = {"sweep", sweep, "-o", out, "--quiet", NULL};
    assert_int_equal(handsim_run(args, errp, 120), 0);
    /* the shipped figure, from a run of the scene itself */
    char run[800];
    snprintf(run, sizeof run, "%s/iso", tmp);
    const char *rargs[] = {"run", "scenes/isometric.cfg", "-o", run, "-q", NULL};
    assert_int_equal(handsim_run(rargs, errp, 60), 0);
    snprintf(path, sizeof path, "%s/results.tsv", run);
    struct table *rt = NULL, *bt = NULL;
    struct hs_error err = {0};
    assert_int_equal(table_load(path, &rt, &err), HS_OK);
    snprintf(path, sizeof path, "%s/bands.tsv", out);
    assert_int_equal(table_load(path, &bt, &err), HS_OK);
    assert_string_equal(bt->cols[4], "nominal");
    assert_string_equal(bt->cols[9], "failed");
    int checked = 0;
    for (int r = 0; r < bt->nrows; r++) {
        if (strcmp(table_cell(bt, r, 2), "force") != 0) continue;
        int k = -1;
        for (int i = 0; i < rt->nrows; i++)
            if (strcmp(table_cell(rt, i, 1), table_cell(bt, r, 1)) == 0) k = i;
        assert_true(k >= 0);
        double fiso = strtod(table_cell(rt, k, 3), NULL), nominal = strtod(table_cell(bt, r, 4), NULL);
        assert_true(nominal == fiso); /* variant 0 is the shipped scene, to the printed digit */
        assert_string_equal(table_cell(bt, r, 8), "64");
        assert_string_equal(table_cell(bt, r, 9), "0");
        /* the bound of tests/test_stats.c (2/N of the range) plus the 6 digits results.tsv prints */
        const double ps[] = {0.05, 0.5, 0.95};
        const int col[] = {5, 6, 7}, colh[] = {11, -1, 12};
        for (int j = 0; j < 3; j++) {
            double want = fiso * (0.5 + ps[j]);
            double bound = fiso * 2.0 / 64 + 1e-5 * fiso, got = strtod(table_cell(bt, r, col[j]), NULL);
            if (fabs(got - want) > bound)
                fail_msg("%s p%.2f: %g, analytic %g, bound %g", table_cell(bt, r, 1), ps[j], got, want, bound);
            if (colh[j] < 0) continue;
            got = strtod(table_cell(bt, r, colh[j]), NULL); /* the first 32 draws: twice the bound */
            if (fabs(got - want) > 2 * bound)
                fail_msg("%s half p%.2f: %g, analytic %g", table_cell(bt, r, 1), ps[j], got, want);
        }
        assert_string_equal(table_cell(bt, r, 14), "strength +1.00");
        checked++;
    }
    assert_int_equal(checked, 16); /* the 15 muscles and the extensors together (EI + EDC) */
    table_free(rt);
    table_free(bt);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reader),
        cmocka_unit_test(test_duplicate_name_names_both_lines),
        cmocka_unit_test(test_experiment_names_are_handsims),
        cmocka_unit_test(test_every_marked_estimate_is_in_the_registry),
        cmocka_unit_test(test_a_mark_without_a_row_is_found),
        cmocka_unit_test(test_passive_draws_keep_the_levels_ordered),
        cmocka_unit_test(test_band_of_a_linear_function_through_a_sweep),
        cmocka_unit_test(test_every_row_reaches_the_model),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
