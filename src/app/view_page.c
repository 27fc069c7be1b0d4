/* view_page.c: the page of handsim run --view (view.h): the viewer's template with the run's JSON
 * document in its data element. */
#include "view.h"
#include "fsutil.h" /* fs_read_whole_file */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int view_page_write(const char *tpl_path, const char *json, size_t json_len, const char *path, struct hs_error *err)
{
    static const char marker[] = "@HANDSIM_DATA@";
    size_t tlen = 0;
    char *tpl = fs_read_whole_file(tpl_path, &tlen);
    if (!tpl) return hs_fail(err, HS_EINPUT, tpl_path, 0, "--viewer", "cannot be read (make viewer builds it)");
    char *at = strstr(tpl, marker);
    if (!at) {
        free(tpl);
        return hs_fail(err, HS_EINPUT, tpl_path, 0, "--viewer", "has no %s marker: not a view template (make viewer)",
                       marker);
    }
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        free(tpl);
        return hs_fail(err, HS_EINTERNAL, tmp, 0, "--viewer", "cannot be written");
    }
    size_t head = (size_t)(at - tpl), tail = tlen - head - (sizeof marker - 1);
    int ok = fwrite(tpl, 1, head, f) == head && fwrite(json, 1, json_len, f) == json_len &&
             fwrite(at + sizeof marker - 1, 1, tail, f) == tail;
    ok = fclose(f) == 0 && ok;
    free(tpl);
    if (!ok || rename(tmp, path) != 0) {
        remove(tmp);
        return hs_fail(err, HS_EINTERNAL, path, 0, "--viewer", "cannot be written");
    }
    return HS_OK;
}
