/* path.h: muscle-tendon paths. For every unit, its excess length e (muscle.h) and its moment
 * arms r_i = -dL_mt/dtheta_i at the current posture.
 *
 * Constant-arm units (docs/model.md, "Muscle-tendon units", with the minus sign so that flexing shortens a flexor):
 *     e(theta) = e0 - sum_i r_i theta_i.
 * Geometric units (AdPo, AdPt, DI1t): a straight line from origin to insertion,
 *     L(theta) = |p_ins - p_org|,  e(theta) = e0 + L(theta) - L(0),
 *     r_i = -u . (dp_ins/dtheta_i - dp_org/dtheta_i),  u = (p_ins - p_org)/L,
 *     dp/dtheta_i = axis_i x (p - c_i) for each DoF that moves the point's body.
 * The joint moment of a unit is r_i F at every DoF: for the geometric units this is the moment of
 * the line force applied at the two attachment points, by virtual work. */
#ifndef HANDSIM_PATH_H
#define HANDSIM_PATH_H

#include "kin.h"
#include "model.h"

struct path_eval {
    double e_m[MUS_COUNT];            /* excess length */
    double r_m[MUS_COUNT][DOF_COUNT]; /* moment arms at this posture */
    double ends_m[MUS_COUNT][2][3];   /* line of action of a geometric unit: origin and insertion
                                                points (unset for the others: the renderer draws their
                                                nominal paths itself, render/snapfill.c) */
};

/* Line length of a geometric unit at pose p (m). */
double path_line_length(const struct hand_model *m, const struct hand_pose *p, enum hs_muscle u);

void path_evaluate(const struct hand_model *m, const struct hand_pose *p, const double q_rad[DOF_COUNT],
                   struct path_eval *out);

#endif
