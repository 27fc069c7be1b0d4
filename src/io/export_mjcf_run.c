/* export_mjcf_run.c: what a real handsim run of the case adds to the MJCF (export_run, filled by
 * cmd_export.c through the study layer): the keyframes start and hold, the comment's record of the
 * passive fit and the pads, and the activation schedule as a CSV beside the XML.
 *
 * Keyframes hold MuJoCo's whole state: qpos (the 8 DoFs in the order their bodies are written, thumb
 * then index, then the free object's x, y slides and yaw relative to its start), qvel in the same
 * order, act (the 15 activations, actuator order) and ctrl (the neural inputs in force). The schedule
 * CSV has one row per knot: from t_s on, each unit's neural input, linear between rows and held after
 * the last (the knots are the run's inputs at every step with the rows that lie on the line through
 * their neighbours dropped, so that a piecewise linear schedule is its corners). */
#include "export_internal.h"
#include "kin.h"
#include "path.h"
#include <math.h>
#include <string.h>

#define N(v) export_num(v)

double export_operating_activation(const struct export_run *run, int u)
{
    if (run && run->have_hold && run->hold.act[u] > 0.01) return fmin(1, run->hold.act[u]);
    if (run && run->have_range && run->act_max[u] > 0.01) return fmin(1, run->act_max[u]);
    return 1;
}

double export_operating_excess(const struct hand_model *m, const struct export_run *run, int u)
{
    double q[DOF_COUNT] = {0};
    if (run && run->have_hold) memcpy(q, run->hold.q_rad, sizeof q);
    else if (run && run->have_range) memcpy(q, run->q_at_act_max_rad[u], sizeof q);
    struct hand_pose p;
    static _Thread_local struct path_eval pe;
    kin_forward(m, q, &p);
    path_evaluate(m, &p, q, &pe);
    return pe.e_m[u];
}

void mjcf_comment_passive(FILE *f, const struct hand_model *m, const struct export_passive_fit fit[DOF_COUNT],
                          int ranged, int anchored)
{
    fprintf(f,
            "     Passive joint moments: handsim's mean branch fitted by joint stiffness and springref (least\n"
            "     squares on a 0.25 deg grid over %s%s);\n"
            "     damping = the law's viscous B; the loop term (M_l - M_u)/2 g(omega) as joint frictionloss, %s.\n"
            "     Errors are |fit - mean branch| over the range; loop = the largest |H| there (docs/export.md).\n"
            "       DoF        range (deg)      stiffness (N m/rad)  springref (deg)  max error (N m)  rms (N m)  "
            "max |M| (N m)  loop (N m)  frictionloss (N m)\n",
            ranged ? "the angles the run visits and the rest angle"
                   : "the rest angle +- 20 deg within the range of motion",
            anchored ? ",\n     the line through the law's value at the hold angle" : "",
            anchored ? "|H| at the hold angle" : "the mean |H| over the range");
    for (int d = 0; d < DOF_COUNT; d++) {
        const struct export_passive_fit *p = &fit[d];
        fprintf(f, "       %-9s %6.1f to %6.1f   %-20.4g %-16.2f %-16.3g %-10.3g %-14.3g %-11.3g %.3g\n",
                hs_dof_name[d], p->lo_rad / HS_DEG, p->hi_rad / HS_DEG, p->k_Nm_per_rad, p->ref_rad / HS_DEG,
                p->max_err_Nm, p->rms_err_Nm, p->max_moment_Nm, p->max_loop_Nm, p->frictionloss_Nm);
    }
    (void)m;
}

void mjcf_comment_run(FILE *f, const struct environment *env, const struct export_run *run)
{
    if (!run || (!run->have_start && !run->have_hold && !run->nsched)) {
        fprintf(f, "     No run of a case was given: no start or hold keyframe, no schedule; the capsules have the\n"
                   "     segments' radii and the actuators handsim's stiffness at full activation.\n");
        return;
    }
    if (run->have_start)
        fprintf(f, "     Keyframe start: the case's initial state (t = 0, the hand at its static start%s).\n",
                env && env->kind == ENV_FREE_CYLINDER ? ", the object where it stands" : "");
    if (run->have_hold) {
        fprintf(f,
                "     Keyframe hold: handsim's state at t = %.3f s, the start of the hold phase (the object at rest\n"
                "     from then on); handsim's grip there %.4g N (index segments' normal force on the object).\n"
                "     Pads: each touching capsule is the segment's radius less handsim's pad depth at the hold\n"
                "     (mm):",
                run->hold.t_s, run->hold.grip_N);
        for (int p = 0; p < PAD_COUNT; p++)
            if (run->hold.pad_normal_N[p] > 0)
                fprintf(f, " %s %.3f at %.3g N;", hs_pad_name[p], 1000 * run->hold.pad_depth_m[p],
                        run->hold.pad_normal_N[p]);
        fprintf(f,
                "\n     so that with MuJoCo's stiff contact the object is met where handsim's pad law balances it.\n");
    }
    if (run->schedule_file[0])
        fprintf(
            f,
            "     Activation schedule: %s beside this file (time_s, then each actuator's ctrl from then on, linear\n"
            "     between rows). Apply it before every mj_step: ctrl[u] = the row interpolated at d->time\n"
            "     (docs/export.md, \"Replaying a schedule\", has the loop in C and in Python).\n",
            run->schedule_file);
}

static void key_line(FILE *f, const char *name, const struct export_state *st, const struct environment *env)
{
    const int free_obj = env && env->kind == ENV_FREE_CYLINDER;
    fprintf(f, "    <key name=\"%s\" time=\"%s\"\n         qpos=\"", name, N(st->t_s));
    for (int d = 0; d < DOF_COUNT; d++) fprintf(f, "%s%s", d ? " " : "", N(st->q_rad[d]));
    if (free_obj)
        fprintf(f, " %s %s %s", N(st->obj_centre_m[0] - env->centre_m[0]), N(st->obj_centre_m[1] - env->centre_m[1]),
                N(st->obj_yaw_rad));
    fprintf(f, "\"\n         qvel=\"");
    for (int d = 0; d < DOF_COUNT; d++) fprintf(f, "%s%s", d ? " " : "", N(st->qd_rad_s[d]));
    if (free_obj) fprintf(f, " %s %s %s", N(st->obj_vel_m_s[0]), N(st->obj_vel_m_s[1]), N(st->obj_omega_rad_s));
    fprintf(f, "\"\n         act=\"");
    for (int u = 0; u < MUS_COUNT; u++) fprintf(f, "%s%s", u ? " " : "", N(st->act[u]));
    fprintf(f, "\"\n         ctrl=\"");
    for (int u = 0; u < MUS_COUNT; u++) fprintf(f, "%s%s", u ? " " : "", N(st->alpha[u]));
    fprintf(f, "\"/>\n");
}

void mjcf_keyframes(FILE *f, const struct hand_model *m, const struct environment *env, const struct export_run *run)
{
    int nfused = 0;
    for (int d = 0; d < DOF_COUNT; d++) nfused += m->fused[d] != 0;
    int start = run && run->have_start, hold = run && run->have_hold;
    if (!nfused && !start && !hold) return;
    fprintf(f, "  <keyframe>\n");
    if (nfused) {
        /* a start at the fused angles (MuJoCo starts at 0, where the equality would first have to pull the
         * joint): the DoFs in the order their bodies are written, thumb then index, then the object's */
        fprintf(f, "    <key name=\"fused\" qpos=\"");
        for (int d = 0; d < DOF_COUNT; d++) fprintf(f, "%s%s", d ? " " : "", N(m->fused[d] ? m->fused_rad[d] : 0));
        if (env && env->kind == ENV_FREE_CYLINDER) fprintf(f, " 0 0 0");
        fprintf(f, "\"/>\n");
    }
    if (start) key_line(f, "start", &run->start, env);
    if (hold) key_line(f, "hold", &run->hold, env);
    fprintf(f, "  </keyframe>\n");
}

int export_schedule_csv(FILE *f, const struct export_run *run, const char *source, struct hs_error *err)
{
    fprintf(f,
            "%s of %s: neural input (MuJoCo ctrl) of every actuator from time_s on, linear between rows,\n"
            "# held after the last; docs/export.md, \"Replaying a schedule\"\ntime_s",
            EXPORT_CSV_SIGNATURE, source);
    for (int u = 0; u < MUS_COUNT; u++) fprintf(f, ",%s", hs_muscle_abbr[u]);
    fprintf(f, "\n");
    for (int i = 0; i < run->nsched; i++) {
        fprintf(f, "%s", N(run->sched_t_s[i]));
        for (int u = 0; u < MUS_COUNT; u++) fprintf(f, ",%s", N(run->sched_alpha[i][u]));
        fprintf(f, "\n");
    }
    if (ferror(f)) return hs_fail(err, HS_EINTERNAL, "", 0, "", "write failed");
    return HS_OK;
}

int export_osim_controls(FILE *f, const struct export_run *run, const char *source, struct hs_error *err)
{
    /* OpenSim's Storage text: a name line, the header keys, endheader, the column labels, the rows */
    fprintf(f, "%s of %s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=no\nendheader\ntime", EXPORT_STO_SIGNATURE,
            source, run->nsched, MUS_COUNT + 1);
    for (int u = 0; u < MUS_COUNT; u++) fprintf(f, "\t%s", hs_muscle_abbr[u]);
    fprintf(f, "\n");
    for (int i = 0; i < run->nsched; i++) {
        fprintf(f, "%s", N(run->sched_t_s[i]));
        for (int u = 0; u < MUS_COUNT; u++) fprintf(f, "\t%s", N(run->sched_alpha[i][u]));
        fprintf(f, "\n");
    }
    if (ferror(f)) return hs_fail(err, HS_EINTERNAL, "", 0, "", "write failed");
    return HS_OK;
}
