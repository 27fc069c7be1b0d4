/* plan_compare.c: how handsim plan compares two interventions (plan.h, docs/plan.md, "Comparing two
 * interventions"). The plan's draws are paired: draw k of every unit holds the same parameter values,
 * so draw k is the same plausible hand under every intervention. Over the draws both ran, the
 * probability that A beats B is the share of draws where A's figure is better, a tie counting half
 * (so two interventions that give the same figure in every draw have probability 1/2 exactly). Its
 * 95% Wilson score interval says how well the draws pin that share down; a comparison is decisive
 * when the interval excludes 1/2, and only decisive comparisons order the interventions
 * (plan_rank_decisive). */
#include "plan.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* the standard normal's 97.5% quantile: a two-sided 95% interval */
#define Z95 1.959963984540054

void plan_wilson(double k, int n, double *lo, double *hi)
{
    if (n < 1 || !(k >= 0) || k > n) {
        *lo = *hi = NAN;
        return;
    }
    const double p = k / n, z2 = Z95 * Z95, den = 1 + z2 / n;
    const double centre = (p + z2 / (2.0 * n)) / den;
    const double half = Z95 / den * sqrt(p * (1 - p) / n + z2 / (4.0 * n * n));
    /* at k = 0 or k = n one end is 0 or 1 exactly; rounding must not carry it past */
    *lo = fmax(0.0, centre - half);
    *hi = fmin(1.0, centre + half);
}

void plan_compare(const double *a, const double *b, int n, int higher_is_better, double tie_tol, struct plan_pair *r)
{
    memset(r, 0, sizeof *r);
    for (int v = 0; v < n; v++) {
        if (!isfinite(a[v]) || !isfinite(b[v])) continue;              /* a failed run: this draw says nothing */
        const double d = higher_is_better ? a[v] - b[v] : b[v] - a[v]; /* > 0: a is better */
        r->n++;
        if (fabs(d) <= tie_tol) r->equal++;
        else if (d > 0) r->a_better++;
        else r->b_better++;
    }
    r->p = r->n ? (r->a_better + 0.5 * r->equal) / r->n : NAN;
    plan_wilson(r->a_better + 0.5 * r->equal, r->n, &r->lo, &r->hi);
    r->verdict = r->n && r->lo > 0.5 ? 1 : r->n && r->hi < 0.5 ? -1 : 0;
}

void plan_rank_decisive(const int *beats, int n, int *rank)
{
    /* above[i * n + j]: a chain of clear wins leads from i to j (Warshall's closure, n <= 16) */
    int *above = malloc((size_t)(n > 0 ? n * n : 1) * sizeof *above);
    if (!above) {
        for (int i = 0; i < n; i++) rank[i] = 1; /* no memory: no order claimed */
        return;
    }
    for (int i = 0; i < n * n; i++) above[i] = beats[i] != 0;
    for (int k = 0; k < n; k++)
        for (int i = 0; i < n; i++)
            if (above[i * n + k])
                for (int j = 0; j < n; j++) above[i * n + j] |= above[k * n + j];
    for (int j = 0; j < n; j++) {
        rank[j] = 1;
        for (int i = 0; i < n; i++) rank[j] += i != j && above[i * n + j];
    }
    free(above);
}
