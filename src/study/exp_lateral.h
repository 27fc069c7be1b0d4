/* exp_lateral.h: the spec of lateral_pinch (exp_lateral.c). Read by exp_lateral_pinch_read
 * (validation, defaults, units), used by exp_lateral_pinch_run alone. */
#ifndef HANDSIM_EXP_LATERAL_H
#define HANDSIM_EXP_LATERAL_H

#include "experiment.h"

#define LP_MAX_ANGLES 16

struct exp_lateral_pinch_spec {
    const struct hand_model *m;       /* the scene's hand */
    struct environment env;           /* the scene's object: a plane */
    int nangles;                      /* fusion angles of the fused cases (default 0, 10, 20, 30, 40 deg) */
    double fusion_deg[LP_MAX_ANGLES]; /* deg, as written: they name the cases (fused_AdP_<deg>) */
    double fusion_rad[LP_MAX_ANGLES]; /* rad: the same angles, the IP fusions */
    double settle_s;                  /* s: each case's dynamic settle (0.1..60, default 1.5) */
    int nstarts;                      /* optimizer starts of the optimized case (1..256, default 6) */
    unsigned seed;                    /* the optimizer's seed (default 1) */
    int nfree;                        /* optimize_muscles (default FPL FPB APB AdPo AdPt EPL) */
    int free_muscle[MUS_COUNT];       /* enum hs_muscle */
};

int exp_lateral_pinch_read(const struct exp_inputs *in, struct exp_lateral_pinch_spec *spec, struct hs_error *err);
int exp_lateral_pinch_run(const struct exp_lateral_pinch_spec *spec, const struct run_ctx *rc, struct hs_error *err);

#endif
