/* fitpassive.c: the passive-moment law of one joint fitted to a measured loop (fitpassive.h).
 *
 * Data format (UTF-8 text): '#' starts a comment line; an optional header line of three names
 * (e.g. "time_s,angle_deg,moment_Nm") before the first sample; then one sample per line, three
 * comma-separated numbers: time in s, joint angle in deg (flexion positive, the convention of
 * passive.tsv), passive moment in N m (the moment the tissues apply to the joint: negative,
 * extending, when flexed beyond rest). A blank line ends a recording; time must increase strictly
 * within a recording and may restart in the next.
 *
 * The fit (fitpassive.h for the parametrisation): minimise sum_i (M(theta_i, omega_i) - M_i)^2 over the
 * 8 parameters within the box of search_box, by opt_least_squares (opt_lsq.c: SLSQP, from a guess
 * made from the data and FP_SOBOL_STARTS Sobol points of the box). The bounds keep the law physical:
 * k >= 0 and M_l <= M_u by construction (0 <= h <= 1), q > 0, 0 <= r < 1, B >= 0, the rest angle
 * inside the measured range.
 *
 * Uncertainty from the curvature: with J the Jacobian of the residuals at the estimate (central
 * differences) over the parameters not at a bound, the covariance is sigma^2 (J^T J)^-1 with
 * sigma^2 = S / (n - p), the classical large-sample result for independent errors of equal variance
 * (e.g. Seber & Wild, Nonlinear Regression, 1989, ch. 2). A parameter at a bound is held there (its
 * interval is not stated); one the data cannot move at all (h = 0 leaves r without effect) is
 * "undetermined". Caveat, stated in the output: measured loops carry correlated errors (drift,
 * model error), which make these standard errors too small; the rms residual says how well the
 * law fits at all. */
#include "fitpassive.h"
#include "rng.h"
#include "linalg.h"
#include "optimize.h"
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define FP_SOBOL_STARTS 4
#define FP_MIN_SPAN_DEG 5.0 /* a narrower range of angles cannot show a curve */

const char *const fp_par_name[FP_NPAR] = {"rest_deg", "K_ext_Nm", "q_ext_per_rad",       "K_flex_Nm", "q_flex_per_rad",
                                          "loop_h",   "r",        "viscous_Nm_s_per_rad"};

/* ---- reading ------------------------------------------------------------------------------ */

static const char *const col_name[3] = {"time_s", "angle_deg", "moment_Nm"};

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) *--e = '\0';
    return s;
}

/* Split a line at commas into at most 8 trimmed fields; the number of fields. */
static int split(char *line, char *field[8])
{
    int n = 0;
    for (char *p = line;;) {
        char *c = strchr(p, ',');
        if (c) *c = '\0';
        if (n < 8) field[n] = trim(p);
        n++;
        if (!c) break;
        p = c + 1;
    }
    return n;
}

static int parse_number(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return end != s && *end == '\0' && errno != ERANGE;
}

/* Close the recording that started at sample `first`: its length and its speeds. */
static int end_recording(struct fp_data *d, int first, struct hs_error *err)
{
    int n = d->n - first;
    if (n == 0) return HS_OK;
    struct fp_sample *s = d->s + first;
    if (n < FP_MIN_PER_RECORDING)
        return hs_fail(err, HS_EINPUT, d->path, s[0].line, "recording",
                       "a recording of %d sample%s; at least %d are needed to take the joint speed (a blank line "
                       "starts a new recording)",
                       n, n == 1 ? "" : "s", FP_MIN_PER_RECORDING);
    /* The slope at t_i of the parabola through three neighbouring samples: the central difference
     * inside (exactly (theta_{i+1} - theta_{i-1}) / (2 dt) at even spacing), and second-order one-sided
     * at the two ends. A plain one-sided difference would read a speed of A w^2 dt / 2 at a turning
     * point where the recording starts (0.07 rad/s for a 2 s loop at 50 Hz), which g turns into most
     * of the loop's width there. */
    for (int i = 0; i < n; i++) {
        int k = i == 0 ? 1 : i == n - 1 ? n - 2 : i; /* the middle of the three */
        double x0 = s[k - 1].t_s, x1 = s[k].t_s, x2 = s[k + 1].t_s, x = s[i].t_s;
        s[i].omega_rad_s = s[k - 1].theta_rad * (2 * x - x1 - x2) / ((x0 - x1) * (x0 - x2)) +
                           s[k].theta_rad * (2 * x - x0 - x2) / ((x1 - x0) * (x1 - x2)) +
                           s[k + 1].theta_rad * (2 * x - x0 - x1) / ((x2 - x0) * (x2 - x1));
    }
    d->nrec++;
    return HS_OK;
}

static int read_lines(FILE *f, struct fp_data *d, struct hs_error *err)
{
    char buf[1024];
    int line = 0, cap = 0, first = 0, header_ok = 1, rc;
    while (fgets(buf, sizeof buf, f)) {
        line++;
        size_t len = strlen(buf);
        if (len == sizeof buf - 1 && buf[len - 1] != '\n')
            return hs_fail(err, HS_EINPUT, d->path, line, "", "line longer than %d characters", (int)sizeof buf - 2);
        char *t = trim(buf);
        if (line == 1 && strncmp(t, "\xEF\xBB\xBF", 3) == 0) t += 3; /* a UTF-8 byte-order mark (Excel's "CSV UTF-8") */
        if (t[0] == '#') continue;
        if (t[0] == '\0') {
            if ((rc = end_recording(d, first, err))) return rc;
            first = d->n;
            continue;
        }
        char *field[8];
        int nf = split(t, field);
        double v[3];
        int numeric = nf >= 1 && parse_number(field[0], &v[0]);
        if (!numeric && header_ok && nf == 3) { /* the column names */
            header_ok = 0;
            continue;
        }
        header_ok = 0;
        if (nf != 3)
            return hs_fail(err, HS_EINPUT, d->path, line, "row",
                           "%d field%s; expected 3 comma-separated numbers: time_s, angle_deg, moment_Nm", nf,
                           nf == 1 ? "" : "s");
        for (int c = 0; c < 3; c++) {
            if (!parse_number(field[c], &v[c]))
                return hs_fail(err, HS_EINPUT, d->path, line, col_name[c], "'%s' is not a number", field[c]);
            if (!isfinite(v[c]))
                return hs_fail(err, HS_EINPUT, d->path, line, col_name[c],
                               "'%s' is not a measured value (a gap in the recording must be cut out, not "
                               "filled with NaN)",
                               field[c]);
        }
        if (d->n > first && !(v[0] > d->s[d->n - 1].t_s))
            return hs_fail(err, HS_EINPUT, d->path, line, "time_s",
                           "time %g s does not increase (the previous sample, line %d, is at %g s); a new "
                           "recording must start after a blank line",
                           v[0], d->s[d->n - 1].line, d->s[d->n - 1].t_s);
        if (d->n == cap) {
            cap = cap ? 2 * cap : 256;
            struct fp_sample *ns = realloc(d->s, (size_t)cap * sizeof *ns);
            if (!ns) return hs_fail(err, HS_EINTERNAL, d->path, line, "", "out of memory");
            d->s = ns;
        }
        d->s[d->n++] = (struct fp_sample){
            .t_s = v[0], .theta_rad = v[1] * HS_DEG, .moment_Nm = v[2], .line = line, .rec = d->nrec};
    }
    if (ferror(f)) return hs_fail(err, HS_EINPUT, d->path, line, "", "read error");
    if ((rc = end_recording(d, first, err))) return rc;
    if (d->n < FP_MIN_SAMPLES)
        return hs_fail(err, HS_EINPUT, d->path, line, "samples",
                       "%d sample%s; the fit of %d parameters needs at least %d", d->n, d->n == 1 ? "" : "s", FP_NPAR,
                       FP_MIN_SAMPLES);
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    int flexing = 0, extending = 0;
    for (int i = 0; i < d->n; i++) {
        lo = fmin(lo, d->s[i].theta_rad);
        hi = fmax(hi, d->s[i].theta_rad);
        flexing += d->s[i].omega_rad_s > 0;
        extending += d->s[i].omega_rad_s < 0;
    }
    if ((hi - lo) / HS_DEG < FP_MIN_SPAN_DEG)
        return hs_fail(err, HS_EINPUT, d->path, d->s[0].line, "angle_deg",
                       "the angles span %.2f deg; at least %g deg are needed to fit a curve", (hi - lo) / HS_DEG,
                       FP_MIN_SPAN_DEG);
    if (flexing < FP_MIN_PER_RECORDING || extending < FP_MIN_PER_RECORDING)
        return hs_fail(err, HS_EINPUT, d->path, d->s[0].line, "angle_deg",
                       "the joint only %s: a loop needs both directions of motion (%d flexing, %d extending "
                       "samples)",
                       flexing > extending ? "flexes" : "extends", flexing, extending);
    return HS_OK;
}

int fp_data_read(const char *path, struct fp_data *d, struct hs_error *err)
{
    memset(d, 0, sizeof *d);
    snprintf(d->path, sizeof d->path, "%s", path);
    FILE *f = fopen(path, "r");
    if (!f) return hs_fail(err, HS_EINPUT, path, 0, "", "cannot open the data file: %s", strerror(errno));
    int rc = read_lines(f, d, err);
    fclose(f);
    if (rc) fp_data_free(d);
    return rc;
}

void fp_data_free(struct fp_data *d)
{
    free(d->s);
    d->s = NULL;
    d->n = d->nrec = 0;
}

/* ---- the parametrisation ------------------------------------------------------------------ */

void fp_params(const double x[FP_NPAR], struct passive_params *p)
{
    memset(p, 0, sizeof *p);
    double Ke = x[FP_K_EXT], qe = x[FP_Q_EXT], Kf = x[FP_K_FLEX], qf = x[FP_Q_FLEX];
    double s = x[FP_H] * fmin(Kf * qf, Ke * qe); /* the loop's slope at rest (passive.md) */
    p->rest_rad = x[FP_REST];
    p->load = (struct passive_branch){fmax(Kf + s / qf, 0), qf, fmax(Ke - s / qe, 0), qe};
    p->unload = (struct passive_branch){fmax(Kf - s / qf, 0), qf, fmax(Ke + s / qe, 0), qe};
    p->rate = (struct visco_rate){x[FP_R], FP_V_UNIT_RAD_S, FP_V_LIN_RAD_S};
    p->viscous_Nm_s_per_rad = x[FP_B];
}

void fp_vector(const struct passive_params *p, double x[FP_NPAR])
{
    double qf = p->load.q_flex_per_rad, qe = p->load.q_ext_per_rad;
    double Kf = 0.5 * (p->load.k_flex_Nm + p->unload.k_flex_Nm), Ke = 0.5 * (p->load.k_ext_Nm + p->unload.k_ext_Nm);
    double s = 0.5 * (p->load.k_flex_Nm - p->unload.k_flex_Nm) * qf, soft = fmin(Kf * qf, Ke * qe);
    x[FP_REST] = p->rest_rad;
    x[FP_K_EXT] = Ke;
    x[FP_Q_EXT] = qe;
    x[FP_K_FLEX] = Kf;
    x[FP_Q_FLEX] = qf;
    x[FP_H] = soft > 0 ? s / soft : 0;
    x[FP_R] = p->rate.r;
    x[FP_B] = p->viscous_Nm_s_per_rad;
}

double fp_par_value(int i, double x_i) { return i == FP_REST ? x_i / HS_DEG : x_i; }

/* ---- the fit ------------------------------------------------------------------------------ */

/* The search runs on y, not on the law's x: the exponentials' scales and rates are strongly
 * coupled (K e^{q d}), and over a box of K and q most points give moments of 1e30 N m, where the
 * local method fails. y holds, in the slots of x: the rest angle; m_ext, the extension exponential's
 * moment at the smallest measured angle a, and its steepness c_ext = q_ext (rest - a); m_flex and
 * c_flex at the largest measured angle b likewise (the recipe's own parametrisation, passive.md);
 * h, r and B as in x. Then K_ext = m_ext / (e^{c_ext} - 1), q_ext = c_ext / (rest - a), and so on. */
struct fit_ctx {
    const struct fp_data *d;
    double a_rad, b_rad; /* smallest and largest measured angle */
};

static void y_to_x(const struct fit_ctx *c, const double y[FP_NPAR], double x[FP_NPAR])
{
    memcpy(x, y, FP_NPAR * sizeof *x);
    x[FP_Q_EXT] = y[FP_Q_EXT] / (y[FP_REST] - c->a_rad);
    x[FP_K_EXT] = y[FP_K_EXT] / expm1(y[FP_Q_EXT]);
    x[FP_Q_FLEX] = y[FP_Q_FLEX] / (c->b_rad - y[FP_REST]);
    x[FP_K_FLEX] = y[FP_K_FLEX] / expm1(y[FP_Q_FLEX]);
}

static int residuals_x(const struct fit_ctx *c, const double *x, double *res)
{
    struct passive_params p;
    fp_params(x, &p);
    for (int i = 0; i < c->d->n; i++) {
        const struct fp_sample *s = &c->d->s[i];
        res[i] = passive_moment(&p, s->theta_rad, s->omega_rad_s).moment_Nm - s->moment_Nm;
        if (!isfinite(res[i])) return 0;
    }
    return 1;
}

static int residuals_y(void *ctx, const double *y, double *res)
{
    double x[FP_NPAR];
    y_to_x(ctx, y, x);
    return residuals_x(ctx, x, res);
}

/* Bounds of y and a first guess, from the data alone. */
static void search_box(const struct fit_ctx *c, double lo[FP_NPAR], double hi[FP_NPAR], double y0[FP_NPAR])
{
    const struct fp_data *d = c->d;
    const double a = c->a_rad, b = c->b_rad, span = b - a;
    double mmax = 0, wmax = 0, rest_sum = 0, end_sum[2] = {0, 0};
    int rest_n = 0, end_n[2] = {0, 0};
    for (int i = 0; i < d->n; i++) {
        mmax = fmax(mmax, fabs(d->s[i].moment_Nm));
        wmax = fmax(wmax, fabs(d->s[i].omega_rad_s));
    }
    if (!(mmax > 0)) mmax = 1e-6;
    for (int i = 0; i < d->n; i++) {
        const double th = d->s[i].theta_rad, m = d->s[i].moment_Nm;
        if (fabs(m) <= 0.1 * mmax) rest_sum += th, rest_n++; /* near-zero moment: near the rest angle */
        if (th <= a + 0.05 * span) end_sum[0] += m, end_n[0]++;
        if (th >= b - 0.05 * span) end_sum[1] += m, end_n[1]++;
    }
    /* rest strictly inside the measured angles, so that a row's range can hold it */
    lo[FP_REST] = a + 0.02 * span, hi[FP_REST] = b - 0.02 * span;
    /* end moments: at the measured ends the elastic moment is what was measured (the loop and the
     * damper add to it, the other exponential is small there), so 4 times the largest moment
     * measured anywhere is a generous ceiling */
    lo[FP_K_EXT] = lo[FP_K_FLEX] = 0, hi[FP_K_EXT] = hi[FP_K_FLEX] = 4 * mmax;
    /* steepness: 0.05 is a straight line over the range, 12 a moment that grows e^12 = 1.6e5 times */
    lo[FP_Q_EXT] = lo[FP_Q_FLEX] = 0.05, hi[FP_Q_EXT] = hi[FP_Q_FLEX] = 12;
    lo[FP_H] = 0, hi[FP_H] = 1;    /* k >= 0 and M_l <= M_u (fitpassive.h) */
    lo[FP_R] = 0, hi[FP_R] = 0.95; /* r < 1: a dissipative moment that saturates with speed */
    /* At the rest angle both branches vanish and the measured moment is the damper's alone, so a B whose
     * moment at the fastest sample is twice the largest measured moment cannot be in the data. */
    lo[FP_B] = 0, hi[FP_B] = wmax > 0 ? 2 * mmax / wmax : 1;
    y0[FP_REST] = rest_n ? fmin(fmax(rest_sum / rest_n, lo[FP_REST]), hi[FP_REST]) : 0.5 * (a + b);
    y0[FP_K_EXT] = fmin(fmax(end_n[0] ? end_sum[0] / end_n[0] : 0, 0.01 * mmax), mmax);
    y0[FP_K_FLEX] = fmin(fmax(end_n[1] ? -end_sum[1] / end_n[1] : 0, 0.01 * mmax), mmax);
    y0[FP_Q_EXT] = y0[FP_Q_FLEX] = 2;
    y0[FP_H] = 0.3;
    y0[FP_R] = 0.2;
    y0[FP_B] = 0.05 * hi[FP_B];
}

/* Standard errors from the curvature (see the header comment), in the law's own parameters x: to
 * first order the same as carrying the covariance of y over (the delta method), without a second
 * Jacobian. A parameter whose search variable ended at a bound of its box is held there. */
static int curvature(const struct fit_ctx *c, struct fp_fit *f, double ssr, struct hs_error *err)
{
    const struct fp_data *d = c->d;
    const int n = d->n;
    int idx[FP_NPAR], p = 0;
    for (int i = 0; i < FP_NPAR; i++) {
        double u = (f->y[i] - f->ylo[i]) / (f->yhi[i] - f->ylo[i]);
        f->status[i] = u < 1e-6 || u > 1 - 1e-6 ? FP_AT_BOUND : FP_FREE;
        f->se[i] = 0;
    }
    double *J = malloc((size_t)n * FP_NPAR * sizeof *J), *rp = malloc(2 * (size_t)n * sizeof *rp);
    if (!J || !rp) {
        free(J);
        free(rp);
        return hs_fail(err, HS_EINTERNAL, d->path, 0, "", "out of memory");
    }
    double *rm = rp + n;
    int ok = 1;
    for (int i = 0; i < FP_NPAR && ok; i++) {
        if (f->status[i] != FP_FREE) continue;
        /* central step of 1e-6 of the value (1e-6 rad for the rest angle); every x but the rest
         * angle is >= 0, so a step never crosses 0 (it is one-sided there) */
        double h = 1e-6 * (i == FP_REST ? 1 : fabs(f->x[i])), xp[FP_NPAR], xm[FP_NPAR];
        memcpy(xp, f->x, sizeof xp);
        memcpy(xm, f->x, sizeof xm);
        xp[i] = f->x[i] + h;
        xm[i] = i == FP_REST || f->x[i] - h >= 0 ? f->x[i] - h : f->x[i];
        ok = h > 0 && residuals_x(c, xp, rp) && residuals_x(c, xm, rm);
        double norm = 0;
        for (int j = 0; j < n && ok; j++) {
            J[(size_t)j * FP_NPAR + p] = (rp[j] - rm[j]) / (xp[i] - xm[i]);
            norm += J[(size_t)j * FP_NPAR + p] * J[(size_t)j * FP_NPAR + p];
        }
        if (!ok) break;
        if (norm == 0) f->status[i] = FP_UNDETERMINED; /* the data do not depend on it at all */
        else idx[p++] = i;
    }
    free(rp);
    if (!ok) {
        free(J);
        return hs_fail(err, HS_ENUMERIC, d->path, 0, "", "fit: the law cannot be evaluated next to the estimate");
    }
    f->dof = n - p;
    /* A = J^T J over the p determined free parameters (J's columns were packed as they came; an
     * undetermined column was overwritten by the next). */
    double A[FP_NPAR][FP_NPAR] = {{0}}, sigma2 = ssr / f->dof;
    for (int a = 0; a < p; a++)
        for (int b = 0; b <= a; b++) {
            double s = 0;
            for (int j = 0; j < n; j++) s += J[(size_t)j * FP_NPAR + a] * J[(size_t)j * FP_NPAR + b];
            A[a][b] = A[b][a] = s;
        }
    free(J);
    for (int a = 0; a < p; a++) { /* column a of A^-1 */
        double M[FP_NPAR][FP_NPAR], e[FP_NPAR] = {0}, col[FP_NPAR];
        memcpy(M, A, sizeof M);
        e[a] = 1;
        if (linalg_solve_spd(p, FP_NPAR, &M[0][0], e, col) || !(col[a] > 0) || !isfinite(col[a]))
            return hs_fail(err, HS_ENUMERIC, d->path, 0, fp_par_name[idx[a]],
                           "fit: the curvature of the least-squares objective is singular: these data do not "
                           "determine the parameters apart (record the loop over a wider range of angles or "
                           "at more speeds)");
        f->se[idx[a]] = sqrt(sigma2 * col[a]);
    }
    return HS_OK;
}

int fp_fit(const struct fp_data *d, struct fp_fit *f, struct hs_error *err)
{
    memset(f, 0, sizeof *f);
    struct fit_ctx c = {d, HUGE_VAL, -HUGE_VAL};
    for (int i = 0; i < d->n; i++)
        c.a_rad = fmin(c.a_rad, d->s[i].theta_rad), c.b_rad = fmax(c.b_rad, d->s[i].theta_rad);
    search_box(&c, f->ylo, f->yhi, f->y);
    struct opt_lsq P = {.n = FP_NPAR,
                        .nres = d->n,
                        .lo = f->ylo,
                        .hi = f->yhi,
                        .residuals = residuals_y,
                        .ctx = &c,
                        .nstarts = FP_SOBOL_STARTS};
    struct opt_lsq_result r;
    struct hs_error e2 = {0};
    if (opt_least_squares(&P, f->y, &r, &e2)) return hs_fail(err, e2.status, d->path, 0, "", "fit: %s", e2.msg);
    y_to_x(&c, f->y, f->x);
    fp_params(f->x, &f->p);
    f->n = d->n;
    f->evaluations = r.evaluations;
    f->starts = r.starts_run;
    f->starts_agree = r.starts_agree;
    f->rms_Nm = sqrt(r.ssr / d->n);
    for (int i = 0; i < d->n; i++)
        f->max_abs_Nm = fmax(f->max_abs_Nm, fabs(fp_predict(f, &d->s[i]) - d->s[i].moment_Nm));
    return curvature(&c, f, r.ssr, err);
}

double fp_predict(const struct fp_fit *f, const struct fp_sample *s)
{
    return passive_moment(&f->p, s->theta_rad, s->omega_rad_s).moment_Nm;
}

/* ---- synthetic data ----------------------------------------------------------------------- */

/* Box-Muller: one standard normal deviate per call (the second is discarded, to keep it simple). */
static double normal(uint64_t *s)
{
    double u1 = rng_uniform_open(s), u2 = rng_uniform_open(s);
    return sqrt(-2 * log(u1)) * cos(2 * HS_PI * u2);
}

int fp_synthesize(FILE *out, const struct passive_params *p, const struct passive_range *rom, const double *periods_s,
                  int n_periods, int cycles, double rate_hz, double noise_Nm, unsigned long seed)
{
    uint64_t st = seed;
    const double mid = 0.5 * (rom->min_rad + rom->max_rad), amp = 0.45 * (rom->max_rad - rom->min_rad);
    fprintf(out, "time_s,angle_deg,moment_Nm\n");
    for (int k = 0; k < n_periods; k++) {
        const double T = periods_s[k], w = 2 * HS_PI / T;
        const int ns = (int)lround(cycles * T * rate_hz);
        if (k > 0) fputc('\n', out);
        for (int i = 0; i <= ns; i++) {
            double t = i / rate_hz, th = mid - amp * cos(w * t), om = amp * w * sin(w * t);
            double m = passive_moment(p, th, om).moment_Nm + noise_Nm * normal(&st);
            fprintf(out, "%.4f,%.5f,%.6f\n", t, th / HS_DEG, m);
        }
    }
    return ferror(out) ? -1 : 0;
}

/* ---- the table row ------------------------------------------------------------------------ */

static double num(const char *s) { return strtod(s, NULL); }

int fp_write_row(FILE *out, const struct fp_fit *f, const char *level, const char *dof, const struct passive_range *rom,
                 const char *source, struct hs_error *err)
{
    const struct passive_params *p = &f->p;
    const struct passive_branch *b[2] = {&p->load, &p->unload};
    char c[16][32];
    snprintf(c[0], 32, "%.7g", p->rest_rad / HS_DEG);
    for (int k = 0; k < 2; k++) {
        snprintf(c[1 + 4 * k], 32, "%.7g", b[k]->k_flex_Nm);
        snprintf(c[2 + 4 * k], 32, "%.7g", b[k]->q_flex_per_rad);
        snprintf(c[3 + 4 * k], 32, "%.7g", b[k]->k_ext_Nm);
        snprintf(c[4 + 4 * k], 32, "%.7g", b[k]->q_ext_per_rad);
    }
    snprintf(c[9], 32, "%.7g", p->rate.r);
    snprintf(c[10], 32, "%.7g", p->rate.v_unit);
    snprintf(c[11], 32, "%.7g", p->rate.v_lin);
    snprintf(c[12], 32, "%.5g", p->viscous_Nm_s_per_rad);
    snprintf(c[13], 32, "%.7g", rom->min_rad / HS_DEG);
    snprintf(c[14], 32, "%.7g", rom->max_rad / HS_DEG);
    /* Read the row back as the loader would and apply its checks (passive_load.c). */
    struct passive_params q = {.rest_rad = num(c[0]) * HS_DEG};
    struct passive_branch *qb[2] = {&q.load, &q.unload};
    for (int k = 0; k < 2; k++)
        *qb[k] = (struct passive_branch){num(c[1 + 4 * k]), num(c[2 + 4 * k]), num(c[3 + 4 * k]), num(c[4 + 4 * k])};
    q.rate = (struct visco_rate){num(c[9]), num(c[10]), num(c[11])};
    q.viscous_Nm_s_per_rad = num(c[12]);
    struct passive_range qr = {num(c[13]) * HS_DEG, num(c[14]) * HS_DEG};
    int ok = qr.min_rad < q.rest_rad && q.rest_rad < qr.max_rad && q.rate.r >= 0 && q.rate.r < 1 &&
             q.viscous_Nm_s_per_rad >= 0;
    for (int k = 0; k < 2; k++)
        ok = ok && qb[k]->k_flex_Nm >= 0 && qb[k]->k_ext_Nm >= 0 && qb[k]->q_flex_per_rad > 0 &&
             qb[k]->q_ext_per_rad > 0;
    double bad = 0;
    if (!ok || passive_dissipation_violation(&q, qr.min_rad, qr.max_rad, &bad))
        return hs_fail(err, HS_ENUMERIC, "", 0, "row",
                       "the fitted row fails the passive table's checks%s (rest %s deg in [%s, %s])",
                       ok ? " (M_l > M_u)" : "", c[0], c[13], c[14]);
    /* The equivalent recipe row (passive.md, "Mean curve of a row"): end moments of the mean curve,
     * steepness c = q x distance from rest, the loop fraction, tau = B / (stiffness at rest). */
    double me, mf, dm, half;
    passive_split(p, rom->min_rad, &me, &dm, &half);
    passive_split(p, rom->max_rad, &mf, &dm, &half);
    const double *x = f->x, k0 = x[FP_K_FLEX] * x[FP_Q_FLEX] + x[FP_K_EXT] * x[FP_Q_EXT];
    fprintf(out, "# the same row as a line of passive_recipe.tsv (scripts/passive-table regenerates it from this):\n");
    fprintf(out, "#   %s\t%s\t%s\t%s\t%s\t%.7g\t%.7g\t%.7g\t%.7g\t%.7g\t%s\t%s\t%s\t%.7g\t%s\n", level, dof, c[0],
            c[13], c[14], me, -mf, x[FP_Q_EXT] * (p->rest_rad - rom->min_rad),
            x[FP_Q_FLEX] * (rom->max_rad - p->rest_rad), x[FP_H], c[9], c[10], c[11], k0 > 0 ? x[FP_B] / k0 : 0,
            source);
    fprintf(out, "level\tdof\trest_deg\tload_k_flex_Nm\tload_q_flex_per_rad\tload_k_ext_Nm\tload_q_ext_per_rad\t"
                 "unload_k_flex_Nm\tunload_q_flex_per_rad\tunload_k_ext_Nm\tunload_q_ext_per_rad\tr\tv_unit_rad_s\t"
                 "v_lin_rad_s\tviscous_Nm_s_per_rad\trom_min_deg\trom_max_deg\tsource\n");
    fprintf(out, "%s\t%s", level, dof);
    for (int i = 0; i < 15; i++) fprintf(out, "\t%s", c[i]);
    fprintf(out, "\t%s\n", source);
    return HS_OK;
}
