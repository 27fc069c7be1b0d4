/* exp_palmar_solve.c: a palmar case's static solves (palmar_fixed's placement and recruitment, palmar_dynamic's
 * levels), with the log of how they went (exp_palmar_solve.h). */
#include "exp_palmar_solve.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

void palmar_log_begin(struct solve_log *lg)
{
    memset(lg, 0, sizeof *lg);
    lg->converged = 1;
}

/* A case's solve joins its log: a converged one is the next continuation's start; one that is
 * not leaves its residual and where. */
void palmar_log_solve(struct solve_log *lg, const double act[MUS_COUNT], const struct static_result *sr,
                      const char *what)
{
    if (sr->converged) {
        lg->have_warm = 1;
        memcpy(lg->warm_act, act, sizeof lg->warm_act);
        memcpy(lg->warm_q, sr->q_rad, sizeof lg->warm_q);
    } else {
        lg->converged = 0;
        if (sr->residual_Nm >= lg->residual_Nm) snprintf(lg->where, sizeof lg->where, "%s", what);
    }
    lg->residual_Nm = fmax(lg->residual_Nm, sr->residual_Nm);
}

/* One static solve of a case: plain; if it does not converge, by continuation from the nearest
 * converged case's answer (seed: its activations and posture, NULL: none) and then from this
 * case's last converged solve. A solve that still fails is logged, and its posture kept. */
/* The balance at act reached the way a closing finger reaches it: FDS and FDP loaded by continuation from 0 at
 * the case's start q0 (the opened hand). The continuations above start from a converged solve at another level,
 * often the case's bound, whose branch need not reach act: with the 4 cm cylinder, FDS at 100 % balances with
 * the index pressing its tip alone (DIP at its extension stop, PIP at 111-114 deg); relaxing FDS along that
 * branch drives PIP into its flexion stop before the tip's force balances (at 50 %: PIP at 115 deg still pulled
 * off it, MCP 0.02-0.1 N m short), so no balance is left on it. Loaded from the opened hand, the finger meets
 * the cylinder with its middle and distal pads and balances there (registry draws of make uncertainty:
 * docs/uncertainty.md, "Failed draws"). sr is replaced where this is closer to balance. */
static int by_loading(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                      const double q0[DOF_COUNT], struct static_result *sr, struct hs_error *err)
{
    double a0[MUS_COUNT];
    memcpy(a0, act, sizeof a0);
    a0[MUS_FDS] = a0[MUS_FDP] = 0;
    if (memcmp(a0, act, sizeof a0) == 0) return HS_OK; /* nothing recruited: nothing to load */
    struct static_result c;
    int r = statics_continue(m, env, act, a0, q0, &c, err);
    if (!r && (c.converged || c.residual_Nm < sr->residual_Nm)) *sr = c;
    return r;
}

int palmar_case_solve(const struct hand_model *m, const struct environment *env, const double act[MUS_COUNT],
                      const double q0[DOF_COUNT], const struct solve_log *seed, struct solve_log *lg,
                      struct static_result *sr, const char *what, struct hs_error *err)
{
    int r = statics_solve(m, env, act, q0, sr, err);
    const struct solve_log *from[2] = {seed, lg};
    for (int i = 0; i < 2 && !r && !sr->converged; i++) {
        if (!from[i] || !from[i]->have_warm) continue;
        struct static_result c;
        if ((r = statics_solve_continued(m, env, act, q0, from[i]->warm_act, from[i]->warm_q, &c, err))) break;
        if (c.converged || c.residual_Nm < sr->residual_Nm) *sr = c;
    }
    if (!r && !sr->converged) r = by_loading(m, env, act, q0, sr, err);
    if (r) return r;
    /* A residual this large is no near-balance left by a pad's step: the solve found no balance at
     * all (0.01 N m is 1.4% of FDS's full isometric moment at the MCP, 60.9 N x 1.19 cm, and would move
     * a soft joint by degrees). Such a case is a numerical failure, not a figure to report. */
    if (!sr->converged && !(sr->residual_Nm < STATIC_REPORT_MAX_NM))
        return hs_fail(err, HS_ENUMERIC, "", 0, "statics",
                       "static solve did not converge at %s (residual %.3g N m, above the %.3g N m a case may keep "
                       "and still be reported), even by continuation from the nearest converged case",
                       what, sr->residual_Nm, STATIC_REPORT_MAX_NM);
    palmar_log_solve(lg, act, sr, what);
    return HS_OK;
}
