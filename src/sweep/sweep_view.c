/* sweep_view.c: DIR/view.html of a sweep whose file says viewer = true (sweep.h): its variants, each with
 * its parameter values, in a list; choosing one shows that variant's own view.html (handsim run --viewer,
 * runs/NNNN/out/view.html: the run in 3D) in a frame below. The page is plain HTML with a few lines of
 * script and no library: each variant's page carries the player. Like every file of the sweep's folder it
 * is written through the sweep's stamp (own_write), and it loads only files beside it. */
#include "sweep.h"
#include "owned.h"
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char HEAD[] =
    "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; "
    "style-src 'unsafe-inline'; frame-src file:\">\n"
    "<style>body{font:14px/1.4 \"DejaVu Sans\",sans-serif;margin:0;color:#222}header{padding:8px 12px}"
    "h1{font-size:16px;margin:0 0 6px}select{font:inherit;max-width:100%}"
    "iframe{width:100%;height:calc(100vh - 90px);border:0;border-top:1px solid #ccc}</style>\n<title>";

void sweep_view_page_begin(FILE *f, const char *title)
{
    fputs(HEAD, f);
    fs_put_html_escaped(f, title);
    fputs("</title>\n</head>\n<body>\n<header><h1>", f);
    fs_put_html_escaped(f, title);
    fputs("</h1>\n<label>variant <select id=\"variant\">\n", f);
}

void sweep_view_page_end(FILE *f, const char *note)
{
    fputs("</select></label> <span>", f);
    fs_put_html_escaped(f, note);
    fputs("</span></header>\n<iframe id=\"run\" title=\"the variant's run in 3D\"></iframe>\n<script>\n"
          "const s = document.getElementById('variant'), frame = document.getElementById('run');\n"
          "function show() { if (s.value) frame.src = s.value; }\n"
          "s.addEventListener('change', show);\nshow();\n</script>\n</body>\n</html>\n",
          f);
}

/* the page's text into f: the variants that have a view, in order */
static int put_page(FILE *f, const struct sweep *sw, const char *dir)
{
    sweep_view_page_begin(f, sw->name);
    int shown = 0;
    for (int v = 0; v < sw->nvariants; v++) {
        char rel[64], path[PATH_MAX + 80];
        snprintf(rel, sizeof rel, "runs/%04d/out/view.html", v % 1000000);
        snprintf(path, sizeof path, "%.*s/%s", PATH_MAX - 1, dir, rel);
        if (access(path, R_OK) != 0) continue; /* failed or not run: no view */
        fprintf(f, "<option value=\"%s\">%04d", rel, v);
        for (int p = 0; p < sw->nparams; p++) {
            char val[80];
            sweep_value_text(sweep_value_of(sw, v, p), val, sizeof val);
            fputs(p ? ", " : ": ", f);
            fs_put_html_escaped(f, sw->param[p].name);
            fputs(" = ", f);
            fs_put_html_escaped(f, val);
        }
        fputs("</option>\n", f);
        shown++;
    }
    char note[160];
    snprintf(note, sizeof note, "%d of %d variants have a view (the others failed or have not run: summary.md)", shown,
             sw->nvariants);
    sweep_view_page_end(f, note);
    return shown;
}

int sweep_view_write(const struct sweep *sw, const char *dir, struct hs_error *err)
{
    char path[PATH_MAX + 16];
    snprintf(path, sizeof path, "%.*s/view.html", PATH_MAX - 1, dir);
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f) return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    put_page(f, sw, dir);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        free(text);
        return hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
    }
    int rc = own_write(sw->own, path, text, len) ? hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write") : HS_OK;
    free(text);
    return rc;
}
