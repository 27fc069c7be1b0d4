/* exp_pinch_scale.c: effort = "strongest_held" of key and tip pinch (exp_pinch.h, pinch_strongest_held). A clinic
 * records a pinch as the strongest effort the patient holds on the gauge. A patient with an FNS hand makes an
 * effort through the stimulator's command, which scales the whole programmed pattern (the thumb's muscles and the
 * index's holders together) from nothing to what each muscle reaches (the hand's activation caps); so a named
 * pattern's reading is taken at the strongest command c whose hold the index holds (index_stable). The
 * examiner seats the gauge against the index where the patient's hold keeps it at that effort: the meter is
 * placed, for each command tried, at the index's static rest under that command's index hold (pinch_place with
 * index_start = "rest"), the thumb opened to the meter's thickness. The commands: from the full command down a grid
 * of PN_EFFORT_GRID levels to the first that holds, then one halfway step above it (taken when it holds too), as
 * a patient's effort rises until the index would give way. What it does not do: a narrow window of held commands
 * between two levels can be missed (the case then reads a lower command's hold, or none); a lower command's hold
 * is not tried once a higher one holds, though it can read more where the reading does not rise with the command;
 * and the command scales every muscle alike, as a one-channel stimulator does, not the muscles one by one (that
 * is the optimized case). */
#include "exp_pinch.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

void pinch_scaled(const struct exp_pinch_spec *sp, const double act[MUS_COUNT], double c, double act_out[MUS_COUNT],
                  struct exp_pinch_spec *out)
{
    *out = *sp;
    for (int u = 0; u < MUS_COUNT; u++) {
        act_out[u] = c * model_activation(sp->m, u, act[u]);
        out->hold_act[u] = c * model_activation(sp->m, u, sp->hold_act[u]);
    }
    out->index_rest = 1;
}

/* One command's hold, quiet: its verdict and end, counted in out->holds (and out->stops when it gave no reading). */
static int try_command(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const double act[MUS_COUNT],
                       int fused, double fusion_rad, double c, struct exp_pinch_spec *at, struct pinch_found *out,
                       struct pinch_verdict *v, struct pinch_end *end, struct hs_error *err)
{
    double a[MUS_COUNT];
    pinch_scaled(sp, act, c, a, at);
    out->holds++;
    int r = pinch_hold(rc, at, "effort", a, fused, fusion_rad, 0, v, end, err);
    if (!r && (!v->placed || v->stopped)) out->stops++;
    return r;
}

/* keep command c's hold as the one read */
static void keep(struct pinch_found *out, double c, const struct pinch_verdict *v, const struct pinch_end *end)
{
    out->scale = c, out->have_end = 1, out->verdict = *v, out->end = *end;
}

int pinch_strongest_held(const struct run_ctx *rc, const struct exp_pinch_spec *sp, const double act[MUS_COUNT],
                         int fused, double fusion_rad, struct pinch_found *out, struct hs_error *err)
{
    struct exp_pinch_spec *at = malloc(sizeof *at);
    struct pinch_end *end = malloc(sizeof *end);
    int r = at && end ? HS_OK : hs_fail(err, HS_EINTERNAL, "", 0, "", "out of memory for the effort's search");
    const double step = 1.0 / PN_EFFORT_GRID;
    struct pinch_verdict v;
    int held = 0;
    out->scale = 1, out->holds = out->stops = out->have_end = 0;
    /* the grid from the full command down (1, 1 - step, ..., step), to the first the index holds; until one holds,
     * the strongest command that computed is kept (reported, not stable, when none holds) */
    for (int j = PN_EFFORT_GRID; j >= 1 && !r && !held; j--) {
        const double c = j * step;
        r = try_command(rc, sp, act, fused, fusion_rad, c, at, out, &v, end, err);
        const int computed = !r && v.placed && !v.stopped;
        held = computed && v.stable;
        if (computed && (held || !out->have_end)) keep(out, c, &v, end);
    }
    /* halfway toward the next level above it, where the reading is higher if the index still holds */
    if (!r && held && out->scale < 1 - 1e-9) {
        const double c = out->scale + step / 2;
        r = try_command(rc, sp, act, fused, fusion_rad, c, at, out, &v, end, err);
        if (!r && v.placed && !v.stopped && v.stable) keep(out, c, &v, end);
    }
    free(at), free(end);
    return r;
}
