/* padseries.h: two finger pads compressed by one contact, in series (docs/model.md, "Finger pads",
 * "Two pads in series"). Pure functions: no ODE, no globals, no I/O.
 *
 * When the thumb presses on the index, both pads are soft: one contact depth d (the overlap of the
 * two undeformed surfaces) is shared, d = d_A + d_B, and both carry the same force F. Each branch of
 * the pad law (pad.h) is an exponential a e^(b d) for d > 0, and a pad at d = 0 carries any force in
 * [0, a] (the law's step at first contact, seen as the vertical segment of its graph). Inverting,
 * d_i(F) = max(0, ln(F / a_i) / b_i), and the composite branch is the inverse of d_A(F) + d_B(F):
 *   both pads compressed (F >= max(a_A, a_B)):
 *     ln F = (d + ln(a_A)/b_A + ln(a_B)/b_B) / (1/b_A + 1/b_B),  i.e. F = a_c e^(b_c d),
 *     1/b_c = 1/b_A + 1/b_B (compliances add), a_c = a_A^(b_c/b_A) a_B^(b_c/b_B);
 *   only the pad with the smaller a compressed (a_min < F < a_max): F = a_min e^(b_min d), up to
 *     d* = ln(a_max/a_min)/b_min, where the two forms meet (the composite is continuous).
 * The loading branch of the composite is the series of the two loading branches (both pads press in
 * together: g = +1 in each), the unloading branch that of the unloading branches; the composite law
 * is then written in the single pad's form, f1 = (f_l,c + f_u,c)/2, f2 = (f_l,c - f_u,c)/2, times
 * g of the contact's total rate, so that it enters the step exactly as one pad does (ratestep.h).
 * Exact on both branches; between them (the rate term's transition, |rate| < 1 cm/s) it assumes the
 * two pads pass from loading to unloading together, where in truth the stiffer pad's share of the
 * rate differs; the pads' rate laws are the same (r = 0.1, pads.tsv), which makes that difference
 * small, and it vanishes at rest and on either branch. */
#ifndef HANDSIM_PADSERIES_H
#define HANDSIM_PADSERIES_H

#include "pad.h"

/* One branch of two exponentials a e^(b d) in series at total depth d (m): the force (N), its slope
 * dF/dd (N/m; the one-sided slope from above at the kink d*), and pad A's share of the depth (m).
 * All zero for d <= 0. */
struct series_branch {
    double force_N, dF_dd_N_per_m, depth_a_m;
};
struct series_branch pad_series_branch(double a_A_N, double b_A_per_m, double a_B_N, double b_B_per_m, double depth_m);

/* The composite law's depth-dependent parts at total depth d (pad.h's pad_split, with f2 held at zero
 * where the composite branches cross, as a single pad's). Evaluate the force at a rate with
 * pad_force_split(a, &split, rate): the rate law is pad A's, equal to B's for every pad in pads.tsv.
 * *depth_a_m (if not NULL): pad A's share of d on the loading branch (B's is d minus it). */
struct pad_split pad_series_split(const struct pad_params *a, const struct pad_params *b, double depth_m,
                                  double *depth_a_m);

#endif
