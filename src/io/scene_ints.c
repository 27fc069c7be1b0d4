/* scene_ints.c: the L suffix for whole numbers outside the int range (scene_ints.h). A small
 * scanner of libconfig's lexical rules: comments (#, //, block), strings with escapes, names
 * ([A-Za-z*][-A-Za-z0-9_*]*), numbers; it tracks the last "name =" or "name :" (within its group)
 * for the error's key. Everything but the suffix is copied byte for byte. */
#include "scene_ints.h"
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int name_char(int c) { return isalnum(c) || c == '_' || c == '-' || c == '*'; }

/* The output as it grows: o[0..len) of cap bytes, and the input's line. */
struct grow {
    char *o;
    size_t len, cap;
    int line;
};

/* c appended: 0, or -1 out of memory (the buffer freed). */
static int put_char(struct grow *g, char c)
{
    if (g->len + 2 > g->cap) {
        char *b = realloc(g->o, g->cap *= 2);
        if (!b) {
            free(g->o);
            return -1;
        }
        g->o = b;
    }
    g->o[g->len++] = c;
    return 0;
}

/* A block comment or a string (from its opening) copied through its end, counting lines: the input after it,
 * or NULL out of memory. */
static const char *copy_comment(struct grow *g, const char *p)
{
    for (int k = 0; k < 2; k++)
        if (put_char(g, *p++)) return NULL;
    while (*p && !(p[0] == '*' && p[1] == '/')) {
        if (*p == '\n') g->line++;
        if (put_char(g, *p++)) return NULL;
    }
    for (int k = 0; k < 2 && *p; k++)
        if (put_char(g, *p++)) return NULL;
    return p;
}

static const char *copy_string(struct grow *g, const char *p)
{
    if (put_char(g, *p++)) return NULL;
    while (*p && *p != '"') {
        if (*p == '\\' && p[1] && put_char(g, *p++)) return NULL;
        if (*p == '\n') g->line++;
        if (put_char(g, *p++)) return NULL;
    }
    if (*p && put_char(g, *p++)) return NULL;
    return p;
}

#define PUT(c)                            \
    do {                                  \
        if (put_char(&g, (c))) return -2; \
    } while (0)

int scene_widen_ints(const char *text, char **out, struct scene_int_error *e)
{
    size_t n = strlen(text);
    struct grow g = {NULL, 0, n + n / 8 + 16, 1};
    if (!(g.o = malloc(g.cap))) return -2;
    char last[128] = "", key[128] = "", stack[16][128];
    int depth = 0;
    const char *p = text;
    while (*p) {
        if (*p == '\n') {
            g.line++;
            PUT(*p++);
            continue;
        }
        if (*p == '#' || (p[0] == '/' && p[1] == '/')) {
            while (*p && *p != '\n') PUT(*p++);
            continue;
        }
        if ((p[0] == '/' && p[1] == '*') || *p == '"') {
            if (!(p = *p == '"' ? copy_string(&g, p) : copy_comment(&g, p))) return -2;
            continue;
        }
        if (isalpha((unsigned char)*p) || *p == '*' || *p == '@') {
            size_t k = 0;
            PUT(*p);
            last[k++] = *p++;
            while (name_char((unsigned char)*p)) {
                if (k + 1 < sizeof last) last[k++] = *p;
                PUT(*p++);
            }
            last[k] = '\0';
            continue;
        }
        if (*p == '=' || *p == ':') {
            const int top = depth < 16 ? depth : 16; /* groups nested deeper: named by the 16th */
            if (top > 0 && stack[top - 1][0]) snprintf(key, sizeof key, "%.60s.%.60s", stack[top - 1], last);
            else snprintf(key, sizeof key, "%s", last);
            PUT(*p++);
            continue;
        }
        if (*p == '{') {
            if (depth < 16) snprintf(stack[depth], sizeof stack[0], "%s", last);
            depth++;
            PUT(*p++);
            continue;
        }
        if (*p == '}') {
            if (depth > 0) depth--;
            PUT(*p++);
            continue;
        }
        const int sign = (*p == '-' || *p == '+') && isdigit((unsigned char)p[1]);
        if (!isdigit((unsigned char)*p) && !sign) {
            PUT(*p++);
            continue;
        }
        /* a number: sign, then letters, digits, '.', and a sign right after a decimal exponent's e */
        const char *t = p + sign;
        int hex = t[0] == '0' && (t[1] == 'x' || t[1] == 'X');
        const char *end = t;
        while (isalnum((unsigned char)*end) || *end == '.' ||
               ((*end == '+' || *end == '-') && !hex && (end[-1] == 'e' || end[-1] == 'E')))
            end++;
        size_t tl = (size_t)(end - p);
        char tok[64];
        snprintf(tok, sizeof tok, "%.*s", (int)(tl < sizeof tok ? tl : sizeof tok - 1), p);
        int is_float = !hex && strpbrk(tok, ".eE") != NULL;
        int suffixed = tl > 0 && (end[-1] == 'L');
        int digits_only = 1;
        for (const char *c = t + (hex ? 2 : 0); c < end - (suffixed ? (end - 2 >= t && end[-2] == 'L' ? 2 : 1) : 0);
             c++)
            digits_only &= hex ? isxdigit((unsigned char)*c) != 0 : isdigit((unsigned char)*c) != 0;
        int widen = 0;
        if (!is_float && digits_only && tl < sizeof tok && !(hex && sign)) {
            errno = 0;
            char *stop;
            if (hex) {
                unsigned long long v = strtoull(tok + 2, &stop, 16);
                if (errno == ERANGE) goto too_wide;
                widen = !suffixed && v > (unsigned long long)INT_MAX;
            } else {
                long long v = strtoll(tok, &stop, 10);
                if (errno == ERANGE) goto too_wide;
                widen = !suffixed && (v > INT_MAX || v < INT_MIN);
            }
        } else if (!is_float && digits_only && !(hex && sign)) {
            goto too_wide; /* 64 characters of digits */
        }                  /* a signed hexadecimal number is no libconfig number: copied, libconfig says so */
        for (const char *c = p; c < end; c++) PUT(*c);
        if (widen) PUT('L');
        p = end;
        continue;
    too_wide:
        e->line = g.line;
        snprintf(e->key, sizeof e->key, "%s", key);
        snprintf(e->literal, sizeof e->literal, "%.40s%s", tok, tl > 40 ? "..." : "");
        free(g.o);
        return -1;
    }
#undef PUT
    g.o[g.len] = '\0';
    *out = g.o;
    return 0;
}
