/* error.c: filling and formatting struct hs_error. */
#include "error.h"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int hs_fail(struct hs_error *err, enum hs_status status, const char *file, int line,
            const char *key, const char *fmt, ...)
{
    if (err) {
        err->status = status;
        snprintf(err->file, sizeof err->file, "%s", file ? file : "");
        err->line = line;
        snprintf(err->key, sizeof err->key, "%s", key ? key : "");
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return status;
}

void hs_error_format(const struct hs_error *err, char *buf, unsigned long size)
{
    char where[700] = "";
    size_t n = 0;
    if (err->file[0]) n += (size_t)snprintf(where + n, sizeof where - n, "%s:", err->file);
    if (err->file[0] && err->line > 0) n += (size_t)snprintf(where + n, sizeof where - n, "%d:", err->line);
    if (n) n += (size_t)snprintf(where + n, sizeof where - n, " ");
    if (err->key[0]) snprintf(where + n, sizeof where - n, "%s: ", err->key);
    snprintf(buf, size, "%s%s", where, err->msg);
}
