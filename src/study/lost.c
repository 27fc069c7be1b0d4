/* lost.c: a case lost to a numerical failure (lost.h; the line: lost_line.h). */
#include "lost.h"
#include "lost_line.h"
#include "output.h"
#include <stdio.h>
#include <string.h>

int case_lost_noted(const struct run_ctx *rc, const char *case_name, int r, char *note, size_t note_size,
                    struct hs_error *err)
{
    if (r != HS_ENUMERIC || !err || strcmp(err->key, "wall_limit_s") == 0) return r;
    char buf[1400];
    hs_error_format(err, buf, sizeof buf);
    /* one line: the sweep reads it back (a message never holds a line break, but make sure) */
    for (char *c = buf; *c; c++)
        if (*c == '\n' || *c == '\r') *c = ' ';
    const char *cn = case_name ? case_name : "";
    fprintf(stderr, LOST_HEAD "%s" LOST_MID "%s\n", cn, buf);
    if (note && note_size > 0) {
        size_t len = strlen(note);
        if (len + 1 < note_size) snprintf(note + len, note_size - len, " Lost (no figures): case %s: %s.", cn, buf);
        out_set_table_text(rc->out, rc->com->title, note);
    }
    if (rc->lost) *rc->lost = *err;
    memset(err, 0, sizeof *err);
    return HS_OK;
}

int case_lost(const struct run_ctx *rc, const char *case_name, int r, struct hs_error *err)
{
    return case_lost_noted(rc, case_name, r, NULL, 0, err);
}
