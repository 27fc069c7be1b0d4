/* error.c: filling and formatting struct hs_error.
 *
 * The one place a message is formatted for a person (hs_error_format: every message the command line
 * prints, the library's hs_error_message, the sweep's error lines) is also where the bytes of an input
 * that reached it (a file name, a column label, a cell of a binary file) are made harmless for a
 * terminal: anything that is not valid UTF-8, the C0 controls (escape sequences start with ESC, 0x1b),
 * DEL and the C1 controls (U+0080..U+009F, which some terminals obey as well) are written as \xNN,
 * tab, line feed and carriage return as \t, \n and \r, and the characters a terminal shows as nothing
 * or that reorder the text after them (a byte-order mark, zero-width spaces, bidirectional overrides)
 * as \uXXXX. The record itself keeps the raw bytes
 * (hs_error_file, hs_error_key give them back as they were). */
#include "error.h"
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int hs_fail(struct hs_error *err, enum hs_status status, const char *file, int line, const char *key, const char *fmt,
            ...)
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

/* Characters a terminal shows as nothing, or that reorder what follows (bidirectional overrides): a
 * byte-order mark in a cell, a right-to-left override in a file name. Written as \uXXXX. */
static int invisible(unsigned long cp)
{
    return (cp >= 0x200b && cp <= 0x200f) || (cp >= 0x2028 && cp <= 0x202e) || (cp >= 0x2060 && cp <= 0x206f) ||
           cp == 0xfeff || (cp >= 0xfff9 && cp <= 0xfffb) || cp == 0x00ad;
}

/* The code point of the valid UTF-8 sequence of n bytes at s (printable_utf8 said 0 for it). */
static unsigned long code_point(const unsigned char *s, size_t *n)
{
    unsigned char c = s[0];
    *n = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 1;
    unsigned long cp = c & (0x7f >> *n);
    for (size_t i = 1; i < *n; i++) {
        if ((s[i] & 0xc0) != 0x80) {
            *n = 1;
            return 0;
        }
        cp = cp << 6 | (s[i] & 0x3f);
    }
    return *n > 1 ? cp : 0;
}

/* The length of the valid UTF-8 sequence at s that is no control character (1 for printable ASCII),
 * or 0 when the byte at s must be escaped. */
static size_t printable_utf8(const unsigned char *s)
{
    unsigned char c = s[0];
    if (c >= 0x20 && c < 0x7f) return 1;
    size_t n = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
    if (!n) return 0;
    unsigned long cp = c & (0x7f >> n);
    for (size_t i = 1; i < n; i++) {
        if ((s[i] & 0xc0) != 0x80) return 0;
        cp = cp << 6 | (s[i] & 0x3f);
    }
    static const unsigned long least[5] = {0, 0, 0x80, 0x800, 0x10000}; /* no overlong forms */
    if (cp < least[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff) || (cp >= 0x80 && cp <= 0x9f)) return 0;
    return invisible(cp) ? 0 : n;
}

/* Append s, escaped, to buf[*len .. size); stops (NUL-terminated) when full. */
static void put_escaped(char *buf, unsigned long size, size_t *len, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    while (*p && *len + 1 < size) {
        size_t n = printable_utf8(p);
        char esc[8];
        const char *out = (const char *)p;
        size_t k = n;
        if (!n) {
            if (*p == '\t') out = "\\t";
            else if (*p == '\n') out = "\\n";
            else if (*p == '\r') out = "\\r";
            else {
                size_t m;
                unsigned long cp = code_point(p, &m);
                if (m > 1 && invisible(cp)) snprintf(esc, sizeof esc, "\\u%04lx", cp), n = m;
                else snprintf(esc, sizeof esc, "\\x%02x", *p);
                out = esc;
            }
            k = strlen(out);
            if (!n) n = 1;
        }
        if (*len + k + 1 > size) break;
        memcpy(buf + *len, out, k);
        *len += k;
        p += n;
    }
    buf[*len < size ? *len : size - 1] = '\0';
}

void hs_error_format(const struct hs_error *err, char *buf, unsigned long size)
{
    if (!size) return;
    size_t len = 0;
    buf[0] = '\0';
    char num[24];
    if (err->file[0]) {
        put_escaped(buf, size, &len, err->file);
        put_escaped(buf, size, &len, ":");
        if (err->line > 0) snprintf(num, sizeof num, "%d:", err->line), put_escaped(buf, size, &len, num);
        put_escaped(buf, size, &len, " ");
    }
    if (err->key[0]) put_escaped(buf, size, &len, err->key), put_escaped(buf, size, &len, ": ");
    put_escaped(buf, size, &len, err->msg);
}
