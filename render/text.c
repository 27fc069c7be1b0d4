/* text.c: FreeType text (text.h). Glyphs of printable ASCII are rendered once per pixel size and
 * kept (a frame draws a few hundred glyphs; FreeType's rasteriser per glyph would cost more than the
 * rest of the overlay); other code points (the degree sign ...) are rendered when drawn. Hinting is
 * FreeType's light auto-hinter, so stems stay crisp at caption sizes. */
#include "text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CACHE_SIZES 4
#define ASCII_FIRST 32
#define ASCII_COUNT 95

/* Debian paths of fonts-dejavu-core (the package make deps installs), then fonts that are often
 * present instead. */
static const char *const FONT_PATHS[] = {
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/liberation2/LiberationSans-Regular.ttf",
    NULL,
};

struct glyph {
    int left, top;     /* px: bitmap offset from the pen position (top above the baseline) */
    int w, h, advance; /* px */
    uint8_t *bits;     /* w x h coverage, NULL for a blank */
};

struct size_cache {
    int size_px;      /* 0: empty slot */
    int ascent, line; /* px */
    struct glyph g[ASCII_COUNT];
};

struct text_face {
    FT_Library lib;
    FT_Face face;
    int face_size; /* the size FT_Set_Pixel_Sizes was last called with */
    struct size_cache cache[CACHE_SIZES];
    int next_slot;
};

static int set_size(struct text_face *f, int size_px)
{
    if (f->face_size == size_px) return 0;
    if (FT_Set_Pixel_Sizes(f->face, 0, (FT_UInt)size_px)) return 1;
    f->face_size = size_px;
    return 0;
}

/* Render code point cp at the face's current size into g (bits malloc'd). 0, or 1 (then g is blank). */
static int render_glyph(struct text_face *f, unsigned long cp, struct glyph *g)
{
    memset(g, 0, sizeof *g);
    if (FT_Load_Char(f->face, cp, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT)) return 1;
    FT_GlyphSlot s = f->face->glyph;
    g->left = s->bitmap_left;
    g->top = s->bitmap_top;
    g->advance = (int)((s->advance.x + 32) >> 6);
    g->w = (int)s->bitmap.width;
    g->h = (int)s->bitmap.rows;
    if (g->w > 0 && g->h > 0 && s->bitmap.pixel_mode == FT_PIXEL_MODE_GRAY) {
        g->bits = malloc((size_t)g->w * (size_t)g->h);
        if (!g->bits) {
            g->w = g->h = 0;
            return 1;
        }
        for (int y = 0; y < g->h; y++)
            memcpy(g->bits + (size_t)y * (size_t)g->w, s->bitmap.buffer + (ptrdiff_t)y * s->bitmap.pitch, (size_t)g->w);
    } else {
        g->w = g->h = 0;
    }
    return 0;
}

static void free_cache(struct size_cache *c)
{
    for (int i = 0; i < ASCII_COUNT; i++) free(c->g[i].bits);
    memset(c, 0, sizeof *c);
}

static struct size_cache *cache_for(struct text_face *f, int size_px)
{
    if (size_px < 1) size_px = 1;
    for (int i = 0; i < CACHE_SIZES; i++)
        if (f->cache[i].size_px == size_px) return &f->cache[i];
    struct size_cache *c = &f->cache[f->next_slot];
    f->next_slot = (f->next_slot + 1) % CACHE_SIZES;
    free_cache(c);
    if (set_size(f, size_px)) return NULL;
    c->size_px = size_px;
    c->ascent = (int)((f->face->size->metrics.ascender + 63) >> 6);
    c->line = (int)((f->face->size->metrics.height + 63) >> 6);
    for (int i = 0; i < ASCII_COUNT; i++) render_glyph(f, (unsigned long)(ASCII_FIRST + i), &c->g[i]);
    return c;
}

struct text_face *text_open(char *err, size_t errn)
{
    const char *env = getenv("HANDSIM_FONT");
    const char *path = NULL;
    if (env && env[0]) {
        path = env;
    } else {
        for (int i = 0; FONT_PATHS[i] && !path; i++) {
            FILE *t = fopen(FONT_PATHS[i], "rb");
            if (t) {
                fclose(t);
                path = FONT_PATHS[i];
            }
        }
    }
    if (!path) {
        if (err && errn)
            snprintf(err, errn,
                     "render: no font: install the Debian package fonts-dejavu-core (make deps), or set "
                     "HANDSIM_FONT to a TrueType file");
        return NULL;
    }
    struct text_face *f = calloc(1, sizeof *f);
    if (!f) {
        if (err && errn) snprintf(err, errn, "render: out of memory");
        return NULL;
    }
    if (FT_Init_FreeType(&f->lib)) {
        if (err && errn) snprintf(err, errn, "render: FreeType did not initialise");
        free(f);
        return NULL;
    }
    if (FT_New_Face(f->lib, path, 0, &f->face)) {
        if (err && errn) snprintf(err, errn, "render: cannot read the font %s%s", path, env ? " ($HANDSIM_FONT)" : "");
        FT_Done_FreeType(f->lib);
        free(f);
        return NULL;
    }
    return f;
}

void text_close(struct text_face *f)
{
    if (!f) return;
    for (int i = 0; i < CACHE_SIZES; i++) free_cache(&f->cache[i]);
    FT_Done_Face(f->face);
    FT_Done_FreeType(f->lib);
    free(f);
}

int text_ascent_px(struct text_face *f, int size_px)
{
    struct size_cache *c = cache_for(f, size_px);
    return c ? c->ascent : size_px;
}

int text_line_px(struct text_face *f, int size_px)
{
    struct size_cache *c = cache_for(f, size_px);
    return c ? c->line : size_px + size_px / 4;
}

/* The next code point of UTF-8 text at *i (advanced past it); a malformed byte stands for itself. */
static unsigned long next_cp(const char *s, size_t len, size_t *i)
{
    const unsigned char *u = (const unsigned char *)s;
    unsigned long c = u[*i];
    int extra = c >= 0xF0 ? 3 : c >= 0xE0 ? 2 : c >= 0xC0 ? 1 : 0;
    if (extra && *i + (size_t)extra < len) {
        unsigned long cp = c & (0x3Fu >> extra);
        size_t k;
        for (k = 1; k <= (size_t)extra && *i + k < len && (u[*i + k] & 0xC0) == 0x80; k++)
            cp = (cp << 6) | (u[*i + k] & 0x3F);
        if (k == (size_t)extra + 1) {
            *i += k;
            return cp;
        }
    }
    (*i)++;
    return c;
}

/* Draw (rgba != NULL) or measure one run of text; returns the pen advance in px. */
static int run(struct text_face *f, uint8_t *rgba, int w, int h, int x, int by, int size_px, const char *s, size_t len,
               const uint8_t rgb[3])
{
    struct size_cache *c = cache_for(f, size_px);
    if (!c) return 0;
    int pen = 0;
    for (size_t i = 0; i < len;) {
        unsigned long cp = next_cp(s, len, &i);
        struct glyph tmp, *g;
        int own = 0;
        if (cp >= ASCII_FIRST && cp < ASCII_FIRST + ASCII_COUNT) {
            g = &c->g[cp - ASCII_FIRST];
        } else {
            if (set_size(f, size_px) || render_glyph(f, cp, &tmp)) continue;
            g = &tmp;
            own = 1;
        }
        if (rgba && g->bits) {
            for (int gy = 0; gy < g->h; gy++) {
                int y = by - g->top + gy;
                if (y < 0 || y >= h) continue;
                for (int gx = 0; gx < g->w; gx++) {
                    int xx = x + pen + g->left + gx;
                    unsigned a = g->bits[(size_t)gy * (size_t)g->w + (size_t)gx];
                    if (xx < 0 || xx >= w || a == 0) continue;
                    uint8_t *p = rgba + 4 * ((size_t)y * (size_t)w + (size_t)xx);
                    for (int k = 0; k < 3; k++) p[k] = (uint8_t)((rgb[k] * a + p[k] * (255 - a) + 127) / 255);
                }
            }
        }
        pen += g->advance;
        if (own) free(tmp.bits);
    }
    return pen;
}

int text_width_px(struct text_face *f, const char *s, size_t len, int size_px)
{
    return run(f, NULL, 0, 0, 0, 0, size_px, s, len, NULL);
}

void text_draw(struct text_face *f, uint8_t *rgba, int w, int h, int x, int baseline_y, int size_px, const char *s,
               size_t len, const uint8_t rgb[3])
{
    run(f, rgba, w, h, x, baseline_y, size_px, s, len, rgb);
}

static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* May a line break at the space(s) between the word ending at s[a - 1] and the one starting at s[b]? */
static int may_break(const char *s, size_t a, size_t b, size_t len)
{
    if (a == 0 || b >= len) return 1;
    char prev = s[a - 1], next = s[b];
    if (prev == '=' || next == '=' || prev == '/' || next == '/') return 0; /* "t = 1.2 s", "40 / 45" */
    if (((prev >= 'A' && prev <= 'Z') || (prev >= 'a' && prev <= 'z')) && (is_digit(next) || next == '-'))
        return 0; /* a label and its value: "MCP 40.1", "grip 4.56 N", "case 3" */
    /* a number and its unit: "15.16 N", "12 %", "40 deg", "3.0 °" (UTF-8 lead byte 0xC2) */
    if (is_digit(prev) &&
        ((next >= 'A' && next <= 'Z') || (next >= 'a' && next <= 'z') || next == '%' || (unsigned char)next == 0xC2))
        return 0;
    return 1;
}

int text_layout(struct text_face *f, const char *text, int size_px, int max_width_px, struct text_line *lines,
                int max_lines)
{
    size_t len = strlen(text);
    int n = 0;
    size_t i = 0;
    while (i < len && n < max_lines) {
        /* one line: grow by unbreakable pieces while it fits */
        while (i < len && text[i] == ' ') i++;
        if (i < len && text[i] == '\n') {
            i++;
            continue;
        }
        size_t start = i, end = i; /* [start, end): the line so far */
        size_t j = i;
        int first = 1;
        for (;;) {
            /* the next piece: words joined by spaces where no break is allowed */
            size_t p = j;
            for (;;) {
                while (p < len && text[p] != ' ' && text[p] != '\n') p++;
                size_t q = p;
                while (q < len && text[q] == ' ') q++;
                if (q < len && text[q] != '\n' && !may_break(text, p, q, len)) {
                    p = q;
                    continue;
                }
                break;
            }
            int wpx = text_width_px(f, text + start, p - start, size_px);
            if (wpx > max_width_px) {
                if (first) return -1; /* one piece alone is too wide */
                break;
            }
            end = p;
            first = 0;
            j = p;
            while (j < len && text[j] == ' ') j++;
            if (j >= len || text[j] == '\n') break;
        }
        lines[n].start = start;
        lines[n].len = end - start;
        lines[n].width_px = text_width_px(f, text + start, end - start, size_px);
        n++;
        i = end;
        while (i < len && text[i] == ' ') i++;
        if (i < len && text[i] == '\n') i++;
    }
    return n;
}

int text_fit(struct text_face *f, const char *text, int size_px, int min_px, int max_width_px, struct text_line *lines,
             int max_lines, int *nlines)
{
    if (min_px < 1) min_px = 1;
    for (int s = size_px; s >= min_px; s--) {
        int n = text_layout(f, text, s, max_width_px, lines, max_lines);
        if (n < 0) continue;
        /* everything placed? (the lines end at the text's last non-space byte) */
        size_t len = strlen(text);
        while (len > 0 && (text[len - 1] == ' ' || text[len - 1] == '\n')) len--;
        if (n == 0 ? len == 0 : lines[n - 1].start + lines[n - 1].len >= len) {
            *nlines = n;
            return s;
        }
    }
    *nlines = 0;
    return 0;
}
