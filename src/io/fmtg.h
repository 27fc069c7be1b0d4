/* fmtg.h: printf's "%.7g" without printf, for the trajectories (a row of a hundred numbers at every
 * output sample, where printf's exact decimal conversion was a large part of a grasp run's
 * instructions: valgrind --tool=callgrind on a `handsim run` counts them).
 *
 * The text is byte for byte what snprintf(buf, n, "%.7g", v) gives (tests/test_fmt.c compares them
 * on millions of values): the 7 significant digits are taken from v scaled by an exact power of ten
 * and rounded; where that could differ from printf's exact decimal rounding (a scaled value within
 * 1e-6 of a rounding tie, v beyond 1e+-16 of the exact powers of ten, NaN or infinite) it calls
 * snprintf itself. */
#ifndef HANDSIM_FMTG_H
#define HANDSIM_FMTG_H

/* At most 15 characters and the terminating NUL ("-1.234567e-100"). Returns the length. */
#define FMTG_MAX 16
int fmt_g7(double v, char buf[FMTG_MAX]);

#endif
