/* test_viewer_html.c: the HTML pages handsim writes, without a browser (tests/test_viewer opens view.html in
 * one). The Markdown page (view_markdown.h: REPORT.html, PLAN.html): the same content with its table, a
 * chart inline as SVG where its .svg twin lies beside the PNG, a picture without one left as <img>, a
 * table of contents whose every link has its heading; handsim html replaces only a page it wrote. The
 * view page (handsim run --viewer), filled into a template of the test's own (so that no node is needed):
 * 2 s of palmar_dynamic at 30 and at 10 frames per simulated second are 61 and 21 frames (t = 0 and the
 * end included), and the plotted headline (the caption's grip) ends at the run's reported grip; the finger's
 * angles, printed with their degree sign, are plotted in degrees and end at its reported posture; tip pinch's
 * meter is in the frames as a cylinder of its faces' size, in more than one pose (it slides). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <sys/stat.h>
#include "handsim_run.h"
#include "view_markdown.h"

static char tmp[256];

static int setup(void **state)
{
    (void)state;
    return make_tmp(tmp, sizeof tmp, "viewer-html") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)n, f), (size_t)n);
    b[n] = '\0';
    fclose(f);
    return b;
}

static const char MD[] = "# Report title\n\nIntro text.\n\n## Alpha\n\n| case | force (N) |\n|---|---|\n| 1 | 2.5 |\n\n"
                         "![chart](plots/chart.png)\n\n![still](still.png)\n\n## Beta & more\n\n### Beta one\n\nEnd.\n";

static void test_markdown_page(void **state)
{
    (void)state;
    char dir[400], path[500];
    snprintf(dir, sizeof dir, "%s/plots", tmp);
    assert_int_equal(mkdir(dir, 0777), 0);
    snprintf(path, sizeof path, "%s/plots/chart.svg", tmp);
    write_text(path, "<?xml version=\"1.0\"?>\n<svg width=\"10\" height=\"10\" xmlns=\"http://www.w3.org/2000/svg\">\n"
                     "<circle id=\"mark\" r=\"3\"/>\n</svg>\n");
    snprintf(path, sizeof path, "%s/plots/chart.png", tmp);
    write_text(path, "png");
    char *html = NULL;
    size_t n = 0;
    struct hs_error err = {0};
    assert_int_equal(view_markdown_page(MD, strlen(MD), tmp, &html, &n, &err), HS_OK);
    assert_int_equal(strlen(html), n);
    assert_memory_equal(html, VIEW_HTML_MARK, strlen(VIEW_HTML_MARK));
    assert_non_null(strstr(html, "<title>Report title</title>"));
    assert_non_null(strstr(html, "<td>2.5</td>"));        /* the table, as a table */
    assert_non_null(strstr(html, "<circle id=\"mark\"")); /* the chart inline */
    assert_null(strstr(html, "<?xml"));
    assert_null(strstr(html, "src=\"plots/chart.png\""));
    assert_non_null(strstr(html, "<img src=\"still.png\"")); /* no twin: linked */
    assert_non_null(strstr(html, "default-src 'none'"));
    /* the contents before the first section, and every link of it has its heading */
    const char *nav = strstr(html, "<nav>"), *alpha = strstr(html, "<h2 id=\"alpha\">Alpha</h2>");
    assert_non_null(nav);
    assert_non_null(alpha);
    assert_true(nav < alpha);
    assert_non_null(strstr(html, "<h2 id=\"beta-more\">Beta &amp; more</h2>"));
    assert_non_null(strstr(html, "<h3 id=\"beta-one\">Beta one</h3>"));
    int links = 0;
    for (const char *p = nav; (p = strstr(p, "href=\"#")) != NULL && p < alpha; p += 7, links++) {
        char id[80], want[100];
        assert_int_equal(sscanf(p + 7, "%79[^\"]", id), 1);
        snprintf(want, sizeof want, " id=\"%s\">", id);
        if (!strstr(alpha, want)) fail_msg("the contents link to #%s, which no heading has", id);
    }
    assert_int_equal(links, 3); /* Alpha, Beta & more, Beta one */
    free(html);
}

/* handsim html writes FILE.html beside FILE.md, replaces its own page, refuses any other file */
static void test_html_command_replaces_only_its_own(void **state)
{
    (void)state;
    char md[400], html[400], errf[400];
    snprintf(md, sizeof md, "%s/R.md", tmp);
    snprintf(html, sizeof html, "%s/R.html", tmp);
    snprintf(errf, sizeof errf, "%s/err.txt", tmp);
    write_text(md, MD);
    const char *args[] = {"html", md, NULL};
    assert_int_equal(handsim_run(args, errf, 30), 0);
    char *page = read_text(html);
    assert_non_null(page);
    assert_non_null(strstr(page, "<h2 id=\"alpha\">"));
    free(page);
    assert_int_equal(handsim_run(args, errf, 30), 0); /* its own page: replaced */
    write_text(html, "a page of the user's\n");
    assert_int_equal(handsim_run(args, errf, 30), 2);
    page = read_text(html);
    assert_string_equal(page, "a page of the user's\n");
    free(page);
    char *msg = read_text(errf);
    assert_non_null(strstr(msg, "is not a page handsim wrote; refusing to replace it"));
    free(msg);
}

/* the first track's array `key` ("t", or a figure's values): its entry count and last number */
static int json_array(const char *page, const char *key, double *last)
{
    const char *p = strstr(page, key);
    if (!p) return -1;
    p = strchr(p, '[');
    const char *e = p ? strchr(p, ']') : NULL;
    if (!e) return -1;
    int n = 0;
    for (const char *q = p + 1; q < e; q++) {
        char *stop;
        double v = strtod(q, &stop);
        if (stop == q) continue;
        *last = v, n++;
        q = stop - 1;
    }
    return n;
}

static double reported(const char *dir, const char *case_name, const char *quantity)
{
    char path[500], line[300];
    snprintf(path, sizeof path, "%s/results.tsv", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    double v = NAN;
    while (fgets(line, sizeof line, f)) {
        char e[64], c[64], q[64];
        double x;
        if (sscanf(line, "%63[^\t]\t%63[^\t]\t%63[^\t]\t%lf", e, c, q, &x) == 4 && !strcmp(c, case_name) &&
            !strcmp(q, quantity))
            v = x;
    }
    fclose(f);
    return v;
}

static void test_view_page_frames(void **state)
{
    (void)state;
    /* a data folder with the shipped scenes and muscles and a template of this test's own */
    char data[400], cmd[1400], tpl[500];
    snprintf(data, sizeof data, "%s/data", tmp);
    snprintf(cmd, sizeof cmd, "mkdir -p '%s/viewer/dist' && ln -s \"$PWD/scenes\" \"$PWD/muscles\" '%s/'", data, data);
    assert_int_equal(system(cmd), 0);
    snprintf(tpl, sizeof tpl, "%s/viewer/dist/view-template.html", data);
    write_text(tpl, "<html><script type=\"application/json\" id=\"handsim-data\">@HANDSIM_DATA@</script></html>\n");
    setenv("HANDSIM_DATA", data, 1);
    static const struct {
        const char *fps;
        int frames;
    } runs[] = {{"30", 61}, {"10", 21}};
    for (int k = 0; k < 2; k++) {
        char out[400], errf[400], page_path[500];
        snprintf(out, sizeof out, "%s/v%d", tmp, k);
        snprintf(errf, sizeof errf, "%s/v%d.err", tmp, k);
        const char *args[] = {
            "run", "scenes/palmar_dynamic.cfg", "--case", "1", "--viewer", "--fps", runs[k].fps, "-o", out, "-q", NULL};
        int rc = handsim_run(args, errf, 120);
        if (rc != 0) {
            char *m = read_text(errf);
            fail_msg("handsim run --viewer: exit %d: %s", rc, m ? m : "");
        }
        snprintf(page_path, sizeof page_path, "%s/view.html", out);
        char *page = read_text(page_path);
        assert_non_null(page);
        const char *json = strstr(page, "id=\"handsim-data\">");
        assert_non_null(json);
        json += strlen("id=\"handsim-data\">");
        /* the data ends where its element does: nothing in it closes the element early */
        const char *end = strstr(json, "</script>");
        assert_non_null(end);
        assert_string_equal(end, "</script></html>\n");
        assert_memory_equal(json, "{\"format\":\"handsim-view 1\"", 26);
        double t_last = 0, grip_last = 0;
        assert_int_equal(json_array(json, "\"t\":", &t_last), runs[k].frames);
        assert_true(fabs(t_last - 2.0) < 1e-9);
        assert_int_equal(json_array(json, "{\"label\":\"grip\",\"unit\":\"N\",\"values\":", &grip_last),
                         runs[k].frames);
        double grip = reported(out, "1", "grip");
        /* the caption prints the grip to 0.01 N; the run reports it at the end of its hold */
        if (!(fabs(grip_last - grip) <= 0.005 + 1e-9))
            fail_msg("the plotted grip ends at %g N, the run reports %g N", grip_last, grip);
        free(page);
    }
    /* the finger's caption prints its angles with the degree sign on the number ("MCP 20.8°"): plotted
     * as figures in degrees, the last at the run's reported final posture (to the caption's 0.1 deg) */
    char out[400], errf[400], page_path[500];
    snprintf(out, sizeof out, "%s/finger", tmp);
    snprintf(errf, sizeof errf, "%s/finger.err", tmp);
    const char *args[] = {"run", "scenes/finger.cfg", "--case", "4", "--viewer", "-o", out, "-q", NULL};
    assert_int_equal(handsim_run(args, errf, 300), 0);
    snprintf(page_path, sizeof page_path, "%s/view.html", out);
    char *page = read_text(page_path);
    assert_non_null(page);
    static const char *const dof[] = {"MCP", "PIP", "DIP"};
    for (int d = 0; d < 3; d++) {
        char key[80];
        snprintf(key, sizeof key, "{\"label\":\"%s\",\"unit\":\"\xC2\xB0\",\"values\":", dof[d]);
        double last = 0;
        if (json_array(page, key, &last) < 2) fail_msg("no %s figure in degrees in the finger's view", dof[d]);
        double want = reported(out, "4", dof[d]);
        if (!(fabs(last - want) <= 0.05 + 1e-9))
            fail_msg("%s ends at %g deg in the view, %g in results.tsv", dof[d], last, want);
    }
    assert_null(strstr(page, "\"label\":\"(target\"")); /* "(target 20°/25°/15°)" is no figure */
    free(page);
    /* the pinch meter (tip_pinch, pressed between the pads and squeezed out along its slide): a cylinder,
     * its two faces as the model has them (scenes/tip_pinch.cfg: discs of 1.0 cm radius, 1.0 cm apart),
     * in every frame's primitives, its pose changing as it slides, and the frames' legend line about it */
    snprintf(out, sizeof out, "%s/tip", tmp);
    snprintf(errf, sizeof errf, "%s/tip.err", tmp);
    const char *tip[] = {"run", "scenes/tip_pinch.cfg", "--case", "fused_AdP_0", "--viewer", "-o", out, "-q", NULL};
    assert_int_equal(handsim_run(tip, errf, 300), 0);
    snprintf(page_path, sizeof page_path, "%s/view.html", out);
    page = read_text(page_path);
    assert_non_null(page);
    int poses = 0;
    for (const char *p = page; (p = strstr(p, "[3,0,\"#")) != NULL; p++, poses++) {
        double a[3], b[3], r;
        assert_int_equal(
            sscanf(strstr(p, "\",") + 2, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &a[0], &a[1], &a[2], &b[0], &b[1], &b[2], &r),
            7);
        const double len = sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                                (b[2] - a[2]) * (b[2] - a[2]));
        if (!(fabs(len - 1.0) < 0.003 && fabs(r - 1.0) < 1e-9))
            fail_msg("a meter %g cm thick, of radius %g cm", len, r);
    }
    if (poses < 2) fail_msg("the meter is drawn in %d poses: it slides", poses);
    assert_non_null(strstr(page, "\"note\":\"pinch meter: its two faces, discs 2.0 cm across, 1.0 cm apart\""));
    free(page);
    unsetenv("HANDSIM_DATA");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_markdown_page, setup, teardown),
        cmocka_unit_test_setup_teardown(test_html_command_replaces_only_its_own, setup, teardown),
        cmocka_unit_test_setup_teardown(test_view_page_frames, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
