/* view_markdown.c: Markdown reports as HTML pages (view_markdown.h), with libcmark-gfm, GitHub's
 * CommonMark library and its table extension: parse, replace each chart picture by its SVG twin
 * (an inline HTML node), render, then give the headings ids (in document order: the renderer writes
 * "<hN>" for each heading node, nothing else does) and put a table of contents of the level-2 and
 * level-3 headings before the content. Raw HTML is rendered as it is (CMARK_OPT_UNSAFE): the Markdown
 * is handsim's own report, and the SVG nodes are raw HTML. */
#include "view_markdown.h"
#include "cliopt.h"
#include "fsutil.h" /* fs_read_whole_file, fs_put_html_escaped */
#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define MAX_HEADINGS 256
#define MAX_CHARTS 512

struct heading {
    int level;
    char text[160], id[64];
};

/* x.svg beside x.png (relative to base), as inline markup: from "<svg" on (no XML prolog), or NULL */
static char *svg_twin(const char *base, const char *url)
{
    size_t L = strlen(url);
    if (L < 5 || strcmp(url + L - 4, ".png") != 0 || strstr(url, "://") || url[0] == '/') return NULL;
    char path[4400];
    snprintf(path, sizeof path, "%s/%.*s.svg", base, (int)(L - 4), url);
    char *svg = fs_read_whole_file(path, NULL);
    char *at = svg ? strstr(svg, "<svg") : NULL;
    if (!at || !strstr(at, "</svg>")) {
        free(svg);
        return NULL;
    }
    size_t n = strlen(at);
    char *out = malloc(n + 64);
    if (out) snprintf(out, n + 64, "<span class=\"chart\">%s</span>", at);
    free(svg);
    return out;
}

/* the heading's text: its text and code children, concatenated */
static void heading_text(cmark_node *h, char *out, size_t n)
{
    size_t k = 0;
    out[0] = '\0';
    cmark_iter *it = cmark_iter_new(h);
    cmark_event_type ev;
    while ((ev = cmark_iter_next(it)) != CMARK_EVENT_DONE) {
        cmark_node *c = cmark_iter_get_node(it);
        int ty = cmark_node_get_type(c);
        if (ev != CMARK_EVENT_ENTER || (ty != CMARK_NODE_TEXT && ty != CMARK_NODE_CODE)) continue;
        const char *s = cmark_node_get_literal(c);
        if (s && k < n) k += (size_t)snprintf(out + k, n - k, "%s", s);
    }
    cmark_iter_free(it);
}

/* an id from the text: lower-case letters, digits, '_' and '-', unique among those before it */
static void make_id(struct heading *h, const struct heading *before, int nbefore)
{
    size_t k = 0;
    for (const char *s = h->text; *s && k + 8 < sizeof h->id; s++) {
        unsigned char c = (unsigned char)*s;
        if (isalnum(c) || c == '_' || c == '-') h->id[k++] = (char)tolower(c);
        else if (k > 0 && h->id[k - 1] != '-') h->id[k++] = '-';
    }
    while (k > 0 && h->id[k - 1] == '-') k--;
    h->id[k] = '\0';
    if (k == 0) snprintf(h->id, sizeof h->id, "section");
    int same = 0;
    for (int i = 0; i < nbefore; i++) same += strncmp(before[i].id, h->id, strlen(h->id)) == 0;
    if (same) snprintf(h->id + strlen(h->id), sizeof h->id - strlen(h->id), "-%d", same + 1);
}

/* the headings into hs[], and the chart pictures replaced by their SVG; the count of headings */
static int walk(cmark_node *doc, const char *base, struct heading *hs)
{
    cmark_node *charts[MAX_CHARTS];
    int nh = 0, nc = 0;
    cmark_iter *it = cmark_iter_new(doc);
    cmark_event_type ev;
    while ((ev = cmark_iter_next(it)) != CMARK_EVENT_DONE) {
        cmark_node *c = cmark_iter_get_node(it);
        if (ev != CMARK_EVENT_ENTER) continue;
        int ty = cmark_node_get_type(c);
        if (ty == CMARK_NODE_HEADING && nh < MAX_HEADINGS) {
            hs[nh].level = cmark_node_get_heading_level(c);
            heading_text(c, hs[nh].text, sizeof hs[nh].text);
            make_id(&hs[nh], hs, nh);
            nh++;
        } else if (ty == CMARK_NODE_IMAGE && nc < MAX_CHARTS) charts[nc++] = c;
    }
    cmark_iter_free(it);
    for (int i = 0; i < nc; i++) {
        const char *url = cmark_node_get_url(charts[i]);
        char *svg = url ? svg_twin(base, url) : NULL;
        if (!svg) continue;
        cmark_node *html = cmark_node_new(CMARK_NODE_HTML_INLINE);
        cmark_node_set_literal(html, svg);
        free(svg);
        cmark_node_replace(charts[i], html);
        cmark_node_free(charts[i]);
    }
    return nh;
}

static const char STYLE[] =
    "body{font:15px/1.5 \"DejaVu Sans\",sans-serif;max-width:1100px;margin:0 auto;padding:0 16px 40px;color:#222}"
    "table{border-collapse:collapse;margin:8px 0;font-size:13px;display:block;overflow-x:auto}th,td{border:1px solid "
    "#ccc;padding:2px 6px}"
    "th{background:#f0f2f6}td{text-align:right}td:first-child{text-align:left}"
    "img,.chart svg{max-width:100%;height:auto;display:block;margin:8px 0}"
    "nav{background:#f6f7f9;border:1px solid #ddd;padding:4px 16px;margin:12px 0}nav ul{margin:4px 0}"
    "code{background:#f3f3f3;padding:0 3px}h2{border-bottom:1px solid #ddd;margin-top:32px}";

/* the level-2 headings, each with its level-3 ones in a list inside its item */
static void put_toc(FILE *f, const struct heading *hs, int nh)
{
    int depth = 0, open = 0;
    fputs("\n<nav><strong>Contents</strong>\n<ul>\n", f);
    for (int i = 1; i < nh; i++) {
        if (hs[i].level != 2 && hs[i].level != 3) continue;
        if (hs[i].level == 3 && depth == 0 && open) {
            fputs("<ul>\n", f);
            depth = 1;
        } else if (hs[i].level == 2 && depth == 1) {
            fputs("</ul></li>\n", f);
            depth = 0;
            open = 0;
        } else if (open && depth == 0) fputs("</li>\n", f);
        fprintf(f, "<li><a href=\"#%s\">", hs[i].id);
        fs_put_html_escaped(f, hs[i].text);
        fputs(depth ? "</a></li>\n" : "</a>", f);
        open = depth == 0;
    }
    fputs(depth ? "</ul></li>\n" : open ? "</li>\n" : "", f);
    fputs("</ul></nav>\n", f);
}

/* the next "<hN>" (N 1 to 6) from s on, or NULL */
static const char *next_heading(const char *s)
{
    for (const char *p; (p = strstr(s, "<h")) != NULL; s = p + 2)
        if (p[2] >= '1' && p[2] <= '6' && p[3] == '>') return p;
    return NULL;
}

/* the page: head, the rendered body with ids on its headings, the table of contents after the first */
static void put_page(FILE *f, const char *body, const struct heading *hs, int nh)
{
    const char *title = "handsim report";
    for (int i = 0; i < nh; i++)
        if (hs[i].level == 1) {
            title = hs[i].text;
            break;
        }
    fputs(VIEW_HTML_MARK
          " written from Markdown by handsim (src/app/view_markdown.c) -->\n<html lang=\"en\">\n<head>\n"
          "<meta charset=\"utf-8\">\n<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
          "style-src 'unsafe-inline'; img-src 'self' data:\">\n<title>",
          f);
    fs_put_html_escaped(f, title);
    fprintf(f, "</title>\n<style>%s</style>\n</head>\n<body>\n", STYLE);
    int toc = 0;
    for (int i = 0; i < nh; i++) toc += hs[i].level == 2 || hs[i].level == 3;
    const char *b = body, *p;
    int h = 0;
    while ((p = next_heading(b)) != NULL) {
        fwrite(b, 1, (size_t)(p - b), f);
        fprintf(f, "<h%c id=\"%s\">", p[2], h < nh ? hs[h].id : "section");
        b = p + 4;
        if (++h == 1 && toc) {
            const char *e = strstr(b, "</h");
            e = e ? strchr(e, '>') : NULL;
            if (e) {
                fwrite(b, 1, (size_t)(e + 1 - b), f);
                b = e + 1;
                put_toc(f, hs, nh);
            }
        }
    }
    fputs(b, f);
    fputs("</body>\n</html>\n", f);
}

int view_markdown_page(const char *md, size_t len, const char *base_dir, char **html, size_t *html_len,
                       struct hs_error *err)
{
    cmark_gfm_core_extensions_ensure_registered();
    const int opts = CMARK_OPT_UNSAFE;
    cmark_parser *ps = cmark_parser_new(opts);
    cmark_syntax_extension *table = cmark_find_syntax_extension("table");
    if (!ps || !table || !cmark_parser_attach_syntax_extension(ps, table)) {
        if (ps) cmark_parser_free(ps);
        return hs_fail(err, HS_EINTERNAL, "", 0, "html", "libcmark-gfm has no table extension");
    }
    cmark_parser_feed(ps, md, len);
    cmark_node *doc = cmark_parser_finish(ps);
    struct heading *hs = calloc(MAX_HEADINGS, sizeof *hs); /* the call's own: no static (test_globals) */
    int nh = hs ? walk(doc, base_dir, hs) : 0;
    char *body = hs ? cmark_render_html(doc, opts, cmark_parser_get_syntax_extensions(ps)) : NULL;
    cmark_node_free(doc);
    cmark_parser_free(ps);
    if (!body) {
        free(hs);
        return hs_fail(err, HS_EINTERNAL, "", 0, "html", "out of memory");
    }
    FILE *f = open_memstream(html, html_len);
    if (!f) {
        free(body);
        free(hs);
        return hs_fail(err, HS_EINTERNAL, "", 0, "html", "out of memory");
    }
    put_page(f, body, hs, nh);
    free(body);
    free(hs);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        free(*html);
        *html = NULL;
        return hs_fail(err, HS_EINTERNAL, "", 0, "html", "out of memory");
    }
    return HS_OK;
}

int view_markdown_write(const char *md, size_t len, const char *base_dir, const char *html_path, struct hs_error *err)
{
    char *html = NULL;
    size_t n = 0;
    int r = view_markdown_page(md, len, base_dir, &html, &n, err);
    if (r) return r;
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp", html_path);
    FILE *f = fopen(tmp, "wb");
    int ok = f && fwrite(html, 1, n, f) == n;
    if (f) ok = fclose(f) == 0 && ok;
    free(html);
    if (!ok || rename(tmp, html_path) != 0) {
        int e = errno;
        remove(tmp);
        return hs_fail(err, HS_EINTERNAL, html_path, 0, "", "cannot write: %s", strerror(e));
    }
    return HS_OK;
}

static void usage_html(FILE *f)
{
    fprintf(f, "usage: handsim html FILE.md [-o FILE.html]\n"
               "  A Markdown report (REPORT.md, PLAN.md, a table.md) as one HTML page: the same content, a table of\n"
               "  contents, each chart picture x.png whose x.svg lies beside it inline as SVG, other pictures linked.\n"
               "  The page loads nothing from the network.\n"
               "  -o FILE.html       the page (default FILE.md's name with .html); an existing file is replaced only\n"
               "                     when handsim wrote it\n"
               "exit status: 0 done, 2 bad input, 4 internal\n");
}

/* a file that exists and does not start with VIEW_HTML_MARK was not written here: not replaced */
static int check_html_target(const char *path, struct hs_error *err)
{
    struct stat st;
    if (lstat(path, &st) != 0) return HS_OK;
    char head[sizeof VIEW_HTML_MARK] = "";
    FILE *f = S_ISREG(st.st_mode) ? fopen(path, "rb") : NULL;
    size_t got = f ? fread(head, 1, sizeof head - 1, f) : 0;
    if (f) fclose(f);
    if (got != sizeof head - 1 || memcmp(head, VIEW_HTML_MARK, sizeof head - 1) != 0)
        return hs_fail(err, HS_EINPUT, path, 0, "-o", "exists and is not a page handsim wrote; refusing to replace it");
    return HS_OK;
}

int view_html_main(int argc, char **argv, struct hs_error *err)
{
    static const struct option lo[] = {{"help", no_argument, 0, 'h'}, {"out", required_argument, 0, 'o'}, {0, 0, 0, 0}};
    struct cli c;
    if (cli_begin(&c, "html", argc, argv, "ho:", lo, err)) return err->status;
    const char *out = NULL;
    int v, r = HS_OK;
    while (!r && (v = cli_next(&c, err)) != CLI_DONE) {
        if (v == CLI_ERROR) r = HS_EINPUT;
        else if (v == 'h') {
            cli_end(&c);
            usage_html(stdout);
            return HS_OK;
        } else if (v == 'o') out = c.arg;
    }
    char **ops;
    int n = r ? 0 : cli_operands(&c, &ops);
    char md_path[4096] = "", html_path[4200] = "";
    if (!r && n != 1) r = hs_fail(err, HS_EINPUT, "", 0, "html", "needs one FILE.md (handsim html --help)");
    if (!r) snprintf(md_path, sizeof md_path, "%s", ops[0]);
    if (!r && out) snprintf(html_path, sizeof html_path, "%s", out);
    cli_end(&c);
    if (r) return r;
    size_t L = strlen(md_path);
    if (!out)
        snprintf(html_path, sizeof html_path, "%.*s.html",
                 (int)(L > 3 && strcmp(md_path + L - 3, ".md") == 0 ? L - 3 : L), md_path);
    size_t len = 0;
    char *md = fs_read_whole_file(md_path, &len);
    if (!md) return hs_fail(err, HS_EINPUT, md_path, 0, "html", "cannot be read: %s", strerror(errno));
    char base[4096];
    snprintf(base, sizeof base, "%s", md_path);
    char *slash = strrchr(base, '/');
    if (slash) *slash = '\0';
    else snprintf(base, sizeof base, ".");
    r = check_html_target(html_path, err);
    if (!r) r = view_markdown_write(md, len, base, html_path, err);
    free(md);
    return r;
}
