/* exp_palmar_solve.h: a palmar case's static solves and the log of how they went (exp_palmar_solve.c). */
#ifndef EXP_PALMAR_SOLVE_H
#define EXP_PALMAR_SOLVE_H
#include "error.h"
#include "model.h"
#include "statics.h"

/* How a case's static solves went: converged unless one of them did not reach the tolerance even by
 * continuation, and the largest residual left (N m), with where it was. Also the case's last
 * converged solve, the start of a continuation (statics_solve_continued). */
struct solve_log {
    int converged;
    double residual_Nm;
    char where[96];
    int have_warm;
    double warm_act[MUS_COUNT], warm_q[DOF_COUNT];
};

/* the largest residual (N m) a case may keep and still be reported (palmar_case_solve says why) */
#define STATIC_REPORT_MAX_NM 1e-2

void palmar_log_begin(struct solve_log *lg);
/* A converged solve becomes the case's continuation start; one that is not leaves its residual and what. */
void palmar_log_solve(struct solve_log *lg, const double act[MUS_COUNT], const struct static_result *sr,
                      const char *what);
/* One static solve of a case at act from q0 (the case's start, its recruited muscles FDS and FDP relaxed):
 * plain; by continuation from the nearest converged case (seed, NULL: none), from the case's own last
 * converged solve, and by loading FDS and FDP from 0 at q0; a residual above STATIC_REPORT_MAX_NM is
 * HS_ENUMERIC naming what. The solve joins lg. */
int palmar_case_solve(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                      const double q0[DOF_COUNT], const struct solve_log *seed, struct solve_log *lg,
                      struct static_result *sr, const char *what, struct hs_error *err);
#endif
