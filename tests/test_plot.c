/* test_plot.c: scripts/plot on hand-made run folders (no simulation): which charts it draws by default
 * (the key ones that out/REPORT.md shows) and with --all, what its summary tables hold, and that the
 * charts are real PNGs of the documented sizes with their series drawn; one gnuplot per core draws the
 * same bytes as one gnuplot alone; a chart gnuplot cannot draw fails the script and only itself.
 * The drawing checks need gnuplot; without it only the --list checks run (the script's
 * listing needs no gnuplot), and the test says so. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

static char dir[64];

static void write_file(const char *name, const char *text)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    if (!f) fail_msg("cannot write %s", path);
    fputs(text, f);
    fclose(f);
}

/* the whole of a file (NUL-terminated; caller frees), or NULL when it does not exist */
static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    b[n] = 0;
    fclose(f);
    if (len) *len = (size_t)n;
    return b;
}

/* run scripts/plot with args (from the repository's root, where the tests run), stdout into
 * dir/out.txt, stderr into dir/err.txt; the exit status */
static int plot(const char *args)
{
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "bash scripts/plot %s > %s/out.txt 2> %s/err.txt", args, dir, dir);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static char *out_text(void)
{
    char path[128];
    snprintf(path, sizeof path, "%s/out.txt", dir);
    char *s = slurp(path, NULL);
    assert_non_null(s);
    return s;
}

static int have_gnuplot(void) { return system("command -v gnuplot > /dev/null 2>&1") == 0; }

/* A lateral pinch folder: three motors fused at several angles (rows out of order, a friction row that
 * is not a force), two cases drawn as levels; trajectory_1 and trajectory_4 with angle, activation and
 * force columns, some zero throughout. A sensitivity folder: two muscles, two DoFs, 0/50/100 %. */
static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/handsim_test_plot_%ld", (long)getpid());
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s/lp %s/sens", dir, dir, dir);
    if (system(cmd) != 0) return -1;
    write_file("lp/results.tsv", "experiment\tcase\tquantity\tvalue\tunit\n"
                                 "lateral_pinch\tfused_FPL_20\tforce\t7\tN\n"
                                 "lateral_pinch\tfused_AdP_10\tforce\t10\tN\n"
                                 "lateral_pinch\tfused_EPL_10\tforce\t4\tN\n"
                                 "lateral_pinch\tfused_AdP_0\tforce\t9\tN\n"
                                 "lateral_pinch\tfused_AdP_0\tfriction\t3\tN\n"
                                 "lateral_pinch\tfused_FPL_0\tforce\t8\tN\n"
                                 "lateral_pinch\tfused_EPL_0\tforce\t5\tN\n"
                                 "lateral_pinch\talternative\tforce\t13\tN\n"
                                 "lateral_pinch\toptimized\tforce\t11.5\tN\n");
    /* 17 rows: markers every 17 / 8 = 2 rows */
    char csv[4096];
    size_t n = (size_t)snprintf(csv, sizeof csv,
                                "time_s,IP_flex_deg,MP_flex_deg,act_FPL,act_AdP,force_FPL_N,pad_TDP_normal_N\n");
    for (int i = 0; i < 17; i++)
        n += (size_t)snprintf(csv + n, sizeof csv - n, "%.2f,%d,0,%.2f,0,%d,%d\n", 0.1 * i, 2 * i, 0.05 * i, i, i % 3);
    write_file("lp/trajectory_4.csv", csv);
    /* case 1: every force zero, so no force chart */
    n = (size_t)snprintf(csv, sizeof csv, "time_s,IP_flex_deg,act_FPL,force_FPL_N,pad_TDP_normal_N\n");
    for (int i = 0; i < 5; i++) n += (size_t)snprintf(csv + n, sizeof csv - n, "%d,%d,0.5,0,0\n", i, i);
    write_file("lp/trajectory_1.csv", csv);
    char tsv[4096];
    n = (size_t)snprintf(tsv, sizeof tsv, "experiment\tcase\tquantity\tvalue\tunit\n");
    const char *muscles[2] = {"FPL", "AdP"}, *dofs[2] = {"IP_flex", "CMC_add"};
    for (int m = 0; m < 2; m++)
        for (int p = 0; p <= 100; p += 50)
            for (int d = 0; d < 2; d++)
                n += (size_t)snprintf(tsv + n, sizeof tsv - n, "sensitivity\t%s\t%s@%d\t%d\tdeg\n", muscles[m], dofs[d],
                                      p, (m + 1) * p / 10 + d);
    write_file("sens/results.tsv", tsv);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd) == 0 ? 0 : -1;
}

/* The default set is the summary charts and the angles and forces of case 4 (no trajectory.csv);
 * --all adds every case's three series charts, less those whose columns are all zero. */
static void test_list(void **state)
{
    (void)state;
    char expect[1024], args[256];
    char *s;
    snprintf(args, sizeof args, "--list %s/lp %s/sens", dir, dir);
    assert_int_equal(plot(args), 0);
    s = out_text();
    snprintf(expect, sizeof expect,
             "%s/lp/plots/lateral_pinch.png\n%s/sens/plots/sensitivity.png\n"
             "%s/lp/plots/trajectory_4_angles.png\n%s/lp/plots/trajectory_4_forces.png\n",
             dir, dir, dir, dir);
    assert_string_equal(s, expect);
    free(s);
    snprintf(args, sizeof args, "--all --list %s/lp/", dir);
    assert_int_equal(plot(args), 0);
    s = out_text();
    snprintf(expect, sizeof expect,
             "%s/lp/plots/lateral_pinch.png\n"
             "%s/lp/plots/trajectory_1_angles.png\n%s/lp/plots/trajectory_1_activations.png\n"
             "%s/lp/plots/trajectory_4_angles.png\n%s/lp/plots/trajectory_4_activations.png\n"
             "%s/lp/plots/trajectory_4_forces.png\n",
             dir, dir, dir, dir, dir, dir);
    assert_string_equal(s, expect);
    free(s);
    /* a trajectory.csv is the key case when there is one */
    write_file("lp/trajectory.csv", "time_s,IP_flex_deg\n0,1\n1,2\n");
    snprintf(args, sizeof args, "--list %s/lp", dir);
    assert_int_equal(plot(args), 0);
    s = out_text();
    snprintf(expect, sizeof expect, "%s/lp/plots/lateral_pinch.png\n%s/lp/plots/trajectory_angles.png\n", dir, dir);
    assert_string_equal(s, expect);
    free(s);
    char path[128];
    snprintf(path, sizeof path, "%s/lp/trajectory.csv", dir);
    assert_int_equal(unlink(path), 0);
    /* bad options: exit 2 */
    assert_int_equal(plot("--no-such-option"), 2);
    assert_int_equal(plot("-j 0 lp"), 2);
    assert_int_equal(plot("-j two lp"), 2);
    /* a folder that is not one: 1 */
    snprintf(args, sizeof args, "--list %s/no_such_folder", dir);
    assert_int_equal(plot(args), 1);
}

/* count the pixels of one colour (exact, opaque) */
static long pixels_of(const uint8_t *rgba, int w, int h, uint32_t rgb)
{
    long k = 0;
    for (long i = 0; i < (long)w * h; i++)
        if (rgba[4 * i] == (rgb >> 16 & 255) && rgba[4 * i + 1] == (rgb >> 8 & 255) && rgba[4 * i + 2] == (rgb & 255) &&
            rgba[4 * i + 3] == 255)
            k++;
    return k;
}

static uint8_t *read_png(const char *path, int *w, int *h)
{
    png_image img;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path)) fail_msg("%s is not a PNG: %s", path, img.message);
    img.format = PNG_FORMAT_RGBA;
    *w = (int)img.width;
    *h = (int)img.height;
    uint8_t *rgba = malloc(PNG_IMAGE_SIZE(img));
    assert_non_null(rgba);
    assert_true(png_image_finish_read(&img, NULL, rgba, 0, NULL));
    return rgba;
}

/* The tables behind the summary charts, against the fixture by hand: the fused forces sorted by
 * motor then angle (the friction row and the level cases left out); one block per muscle in the
 * table's order, the DoFs as columns. Then the charts: PNGs of 1000 x 600 (sensitivity 1600 x 1400),
 * each series in its line type's colour: in the pinch chart the third motor's line (FPL, line type 3,
 * #009e73, a colour no level uses) is drawn, so each motor's line found its own rows. */
static void test_draw(void **state)
{
    (void)state;
    if (!have_gnuplot()) {
        fprintf(stderr, "test_draw: gnuplot missing, the drawing checks not run\n");
        return;
    }
    char args[256], path[256];
    snprintf(args, sizeof args, "-j 2 %s/lp %s/sens", dir, dir);
    if (plot(args) != 0) {
        snprintf(path, sizeof path, "cat %s/err.txt >&2", dir);
        assert_int_equal(system(path), 0);
        fail_msg("scripts/plot failed");
    }
    char *s = out_text();
    char expect[1024];
    snprintf(expect, sizeof expect,
             "scripts/plot: wrote %s/lp/plots/lateral_pinch.png and its .svg\n"
             "scripts/plot: wrote %s/sens/plots/sensitivity.png and its .svg\n"
             "scripts/plot: wrote %s/lp/plots/trajectory_4_angles.png and its .svg\n"
             "scripts/plot: wrote %s/lp/plots/trajectory_4_forces.png and its .svg\n",
             dir, dir, dir, dir);
    assert_string_equal(s, expect);
    free(s);
    /* only the key charts: no activations chart by default */
    snprintf(path, sizeof path, "%s/lp/plots/trajectory_4_activations.png", dir);
    assert_int_not_equal(access(path, F_OK), 0);

    snprintf(path, sizeof path, "%s/lp/plots/lateral_pinch.dat", dir);
    s = slurp(path, NULL);
    assert_non_null(s);
    assert_string_equal(s, "AdP 0 9\nAdP 10 10\nEPL 0 5\nEPL 10 4\nFPL 0 8\nFPL 20 7\n");
    free(s);
    snprintf(path, sizeof path, "%s/sens/plots/sensitivity.dat", dir);
    s = slurp(path, NULL);
    assert_non_null(s);
    assert_string_equal(s, "# pct IP_flex CMC_add\n"
                           "# FPL\n0 0 1\n50 5 6\n100 10 11\n\n\n"
                           "# AdP\n0 0 1\n50 10 11\n100 20 21\n\n\n");
    free(s);

    static const struct {
        const char *name;
        int w, h;
        uint32_t colour;
    } charts[] = {
        {"lp/plots/lateral_pinch.png", 1000, 600, 0x009e73},
        {"lp/plots/trajectory_4_angles.png", 1000, 600, 0x0072b2}, /* IP_flex, line type 1 */
        {"lp/plots/trajectory_4_forces.png", 1000, 800, 0xd55e00}, /* the pad force, line type 2, lower panel */
        {"sens/plots/sensitivity.png", 1600, 1400, 0xd55e00},      /* CMC_add, line type 2 */
    };
    for (size_t i = 0; i < sizeof charts / sizeof charts[0]; i++) {
        int w, h;
        snprintf(path, sizeof path, "%s/%s", dir, charts[i].name);
        uint8_t *rgba = read_png(path, &w, &h);
        assert_int_equal(w, charts[i].w);
        assert_int_equal(h, charts[i].h);
        if (pixels_of(rgba, w, h, charts[i].colour) < 20)
            fail_msg("%s: the series of colour %06x is not drawn", path, charts[i].colour);
        free(rgba);
    }
    /* every chart's SVG beside its PNG, of the same size, its legends in words and not the CSV's column
     * names; the forces chart in two panels, muscle forces above pad forces, each with its own axis */
    static const struct {
        const char *name, *size, *words[4], *not [3];
    } svgs[] = {
        {"lp/plots/trajectory_4_forces.svg",
         "width=\"1000\" height=\"800\"",
         {"FPL force", "thumb distal pad", "muscle force (N)", "pad normal force (N)"},
         {"force_FPL_N", "pad_TDP", NULL}},
        {"lp/plots/trajectory_4_angles.svg",
         "width=\"1000\" height=\"600\"",
         {"thumb IP flexion", "angle (deg)", NULL, NULL},
         {"IP_flex_deg", NULL, NULL}},
        {"sens/plots/sensitivity.svg",
         "width=\"1600\" height=\"1400\"",
         {"thumb IP flexion", "thumb CMC adduction", NULL, NULL},
         {"IP_flex", "CMC_add", NULL}},
        {"lp/plots/lateral_pinch.svg",
         "width=\"1000\" height=\"600\"",
         {"IP fused, FPL alone", "alternative pattern (13 N)", "optimized pattern (11.5 N)", "pinch force (N)"},
         {NULL, NULL, NULL}},
    };
    for (size_t i = 0; i < sizeof svgs / sizeof svgs[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, svgs[i].name);
        char *svg = slurp(path, NULL);
        if (!svg || !strstr(svg, "<svg") || !strstr(svg, "</svg>")) fail_msg("%s: no SVG", path);
        if (!strstr(svg, svgs[i].size)) fail_msg("%s: not %s", path, svgs[i].size);
        for (int k = 0; k < 4 && svgs[i].words[k]; k++)
            if (!strstr(svg, svgs[i].words[k])) fail_msg("%s: no '%s'", path, svgs[i].words[k]);
        for (int k = 0; k < 3 && svgs[i].not [k]; k++)
            if (strstr(svg, svgs[i].not [k])) fail_msg("%s: a column name '%s' in the chart", path, svgs[i].not [k]);
        free(svg);
    }
    /* the two panels: "muscle force (N)" above "pad normal force (N)" (SVG draws in reading order) */
    snprintf(path, sizeof path, "%s/lp/plots/trajectory_4_forces.svg", dir);
    s = slurp(path, NULL);
    assert_true(strstr(s, "muscle-tendon forces") < strstr(s, "contact forces of the finger pads"));
    free(s);
    /* the pinch chart without its FPL rows: no line type 3 anywhere (the colour test can fail) */
    write_file("lp/results.tsv",
               "experiment\tcase\tquantity\tvalue\tunit\n"
               "lateral_pinch\tfused_AdP_0\tforce\t9\tN\nlateral_pinch\tfused_EPL_0\tforce\t5\tN\n"
               "lateral_pinch\tfused_AdP_10\tforce\t10\tN\nlateral_pinch\tfused_EPL_10\tforce\t4\tN\n");
    snprintf(args, sizeof args, "%s/lp", dir);
    assert_int_equal(plot(args), 0);
    int w, h;
    snprintf(path, sizeof path, "%s/lp/plots/lateral_pinch.png", dir);
    uint8_t *rgba = read_png(path, &w, &h);
    assert_int_equal(pixels_of(rgba, w, h, 0x009e73), 0);
    assert_true(pixels_of(rgba, w, h, 0xd55e00) >= 20); /* EPL, line type 2 */
    free(rgba);
}

/* Every chart (--all) drawn by two gnuplot processes is the same file, byte for byte, as drawn by one. */
static void test_parallel_same_bytes(void **state)
{
    (void)state;
    if (!have_gnuplot()) return;
    static const char *names[] = {
        "lateral_pinch.png",       "trajectory_1_angles.png",      "trajectory_1_activations.png",
        "trajectory_4_angles.png", "trajectory_4_activations.png", "trajectory_4_forces.png"};
    enum { N = sizeof names / sizeof names[0] };
    char *one[N];
    size_t len[N];
    char args[256], path[256];
    snprintf(args, sizeof args, "--all -j 1 %s/lp", dir);
    assert_int_equal(plot(args), 0);
    for (int i = 0; i < N; i++) {
        snprintf(path, sizeof path, "%s/lp/plots/%s", dir, names[i]);
        one[i] = slurp(path, &len[i]);
        if (!one[i]) fail_msg("no %s", path);
        assert_true(len[i] > 1000);
    }
    snprintf(args, sizeof args, "--all -j 2 %s/lp", dir);
    assert_int_equal(plot(args), 0);
    for (int i = 0; i < N; i++) {
        size_t n;
        snprintf(path, sizeof path, "%s/lp/plots/%s", dir, names[i]);
        char *two = slurp(path, &n);
        assert_non_null(two);
        assert_int_equal(n, len[i]);
        assert_memory_equal(two, one[i], n);
        free(two);
        free(one[i]);
    }
}

/* A level gnuplot cannot draw (a value that is no number) fails the pinch chart only: exit 1, that chart
 * named on stderr and not left behind from the run before, the other charts of the same gnuplot drawn. */
static void test_bad_chart_costs_only_itself(void **state)
{
    (void)state;
    if (!have_gnuplot()) return;
    char args[256], path[256];
    snprintf(args, sizeof args, "-j 1 %s/lp", dir);
    assert_int_equal(plot(args), 0);
    snprintf(path, sizeof path, "%s/lp/plots/lateral_pinch.png", dir);
    assert_int_equal(access(path, F_OK), 0);
    write_file("lp/results.tsv", "experiment\tcase\tquantity\tvalue\tunit\n"
                                 "lateral_pinch\tfused_AdP_0\tforce\t9\tN\nlateral_pinch\tfused_AdP_10\tforce\t10\tN\n"
                                 "lateral_pinch\talternative\tforce\tnope\tN\n");
    assert_int_equal(plot(args), 1);
    snprintf(path, sizeof path, "%s/err.txt", dir);
    char *e = slurp(path, NULL);
    assert_non_null(e);
    char want[200];
    snprintf(want, sizeof want, "%s/lp/plots/lateral_pinch.png was not written", dir);
    if (!strstr(e, want)) fail_msg("stderr does not name the chart: %s", e);
    free(e);
    snprintf(path, sizeof path, "%s/lp/plots/lateral_pinch.png", dir);
    assert_int_not_equal(access(path, F_OK), 0);
    static const char *drawn[] = {"trajectory_4_angles.png", "trajectory_4_forces.png"};
    for (int i = 0; i < 2; i++) {
        int w, h;
        snprintf(path, sizeof path, "%s/lp/plots/%s", dir, drawn[i]);
        free(read_png(path, &w, &h));
        assert_int_equal(w, 1000);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_list, setup, teardown),
        cmocka_unit_test_setup_teardown(test_draw, setup, teardown),
        cmocka_unit_test_setup_teardown(test_parallel_same_bytes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_chart_costs_only_itself, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
