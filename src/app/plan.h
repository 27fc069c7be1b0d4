/* plan.h: `handsim plan PROFILE PLAN -o DIR` (docs/plan.md). A plan names candidate interventions
 * (surgeries, stimulation patterns), the tasks to judge them by and the uncertain parameters with
 * their ranges. Every intervention x task becomes one random sweep over those parameters (the same
 * seed, so draw k of every sweep holds the same parameter values: the interventions are compared
 * draw by draw). DIR/PLAN.md ranks the interventions per task by the median of the task's figure
 * and overall by the mean of those ranks, with each figure's 5-95% band across the draws and the
 * parameter it hangs on most (Spearman's rank correlation). DIR is published as a run's folder
 * (output.h: staging, one rename, the .handsim stamp; results.tsv holds the table's numbers). */
#ifndef HANDSIM_PLAN_H
#define HANDSIM_PLAN_H

#include <stddef.h>

/* Quantiles, ranks and Spearman's rho over the draws: stats.h (stats_quantile_finite,
 * stats_ranks_competition, stats_spearman_finite). */

/* The 95% Wilson score interval of a proportion with k successes out of n trials (k may be
 * fractional: a tie counted as half a success). With z = 1.96 (the normal 97.5% quantile) and
 * p = k / n: centre (p + z^2 / 2n) / (1 + z^2 / n), half-width z / (1 + z^2 / n) sqrt(p (1 - p) / n +
 * z^2 / 4n^2) (Wilson 1927; Brown, Cai and DasGupta 2001 recommend it for small n). Unlike the normal
 * approximation it stays inside [0, 1] and does not collapse to a point at k = 0 or k = n. NaN for n < 1. */
void plan_wilson(double k, int n, double *lo, double *hi);

/* One paired comparison of two interventions in one task over the draws both ran. */
struct plan_pair {
    int n; /* draws where both figures are finite */
    int a_better, equal, b_better;
    double p;      /* probability that a beats b: (a_better + equal / 2) / n */
    double lo, hi; /* its 95% Wilson interval */
    int verdict;   /* +1 a is better, -1 b is better (the interval excludes 0.5), 0 no clear difference */
};

/* a[v] against b[v] for the draws v < n (the same draw is the same hand for both), higher_is_better
 * saying which way; |a - b| <= tie_tol counts as equal. */
void plan_compare(const double *a, const double *b, int n, int higher_is_better, double tie_tol, struct plan_pair *r);

/* Ranks from decisive comparisons only: beats[i * n + j] != 0 when i is clearly better than j. i is
 * above j when a chain of clear wins leads from i to j (the transitive closure), and rank[i] = 1 + the
 * number of others above i: interventions with no clear difference from the best share rank 1, and a
 * clear win always puts the winner's rank before the loser's (unless the wins run in a circle, when
 * every member of the circle counts the others as above it). */
void plan_rank_decisive(const int *beats, int n, int *rank);

/* The command. version and gitrev go into the run record. Exit status: 0 every figure computed,
 * 1 some draws failed (PLAN.md counts them), 2 bad input (file:line: key: message), 3, 4 as run,
 * 128 + signal when interrupted. */
int plan_main(int argc, char **argv, const char *version, const char *gitrev);

#endif
