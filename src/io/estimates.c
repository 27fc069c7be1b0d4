/* estimates.c: the registry of estimates read and checked (estimates.h; the format is in
 * scenes/estimates/README.md). Each file is a table (table.h: '#' comments, one header, tab-separated
 * rows) with exactly the columns name applies key op nominal distribution a b unit source. */
#define _XOPEN_SOURCE 700 /* scandir */
#include "estimates.h"
#include "stats.h"
#include "table.h"
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const est_experiments[] = {
    "simulate",     "isometric", "sensitivity", "finger", "lateral_pinch", "palmar_fixed", "palmar_dynamic",
    "darling_cole", "key_pinch", "tip_pinch",   NULL};

static const char *const columns[] = {"name", "applies", "key",  "op",     "nominal", "distribution",
                                      "a",    "b",       "unit", "source", NULL};
enum { C_NAME, C_APPLIES, C_KEY, C_OP, C_NOMINAL, C_DIST, C_A, C_B, C_UNIT, C_SOURCE, C_COUNT };

struct ctx {
    const struct table *t;
    int r; /* the row being read */
    struct hs_error *err;
};

static int bad(const struct ctx *c, int col, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int bad(const struct ctx *c, int col, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return hs_fail(c->err, HS_EINPUT, c->t->path, c->t->line[c->r], columns[col], "%s", msg);
}

static const char *cell(const struct ctx *c, int col) { return table_cell(c->t, c->r, col); }

static int is_name(const char *s, size_t max)
{
    size_t n = strlen(s);
    if (n == 0 || n >= max) return 0;
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') || *s == '_')) return 0;
    return 1;
}

static int number(const struct ctx *c, int col, double *out)
{
    char *end;
    const char *s = cell(c, col);
    errno = 0;
    *out = strtod(s, &end);
    if (!s[0] || *end || !isfinite(*out) || errno == ERANGE)
        return bad(c, col, "expected a finite number, not '%s'", s);
    return HS_OK;
}

static int read_applies(const struct ctx *c, struct est_row *row)
{
    const char *s = cell(c, C_APPLIES);
    if (strlen(s) >= sizeof row->applies) return bad(c, C_APPLIES, "too long (%s)", s);
    snprintf(row->applies, sizeof row->applies, "%s", s);
    if (strcmp(s, "*") == 0) return HS_OK;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", s);
    if (!buf[0]) return bad(c, C_APPLIES, "empty: '*' or experiment names separated by commas");
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        int known = 0;
        for (int i = 0; est_experiments[i]; i++) known |= strcmp(est_experiments[i], tok) == 0;
        if (!known) return bad(c, C_APPLIES, "'%s' is not an experiment (handsim list names them; no spaces)", tok);
    }
    if (s[strlen(s) - 1] == ',' || s[0] == ',' || strstr(s, ",,")) return bad(c, C_APPLIES, "an empty name in '%s'", s);
    return HS_OK;
}

/* One key: "data:TABLE:ROW:COLUMN" (TABLE inside the data folder) or a scene path group.member. */
static int check_key(const struct ctx *c, const char *k)
{
    if (strncmp(k, "data:", 5) == 0) {
        const char *a = strchr(k + 5, ':'), *b = a ? strchr(a + 1, ':') : NULL;
        if (!a || !b || a == k + 5 || b == a + 1 || !b[1] || strchr(b + 1, ':'))
            return bad(c, C_KEY, "'%s': a data key is data:TABLE:ROW:COLUMN", k);
        if (k[5] == '/' || strstr(k, "..")) return bad(c, C_KEY, "'%s': the table is a path inside the data folder", k);
        return HS_OK;
    }
    if (!k[0] || k[0] == '.' || k[strlen(k) - 1] == '.' || strstr(k, ".."))
        return bad(c, C_KEY, "'%s': expected a scene key group.member or data:TABLE:ROW:COLUMN", k);
    for (const char *s = k; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') || strchr("_.[]*", *s)))
            return bad(c, C_KEY, "'%s': a scene key holds letters, digits and _ . [ ] * only", k);
    return HS_OK;
}

static int read_keys(const struct ctx *c, struct est_row *row)
{
    const char *s = cell(c, C_KEY);
    while (1) {
        const char *plus = strstr(s, " + ");
        size_t n = plus ? (size_t)(plus - s) : strlen(s);
        if (row->nkeys == EST_MAX_KEYS) return bad(c, C_KEY, "more than 8 keys joined by ' + '");
        if (n >= sizeof row->key[0]) return bad(c, C_KEY, "a key is too long (%s)", s);
        snprintf(row->key[row->nkeys], sizeof row->key[0], "%.*s", (int)n, s);
        int rc = check_key(c, row->key[row->nkeys++]);
        if (rc) return rc;
        if (!plus) return HS_OK;
        s = plus + 3;
    }
}

static int read_choices(const struct ctx *c, struct est_row *row)
{
    const char *s = cell(c, C_A);
    while (1) {
        const char *bar = strchr(s, '|');
        size_t n = bar ? (size_t)(bar - s) : strlen(s);
        if (n == 0) return bad(c, C_A, "an empty alternative in '%s' (alternatives are separated by |)", cell(c, C_A));
        if (row->nchoices == EST_MAX_CHOICES) return bad(c, C_A, "more than 8 alternatives");
        if (n >= sizeof row->choice[0]) return bad(c, C_A, "an alternative is too long (%s)", s);
        snprintf(row->choice[row->nchoices++], sizeof row->choice[0], "%.*s", (int)n, s);
        if (!bar) break;
        s = bar + 1;
    }
    if (row->nchoices < 2)
        return bad(c, C_A, "a choice needs two or more alternatives separated by |, not '%s'", cell(c, C_A));
    for (int i = 0; i < row->nchoices; i++)
        for (int j = 0; j < i; j++)
            if (strcmp(row->choice[i], row->choice[j]) == 0) return bad(c, C_A, "'%s' appears twice", row->choice[i]);
    if (strcmp(cell(c, C_B), "-") != 0) return bad(c, C_B, "a choice has '-' here, not '%s'", cell(c, C_B));
    if (strcmp(cell(c, C_NOMINAL), row->choice[0]) != 0)
        return bad(c, C_NOMINAL, "a choice's nominal is its first alternative ('%s')", row->choice[0]);
    if (row->op != EST_SET) return bad(c, C_OP, "a choice is set, not scaled or added");
    return HS_OK;
}

/* The distribution and its parameters; the nominal inside its range. */
static int read_dist(const struct ctx *c, struct est_row *row)
{
    const char *d = cell(c, C_DIST);
    if (strcmp(d, "uniform") == 0) row->dist = EST_UNIFORM;
    else if (strcmp(d, "loguniform") == 0) row->dist = EST_LOGUNIFORM;
    else if (strcmp(d, "normal") == 0) row->dist = EST_NORMAL;
    else if (strcmp(d, "choice") == 0) row->dist = EST_CHOICE;
    else return bad(c, C_DIST, "'%s': expected uniform, loguniform, normal or choice", d);
    if (row->dist == EST_CHOICE) return read_choices(c, row);
    int rc;
    if ((rc = number(c, C_NOMINAL, &row->nominal)) || (rc = number(c, C_A, &row->a)) || (rc = number(c, C_B, &row->b)))
        return rc;
    if (row->op == EST_SCALE && row->nominal != 1)
        return bad(c, C_NOMINAL, "a scale's nominal is 1, not %s", cell(c, C_NOMINAL));
    if ((row->op == EST_ADD || row->op == EST_REST) && row->nominal != 0)
        return bad(c, C_NOMINAL, "an add's nominal is 0, not %s", cell(c, C_NOMINAL));
    if (row->dist == EST_NORMAL) {
        if (!(row->b > 0)) return bad(c, C_B, "a normal's sd is above 0, not %s", cell(c, C_B));
        if (fabs(row->nominal - row->a) > 3 * row->b)
            return bad(c, C_NOMINAL, "%s lies beyond the mean +- 3 sd, where the normal is truncated",
                       cell(c, C_NOMINAL));
        return HS_OK;
    }
    if (!(row->a < row->b)) return bad(c, C_B, "the high end %s is not above the low end", cell(c, C_B));
    if (row->dist == EST_LOGUNIFORM && !(row->a > 0))
        return bad(c, C_A, "a loguniform's low end is above 0, not %s", cell(c, C_A));
    if (row->nominal < row->a || row->nominal > row->b)
        return bad(c, C_NOMINAL, "%s lies outside [a, b]: the range must hold the shipped value", cell(c, C_NOMINAL));
    return HS_OK;
}

static int read_row(const struct ctx *c, const struct est_registry *reg, struct est_row *row)
{
    int rc;
    memset(row, 0, sizeof *row);
    snprintf(row->file, sizeof row->file, "%s", c->t->path);
    row->line = c->t->line[c->r];
    if (!is_name(cell(c, C_NAME), sizeof row->name))
        return bad(c, C_NAME, "'%s': expected [a-z0-9_]+ (up to 63)", cell(c, C_NAME));
    snprintf(row->name, sizeof row->name, "%s", cell(c, C_NAME));
    const struct est_row *dup = est_find(reg, row->name);
    if (dup) {
        char where[700];
        snprintf(where, sizeof where, "'%s' is already a row at %.500s:%d", row->name, dup->file, dup->line);
        return bad(c, C_NAME, "%s", where);
    }
    if ((rc = read_applies(c, row)) || (rc = read_keys(c, row))) return rc;
    const char *op = cell(c, C_OP);
    if (strcmp(op, "set") == 0) row->op = EST_SET;
    else if (strcmp(op, "scale") == 0) row->op = EST_SCALE;
    else if (strcmp(op, "add") == 0) row->op = EST_ADD;
    else if (strcmp(op, "rest") == 0) row->op = EST_REST;
    else return bad(c, C_OP, "'%s': expected set, scale, add or rest", op);
    if (row->op == EST_REST)
        for (int k = 0; k < row->nkeys; k++) {
            size_t n = strlen(row->key[k]);
            if (strncmp(row->key[k], "data:", 5) != 0 || n < 9 || strcmp(row->key[k] + n - 9, ":rest_deg") != 0)
                return bad(c, C_KEY,
                           "op rest moves a passive table's rest angle: every key is data:TABLE:ROW:rest_deg, not '%s'",
                           row->key[k]);
        }
    if ((rc = read_dist(c, row))) return rc;
    if (!cell(c, C_UNIT)[0] || strlen(cell(c, C_UNIT)) >= sizeof row->unit)
        return bad(c, C_UNIT, "expected a unit (1 for a dimensionless scale)");
    snprintf(row->unit, sizeof row->unit, "%s", cell(c, C_UNIT));
    const char *src = cell(c, C_SOURCE);
    int blank = 1;
    for (const char *s = src; *s; s++) blank &= *s == ' ';
    if (blank) return bad(c, C_SOURCE, "empty: every row gives its source or reasoning (\"reasoning: ...\")");
    if (strlen(src) >= sizeof row->source)
        return bad(c, C_SOURCE, "longer than 599 characters: put the reasoning in # lines");
    snprintf(row->source, sizeof row->source, "%s", src);
    return HS_OK;
}

int est_load_file(const char *path, struct est_registry *reg, struct hs_error *err)
{
    struct table *t = NULL;
    int rc = table_load(path, &t, err);
    if (rc) return rc;
    if (t->ncols != C_COUNT)
        rc = hs_fail(err, HS_EINPUT, path, 0, "",
                     "expected the %d columns name applies key op nominal distribution a b unit source, found %d",
                     C_COUNT, t->ncols);
    for (int i = 0; i < t->ncols && !rc; i++)
        if (strcmp(t->cols[i], columns[i]) != 0)
            rc = hs_fail(
                err, HS_EINPUT, path, 0, t->cols[i],
                "column %d is %s here (the header is name applies key op nominal distribution a b unit source)", i + 1,
                columns[i]);
    if (!rc && reg->nrows + t->nrows > EST_MAX_ROWS)
        rc = hs_fail(err, HS_EINPUT, path, 0, "", "more than %d rows in the registry", EST_MAX_ROWS);
    if (!rc) {
        struct est_row *nr = realloc(reg->row, (size_t)(reg->nrows + t->nrows + 1) * sizeof *nr);
        if (!nr) rc = hs_fail(err, HS_EINTERNAL, path, 0, "", "out of memory");
        else reg->row = nr;
    }
    for (int r = 0; r < t->nrows && !rc; r++) {
        struct ctx c = {t, r, err};
        if (!(rc = read_row(&c, reg, &reg->row[reg->nrows]))) reg->nrows++;
    }
    table_free(t);
    return rc;
}

static int is_tsv(const struct dirent *e)
{
    size_t n = strlen(e->d_name);
    return e->d_name[0] != '.' && n > 4 && strcmp(e->d_name + n - 4, ".tsv") == 0;
}

int est_load_dir(const char *dir, struct est_registry *reg, struct hs_error *err)
{
    memset(reg, 0, sizeof *reg);
    struct dirent **names = NULL;
    int n = scandir(dir, &names, is_tsv, alphasort);
    if (n < 0) return hs_fail(err, HS_EINPUT, dir, 0, "", "cannot read the registry of estimates: %s", strerror(errno));
    int rc = n == 0 ? hs_fail(err, HS_EINPUT, dir, 0, "", "no *.tsv in the registry of estimates") : HS_OK;
    for (int i = 0; i < n; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]->d_name);
        if (!rc) rc = est_load_file(path, reg, err);
        free(names[i]);
    }
    free(names);
    if (rc) est_free(reg);
    return rc;
}

void est_free(struct est_registry *reg)
{
    free(reg->row);
    reg->row = NULL;
    reg->nrows = 0;
}

int est_applies(const struct est_row *r, const char *experiment)
{
    if (strcmp(r->applies, "*") == 0) return 1;
    size_t n = strlen(experiment);
    for (const char *s = r->applies; *s;) {
        const char *comma = strchr(s, ',');
        size_t len = comma ? (size_t)(comma - s) : strlen(s);
        if (len == n && strncmp(s, experiment, n) == 0) return 1;
        if (!comma) break;
        s = comma + 1;
    }
    return 0;
}

const struct est_row *est_find(const struct est_registry *reg, const char *name)
{
    for (int i = 0; i < reg->nrows; i++)
        if (strcmp(reg->row[i].name, name) == 0) return &reg->row[i];
    return NULL;
}

struct est_value est_value_at(const struct est_row *r, double u)
{
    struct est_value v = {0, 0, 0};
    u = u > 0 ? (u < 1 ? u : 1 - 0x1p-53) : 0x1p-53;
    switch (r->dist) {
    case EST_UNIFORM: v.num = r->a + u * (r->b - r->a); break;
    case EST_LOGUNIFORM: v.num = r->a * pow(r->b / r->a, u); break;
    case EST_NORMAL: {
        /* truncated at +-3 sd: u spans Phi(-3)..Phi(3) */
        double p0 = stats_normal_cdf(-3.0), p1 = stats_normal_cdf(3.0);
        v.num = r->a + r->b * stats_normal_quantile(p0 + u * (p1 - p0));
        break;
    }
    case EST_CHOICE:
        v.is_choice = 1;
        v.choice = (int)(u * r->nchoices);
        if (v.choice >= r->nchoices) v.choice = r->nchoices - 1;
        break;
    }
    return v;
}

struct est_value est_nominal(const struct est_row *r)
{
    struct est_value v = {r->dist == EST_CHOICE, r->nominal, 0};
    return v;
}

void est_value_text(const struct est_row *r, const struct est_value *v, char *out, unsigned long n)
{
    if (v->is_choice) snprintf(out, n, "%s", r->choice[v->choice]);
    else snprintf(out, n, "%.10g", v->num);
}

/* ---- op rest: the passive recipe run again with the rest moved (passive.md; scripts/passive-table) ---- */

/* The columns of a passive row op rest reads and writes. */
enum { P_REST, P_MIN, P_MAX, P_LKF, P_LQF, P_LKE, P_LQE, P_UKF, P_UQF, P_UKE, P_UQE, P_VISC, P_NCOLS };
static const char *const pcol[P_NCOLS] = {"rest_deg",           "rom_min_deg",          "rom_max_deg",
                                          "load_k_flex_Nm",     "load_q_flex_per_rad",  "load_k_ext_Nm",
                                          "load_q_ext_per_rad", "unload_k_flex_Nm",     "unload_q_flex_per_rad",
                                          "unload_k_ext_Nm",    "unload_q_ext_per_rad", "viscous_Nm_s_per_rad"};

/* The recipe's inputs of a row (rest r, range lo..hi in rad; q, mean k and loop of each side): the mean branch
 * M(theta) = K_e [e^{q_e (r - theta)} - 1] - K_f [e^{q_f (theta - r)} - 1], its end moments m_ext = M(lo) and
 * m_flex = -M(hi), the steepness c = q x distance from rest, the loop's slope s at rest (the load and unload k
 * differ by 2 s / q on each side) as the fraction h of the softer side's slope, and tau = B / (stiffness at
 * rest). */
struct recipe {
    double lo, hi, m_ext, m_flex, c_ext, c_flex, h, tau;
};

static struct recipe recipe_of(const double v[P_NCOLS])
{
    const double deg = M_PI / 180;
    double r = v[P_REST] * deg, lo = v[P_MIN] * deg, hi = v[P_MAX] * deg;
    double qf = v[P_LQF], qe = v[P_LQE], kf = 0.5 * (v[P_LKF] + v[P_UKF]), ke = 0.5 * (v[P_LKE] + v[P_UKE]);
    struct recipe c;
    c.lo = lo, c.hi = hi;
    c.m_ext = ke * expm1(qe * (r - lo)) - kf * expm1(qf * (lo - r));
    c.m_flex = -(ke * expm1(qe * (r - hi)) - kf * expm1(qf * (hi - r)));
    c.c_ext = qe * (r - lo), c.c_flex = qf * (hi - r);
    double sf = kf * qf, se = ke * qe, slope = 0.5 * (v[P_LKF] - v[P_UKF]) * qf;
    c.h = slope / fmin(sf, se);
    c.tau = v[P_VISC] / (sf + se);
    return c;
}

/* scripts/passive-table's solve_row at rest r (rad): the two end conditions for K_e, K_f, then the loop. */
static void recipe_solve(const struct recipe *c, double r, double v[P_NCOLS])
{
    double qe = c->c_ext / (r - c->lo), qf = c->c_flex / (c->hi - r);
    double a11 = expm1(-qe * (c->hi - r)), a12 = -expm1(c->c_flex);
    double a21 = expm1(c->c_ext), a22 = -expm1(-qf * (r - c->lo));
    double det = a11 * a22 - a12 * a21;
    double ke = (-c->m_flex * a22 - a12 * c->m_ext) / det, kf = (a11 * c->m_ext + a21 * c->m_flex) / det;
    double sf = kf * qf, se = ke * qe, s = c->h * fmin(sf, se), hf = s / sf, he = s / se;
    v[P_LKF] = kf * (1 + hf), v[P_LKE] = ke * (1 - he), v[P_UKF] = kf * (1 - hf), v[P_UKE] = ke * (1 + he);
    v[P_LQF] = v[P_UQF] = qf;
    v[P_LQE] = v[P_UQE] = qe;
    v[P_VISC] = c->tau * (sf + se);
}

/* The row's rest moved from rest0 to rest0 + s with its range, end moments, steepness c, loop fraction h and
 * viscous time constant kept: what the recipe gives for that rest. So the drawn rest moves only the rest (and
 * the shape between the ends); a plain add kept q, so it also multiplied one end's moment by up to exp(q s).
 * The recipe's loop dissipates for any q (its two sides' k differences have equal slopes at rest). */
int est_rest_move(struct table *tb, int r, double rest0, double s, struct hs_error *err)
{
    struct hs_error terr = {0};
    int col[P_NCOLS];
    double v[P_NCOLS];
    for (int i = 0; i < P_NCOLS; i++)
        if ((col[i] = table_col(tb, pcol[i], &terr)) < 0 || table_double(tb, r, col[i], &v[i], &terr))
            return hs_fail(err, HS_EINPUT, tb->path, r < tb->nrows ? tb->line[r] : 0, pcol[i],
                           "op rest needs a passive table's row (a number here)");
    v[P_REST] = rest0;
    if (!(rest0 > v[P_MIN] && rest0 < v[P_MAX] && rest0 + s > v[P_MIN] && rest0 + s < v[P_MAX]) ||
        v[P_LQF] != v[P_UQF] || v[P_LQE] != v[P_UQE])
        return hs_fail(err, HS_EINPUT, tb->path, tb->line[r], "rest_deg",
                       "row %s: op rest needs the rest %.6g + %.6g deg inside the row's range %.6g..%.6g deg and the "
                       "load and unload branches at one q per side",
                       table_cell(tb, r, 0), rest0, s, v[P_MIN], v[P_MAX]);
    struct recipe c = recipe_of(v);
    recipe_solve(&c, (rest0 + s) * M_PI / 180, v);
    for (int i = P_LKF; i < P_NCOLS; i++) {
        char repl[64];
        snprintf(repl, sizeof repl, "%.10g", v[i]);
        int rc = table_set(tb, r, col[i], repl, err);
        if (rc) return rc;
    }
    return HS_OK;
}
