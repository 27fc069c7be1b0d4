/* test_fuzz_regress.c: the fuzz harnesses' bodies (tests/fuzz/fuzz_targets.c) over the regression
 * corpus tests/fuzz/regress/ (every input that once made a loader crash, read out of bounds or hang),
 * the hand-written seeds tests/fuzz/seed/, and the live scenes, sweep files and data tables. Each input must end
 * in a clean status: HS_OK or HS_EINPUT, never a crash (under `make asan`, never a sanitizer report).
 * The live scenes and tables must load (HS_OK), which also proves the harnesses reach the loaders. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "fuzz/fuzz_targets.c"
#include <dirent.h>

static const char *data_dir(void)
{
    const char *d = getenv("HANDSIM_DATA");
    return d && d[0] ? d : ".";
}

static int setup(void **state)
{
    (void)state;
    return fuzz_init(data_dir());
}

static int teardown(void **state)
{
    (void)state;
    fuzz_fini();
    return 0;
}

/* Feed every regular file of dir (suffix "" = any) to fn; returns how many; fails on a bad status. */
static int replay(const char *dir, const char *suffix, int (*fn)(const uint8_t *, size_t), int must_load)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", data_dir(), dir);
    DIR *d = opendir(path);
    if (!d) return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t L = strlen(e->d_name), S = strlen(suffix);
        if (e->d_name[0] == '.' || L < S || strcmp(e->d_name + L - S, suffix)) continue;
        char file[2048];
        snprintf(file, sizeof file, "%s/%s", path, e->d_name);
        size_t len = 0;
        char *buf = slurp(file, &len);
        if (!buf) continue;
        int rc = fn((const uint8_t *)buf, len);
        free(buf);
        if (must_load ? rc != HS_OK : rc != HS_OK && rc != HS_EINPUT) {
            print_error("%s: status %d (expected %s)\n", file, rc, must_load ? "0" : "0 or 2");
            fail();
        }
        n++;
    }
    closedir(d);
    return n;
}

static void test_scene_regress_corpus(void **state)
{
    (void)state;
    int n = replay("tests/fuzz/regress/scene", "", fuzz_scene_one, 0);
    assert_true(n >= 1);
    replay("tests/fuzz/seed/scene", "", fuzz_scene_one, 0);
    replay("tests/scenes", ".cfg", fuzz_scene_one, 0);
}

static void test_tables_regress_corpus(void **state)
{
    (void)state;
    int n = replay("tests/fuzz/regress/tables", "", fuzz_tables_one, 0);
    assert_true(n >= 1);
    replay("tests/fuzz/seed/tables", "", fuzz_tables_one, 0);
}

static void test_sweep_regress_corpus(void **state)
{
    (void)state;
    int n = replay("tests/fuzz/regress/sweep", "", fuzz_sweep_one, 0);
    assert_true(n >= 3);
    replay("tests/fuzz/seed/sweep", "", fuzz_sweep_one, 0);
}

/* the excitation reader's and the plan readers' corpora (selector byte first, fuzz_targets.h) */
static void test_excitation_and_plan_regress_corpus(void **state)
{
    (void)state;
    assert_true(replay("tests/fuzz/regress/excitation", "", fuzz_excitation_one, 0) >= 2);
    assert_true(replay("tests/fuzz/regress/plan", "", fuzz_plan_one, 0) >= 2);
}

/* A live file behind a selector byte through one of the harnesses: it loads. */
static void load_with_selector(const char *rel, uint8_t selector, int (*fn)(const uint8_t *, size_t))
{
    char src[1024];
    size_t len = 0;
    snprintf(src, sizeof src, "%s/%s", data_dir(), rel);
    char *t = slurp(src, &len);
    assert_non_null(t);
    uint8_t *in = malloc(len + 1);
    assert_non_null(in);
    in[0] = selector;
    memcpy(in + 1, t, len);
    int rc = fn(in, len + 1);
    if (rc != HS_OK) print_error("%s: status %d\n", rel, rc);
    assert_int_equal(rc, HS_OK);
    free(in);
    free(t);
}

/* the shipped stimulation file, profile and plan load: the harnesses reach the readers whole */
static void test_live_excitation_and_plan_load(void **state)
{
    (void)state;
    load_with_selector("scenes/stim/palmar_open_close.csv", 0, fuzz_excitation_one);
    load_with_selector("scenes/plans/tetraplegic_high.cfg", 0, fuzz_plan_one);
    load_with_selector("scenes/plans/plan_tetraplegic_high.cfg", 1, fuzz_plan_one);
}

/* every sweep file of scenes/sweeps/ loads: the harness reaches the expansion and the base scene */
static void test_live_sweeps_load(void **state)
{
    (void)state;
    assert_true(replay("scenes/sweeps", ".cfg", fuzz_sweep_one, 1) >= 2);
}

/* every scene of scenes/ loads with its @include, its cases and its hand */
static void test_live_scenes_load(void **state)
{
    (void)state;
    assert_true(replay("scenes", ".cfg", fuzz_scene_one, 1) >= 5);
}

/* every live table, behind its selector byte, loads: the harness reaches model_load intact */
static void test_live_tables_load(void **state)
{
    (void)state;
    for (int k = 0; k < FUZZ_NTABLES; k++) {
        size_t len = 0;
        char src[1024];
        snprintf(src, sizeof src, "%s/%s", data_dir(), fuzz_table_path[k]);
        char *t = slurp(src, &len);
        assert_non_null(t);
        uint8_t *in = malloc(len + 1);
        assert_non_null(in);
        in[0] = (uint8_t)k;
        memcpy(in + 1, t, len);
        int rc = fuzz_tables_one(in, len + 1);
        if (rc != HS_OK) print_error("%s: status %d\n", fuzz_table_path[k], rc);
        assert_int_equal(rc, HS_OK);
        /* the same table cut in half is a clean error or still loads (comments only), never a crash */
        rc = fuzz_tables_one(in, len / 2 + 1);
        assert_true(rc == HS_OK || rc == HS_EINPUT);
        free(in);
        free(t);
    }
}

/* inputs a fuzzer finds quickly, kept here so they are replayed even without the corpus folder */
static void test_small_inputs(void **state)
{
    (void)state;
    static const char *const scenes[] = {"",
                                         "experiment",
                                         "experiment = 1;",
                                         "experiment = \"x\"; hand = 3;",
                                         "experiment = \"x\"; cases = ( 1 );",
                                         "experiment = \"x\"; cases = ( { } );",
                                         "@include \"scene.cfg\"",
                                         "experiment = \"x\"; object = { kind = \"plane\"; normal = [0, 0, 0]; };",
                                         "experiment = \"x\"; outputs = { size = \"0x0\"; };",
                                         "experiment = \"x\"; time_step_ms = 1e400;"};
    for (size_t i = 0; i < sizeof scenes / sizeof *scenes; i++) {
        int rc = fuzz_scene_one((const uint8_t *)scenes[i], strlen(scenes[i]));
        assert_int_equal(rc, HS_EINPUT);
    }
    static const char *const tables[] = {
        "\003",        "\003a\tb\n1\n",      "\003a\ta\n",
        "\000x\n\t\n", "\011mu_pad\n1\n2\n", "\012quantity\tvalue\nlateral_radius_cm\tnan\n"};
    for (size_t i = 0; i < sizeof tables / sizeof *tables; i++) {
        size_t len = strlen(tables[i] + 1) + 1;
        int rc = fuzz_tables_one((const uint8_t *)tables[i], len);
        assert_true(rc == HS_EINPUT);
    }
}

/* The table as a file and the same bytes from memory: the same cells, line numbers and errors (one
 * parser reads both). The texts cover comments, a blank line, CRLF, an empty cell, a short row,
 * a NUL byte, no header, and no final line break. */
static void test_table_text_reads_as_file(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        size_t len;
        int status, line;
    } c[] = {
        {"# c\n\na\tb\r\n1\t\n\n2\t3", 0, HS_OK, 0},
        {"a\tb\n1\n", 0, HS_EINPUT, 2},
        {"# only\n", 0, HS_EINPUT, 1},
        {"", 0, HS_EINPUT, 0},
        {"a\n1\n2\0x\n", 8, HS_EINPUT, 3}, /* 8 bytes: the NUL inside line 3 */
    };
    char file[1024];
    path_in(file, sizeof file, tmp_dir, "text_vs_file.tsv");
    for (size_t i = 0; i < sizeof c / sizeof *c; i++) {
        size_t len = c[i].len ? c[i].len : strlen(c[i].text);
        assert_int_equal(spit(file, c[i].text, len), 0);
        struct table *tf = NULL, *tm = NULL;
        struct hs_error ef = {0}, em = {0};
        int rf = table_load(file, &tf, &ef), rm = table_load_text(c[i].text, len, file, &tm, &em);
        assert_int_equal(rf, c[i].status);
        assert_int_equal(rm, c[i].status);
        assert_int_equal(ef.line, c[i].line);
        assert_int_equal(em.line, c[i].line);
        assert_string_equal(ef.file, em.file);
        assert_string_equal(ef.msg, em.msg);
        if (rf == HS_OK) {
            /* the first text: header a, b; rows "1","" on line 4 and "2","3" on line 6 */
            assert_int_equal(tm->ncols, 2);
            assert_int_equal(tm->nrows, 2);
            assert_int_equal(tm->line[0], 4);
            assert_int_equal(tm->line[1], 6);
            assert_string_equal(table_cell(tm, 0, 1), "");
            assert_string_equal(table_cell(tm, 1, 1), "3");
            assert_string_equal(tm->path, file);
            for (int k = 0; k < tf->nrows * tf->ncols; k++) assert_string_equal(tf->cells[k], tm->cells[k]);
        }
        table_free(tf);
        table_free(tm);
    }
    remove(file);
}

/* A table held in memory replaces exactly that one file for the loaders, and only until cleared:
 * the index distal phalanx at 0.2 HL is 0.2 x 19 cm = 3.8 cm long with it, 0.097 x 19 = 1.843 cm
 * (the file's value) without it. */
static void test_table_memory_replaces_one_file(void **state)
{
    (void)state;
    static const char seg[] = "segment\tlength_frac_HL\tdiameter_frac_HB\nthumb_MC\t0.251\t0.229\n"
                              "thumb_PP\t0.196\t0.229\nthumb_DP\t0.158\t0.212\nindex_PP\t0.265\t0.229\n"
                              "index_MP\t0.143\t0.198\nindex_DP\t0.2\t0.1755\n";
    char path[1024];
    path_in(path, sizeof path, data_root, "scenes/hand/segments.tsv");
    static struct hand_model m;
    struct hs_error err = {0};
    table_memory_set(path, seg, sizeof seg - 1);
    assert_int_equal(model_load_geometry(&m, data_root, 0.19, 0.09, &err), HS_OK);
    assert_true(fabs(m.seg[SEG_INDEX_DP].length_m - 0.038) < 1e-12);
    assert_true(fabs(m.seg[SEG_INDEX_PP].length_m - 0.265 * 0.19) < 1e-12);
    /* another path is still read from its file */
    char other[1024];
    path_in(other, sizeof other, data_root, "scenes/hand/bases.tsv");
    struct table *t = NULL;
    assert_int_equal(table_load(other, &t, &err), HS_OK);
    assert_int_equal(table_col(t, "digit", &err), 0);
    table_free(t);
    table_memory_set(NULL, NULL, 0);
    assert_int_equal(model_load_geometry(&m, data_root, 0.19, 0.09, &err), HS_OK);
    assert_true(fabs(m.seg[SEG_INDEX_DP].length_m - 0.097 * 0.19) < 1e-12);
    /* an error in the memory table names the path given, at its line */
    static const char bad[] = "segment\tlength_frac_HL\tdiameter_frac_HB\nthumb_MC\t0.251\n";
    table_memory_set(path, bad, sizeof bad - 1);
    assert_int_equal(model_load_geometry(&m, data_root, 0.19, 0.09, &err), HS_EINPUT);
    table_memory_set(NULL, NULL, 0);
    assert_string_equal(err.file, path);
    assert_int_equal(err.line, 2);
}

/* model_load remembers the last passive table that passed, by its cells: a different table is
 * never served the remembered parameters, and a bad one is refused even after a good one. The
 * normal CMC_flex row's viscous coefficient B doubled (0.0094046 -> 0.0188092 N m s/rad; B plays
 * no part in the levels' order, which is checked at omega = 0) must reach the model. */
static void test_passive_memo_follows_the_table(void **state)
{
    (void)state;
    char path[1024];
    path_in(path, sizeof path, data_root, "scenes/hand/passive.tsv");
    size_t len = 0;
    char *text = slurp(path, &len);
    assert_non_null(text);
    char *edited = malloc(len + 1), *cut = malloc(len + 1);
    assert_non_null(edited);
    assert_non_null(cut);
    memcpy(edited, text, len);
    edited[len] = '\0';
    char *b = strstr(edited, "\t0.0094046\t");
    assert_non_null(b);
    memcpy(b, "\t0.0188092\t", 11);
    /* the first data row removed: normal CMC_flex has no row */
    char *row = strstr(text, "\nnormal\tCMC_flex\t");
    assert_non_null(row);
    char *eol = strchr(row + 1, '\n');
    size_t head = (size_t)(row - text), cut_len = head + (len - (size_t)(eol - text));
    memcpy(cut, text, head);
    memcpy(cut + head, eol, len - (size_t)(eol - text));
    static struct hand_model m;
    struct model_spec spec;
    model_spec_default(&spec);
    snprintf(spec.data_dir, sizeof spec.data_dir, "%s", data_root);
    struct hs_error err = {0};
    for (int pass = 0; pass < 2; pass++) { /* the second pass starts with every table remembered once */
        assert_int_equal(model_load(&m, &spec, &err), HS_OK);
        assert_true(fabs(m.passive[DOF_CMC_FLEX].viscous_Nm_s_per_rad - 0.0094046) < 1e-12);
        table_memory_set(path, edited, len);
        assert_int_equal(model_load(&m, &spec, &err), HS_OK);
        assert_true(fabs(m.passive[DOF_CMC_FLEX].viscous_Nm_s_per_rad - 0.0188092) < 1e-12);
        table_memory_set(path, cut, cut_len);
        assert_int_equal(model_load(&m, &spec, &err), HS_EINPUT);
        assert_string_equal(err.file, path);
        table_memory_set(NULL, NULL, 0);
    }
    assert_int_equal(model_load(&m, &spec, &err), HS_OK);
    assert_true(fabs(m.passive[DOF_CMC_FLEX].viscous_Nm_s_per_rad - 0.0094046) < 1e-12);
    free(text);
    free(edited);
    free(cut);
}

/* A passive range of motion beyond (-180, 180) deg is refused at its cell: the checks walk the range
 * in 0.05 deg steps, and -1.1e28 deg (a fuzzer's find) made that step count overflow an int. */
static void test_passive_range_bounded(void **state)
{
    (void)state;
    char path[1024];
    path_in(path, sizeof path, data_root, "scenes/hand/passive.tsv");
    size_t len = 0;
    char *text = slurp(path, &len);
    assert_non_null(text);
    char *edited = malloc(len + 16);
    assert_non_null(edited);
    /* the normal CMC_add row's rom_min_deg, -28 (its first "\t-28\t"), becomes -180 */
    char *at = strstr(text, "\t-28\t15\t");
    assert_non_null(at);
    size_t head = (size_t)(at - text);
    memcpy(edited, text, head);
    size_t n = head + (size_t)sprintf(edited + head, "\t-180\t15\t");
    memcpy(edited + n, at + 8, len - head - 8);
    n += len - head - 8;
    int line = 1;
    for (size_t i = 0; i < head; i++) line += text[i] == '\n';
    static struct passive_params pp[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    struct hs_error err = {0};
    table_memory_set(path, edited, n);
    int rc = passive_load(path, pp, &err);
    table_memory_set(NULL, NULL, 0);
    assert_int_equal(rc, HS_EINPUT);
    assert_int_equal(err.line, line);
    assert_string_equal(err.key, "rom_min_deg");
    /* -179 is a range still */
    memcpy(edited + head, "\t-179\t15\t", 9);
    table_memory_set(path, edited, n);
    rc = passive_load(path, pp, &err);
    table_memory_set(NULL, NULL, 0);
    if (rc) print_error("%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    assert_true(rc == HS_OK || (rc == HS_EINPUT && strcmp(err.key, "rom_min_deg") != 0));
    free(edited);
    free(text);
}

/* A data target's row "=PB" names no column to choose the row by: refused as such (a fuzzer's find:
 * the row test read the cell before a row's first). */
static void test_sweep_row_needs_a_column(void **state)
{
    (void)state;
    static const char text[] = "base = \"../lateral_pinch.cfg\";\nmode = \"grid\";\nparameters = (\n"
                               "  { key = \"data:muscles/moment_arms.tsv:=PB:*\"; name = \"s\"; op = \"scale\"; "
                               "values = [1.1]; }\n);\ncollect = [\"force\"];\n";
    char path[1024];
    path_in(path, sizeof path, tmp_dir, "scenes/sweeps/fuzz.cfg");
    static struct sweep sw;
    struct hs_error err = {0};
    int rc = sweep_load_text(text, sizeof text - 1, path, tmp_dir, &sw, &err);
    sweep_free(&sw);
    if (!strstr(err.msg, "needs the column's name"))
        print_error("%s:%d: %s: %s\n", err.file, err.line, err.key, err.msg);
    assert_int_equal(rc, HS_EINPUT);
    assert_int_equal(err.line, 4);
    assert_non_null(strstr(err.msg, "needs the column's name"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scene_regress_corpus),
        cmocka_unit_test(test_tables_regress_corpus),
        cmocka_unit_test(test_sweep_regress_corpus),
        cmocka_unit_test(test_live_sweeps_load),
        cmocka_unit_test(test_excitation_and_plan_regress_corpus),
        cmocka_unit_test(test_live_excitation_and_plan_load),
        cmocka_unit_test(test_live_scenes_load),
        cmocka_unit_test(test_live_tables_load),
        cmocka_unit_test(test_small_inputs),
        cmocka_unit_test(test_table_text_reads_as_file),
        cmocka_unit_test(test_table_memory_replaces_one_file),
        cmocka_unit_test(test_passive_memo_follows_the_table),
        cmocka_unit_test(test_passive_range_bounded),
        cmocka_unit_test(test_sweep_row_needs_a_column),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
