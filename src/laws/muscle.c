/* muscle.c: Hill-type muscle-tendon units, as specified in muscle.h.
 *
 * Equations (docs/model.md, "Muscle-tendon units", items 1-8; seed paper's muscle model):
 *   activation   dA/dt = (alpha - A)/tau                       (item 1, tau = 1/p = 33 ms)
 *   contractile  F_m = A Km x_m (1 + C dx_m/dt),  Km = F0 b T_F  (item 2)
 *   tendon       F_t = Kt x_t,  Kt = F0/(strain L_ts)           (item 3; strain 3.3%, Zajac 1989 / SIMM)
 *   path         e = x_m + x_t                                  (items 4-5, lengths beyond slack)
 *   calibration  e0 = F_iso (1/Km + 1/Kt)                       (item 6)
 *
 * Time discretisation (item 8): backward Euler in the muscle stretch x_m. With q = A Km, c = C/dt
 * and x0 = x_m at the previous step, F_t = F_m reads
 *     Kt (e - x) = q x (1 + c (x - x0))   <=>   q c x^2 + B x - Kt e = 0,  B = q + Kt - q c x0.
 * For e > 0 the product of the roots, -Kt e/(q c), is negative: exactly one root is positive.
 * Evaluating the quadratic at x = e gives q e s with s = 1 + c (e - x0), the velocity factor the
 * muscle would have if the tendon went slack. So the root lies in (0, e), i.e. the force is
 * positive, exactly when s > 0; otherwise the muscle shortens too fast to pull and the unit is
 * slack (F = 0, x_m = e). That is the whole no-pushing rule; no clamping after the fact.
 *
 * Rounding: x and F are each taken from a form without cancellation. x uses
 * 2 Kt e / (B + sqrt(D)) when B >= 0 and (sqrt(D) - B)/(2 q c) when B < 0 (then q c > 0), with
 * D = B^2 + 4 q c Kt e a sum of non-negative terms. F does not use Kt (e - x), which cancels when
 * A -> 0 (x -> e); substituting x = e - y gives q c y^2 - B' y + q e s = 0 for the tendon
 * stretch y, B' = Kt + q (s + c e) > 0, with the same discriminant, whence
 *     F = Kt y = 2 Kt q e s / (B' + sqrt(D)),
 * a product and sum of positive terms. C = 0 (or dt <= 0) gives c = 0 and both forms reduce to the
 * static F = K e exactly.
 *
 * Stiffness: implicit differentiation of the quadratic at fixed x0 gives dx/de = Kt/(Kt + q w),
 * w = 1 + c (2x - x0) > 0, so dF/de = Kt (1 - dx/de) = Kt q w / (Kt + q w). */
#include "muscle.h"
#include <math.h>

static int positive_finite(double v) { return isfinite(v) && v > 0.0; }

int muscle_params_derive(struct muscle_params *p)
{
    /* a only sets L_ms, which the excess-length formulation never needs; it must still be a
     * number. C = 0 is allowed (no force-velocity effect); a negative C would make shortening
     * raise the force. */
    if (!p || !positive_finite(p->F0_N) || !positive_finite(p->Fiso_N) || !isfinite(p->a_per_s) ||
        !positive_finite(p->b_per_m_s) || !isfinite(p->C_s_per_m) || p->C_s_per_m < 0.0 ||
        !positive_finite(p->firing_period_s) || !positive_finite(p->tendon_slack_m) ||
        !positive_finite(p->tendon_strain) || !positive_finite(p->activation_tau_s))
        return -1;
    double Km = p->F0_N * p->b_per_m_s * p->firing_period_s;
    double Kt = p->F0_N / (p->tendon_strain * p->tendon_slack_m);
    double e0 = p->Fiso_N * (1.0 / Km + 1.0 / Kt);
    if (!positive_finite(Km) || !positive_finite(Kt) || !positive_finite(e0)) return -1;
    p->Km_N_per_m = Km;
    p->Kt_N_per_m = Kt;
    p->e0_m = e0;
    return 0;
}

double muscle_activation_step(double A, double alpha, double tau_s, double dt_s)
{
    if (!(tau_s > 0.0)) return alpha; /* no lag: the activation follows its input */
    if (!(dt_s > 0.0)) return A;
    /* A + (alpha - A)(1 - exp(-dt/tau)); expm1 keeps the increment accurate for dt << tau */
    return A + (alpha - A) * -expm1(-dt_s / tau_s);
}

struct muscle_eval muscle_step(const struct muscle_params *p, double A, double e_m, double xm_prev_m, double dt_s)
{
    struct muscle_eval r = {0.0, e_m, 0.0, 0.0};
    double c = (dt_s > 0.0) ? p->C_s_per_m / dt_s : 0.0;
    if (dt_s > 0.0) r.vm_m_per_s = (e_m - xm_prev_m) / dt_s; /* the slack-unit velocity */
    double q = A * p->Km_N_per_m;
    double Kt = p->Kt_N_per_m;
    double s = 1.0 + c * (e_m - xm_prev_m);
    if (!(A > 0.0) || !(e_m > 0.0) || !(s > 0.0)) return r; /* no pushing: slack unit */

    double qc = q * c;
    double B = q + Kt - qc * xm_prev_m;
    double D = B * B + 4.0 * qc * Kt * e_m;
    double sq = sqrt(D);
    double x = (B >= 0.0) ? 2.0 * Kt * e_m / (B + sq) : (sq - B) / (2.0 * qc);
    double Bp = Kt + q * (s + c * e_m);
    double F = 2.0 * Kt * q * e_m * s / (Bp + sq);
    double w = 1.0 + c * (2.0 * x - xm_prev_m);

    r.force_N = F;
    r.xm_m = x;
    r.vm_m_per_s = (dt_s > 0.0) ? (x - xm_prev_m) / dt_s : 0.0;
    r.dF_de_N_per_m = Kt * q * w / (Kt + q * w);
    return r;
}

double muscle_force_static(const struct muscle_params *p, double A, double e_m, double *dF_de)
{
    double K = 0.0;
    if (A > 0.0 && e_m > 0.0) {
        double q = A * p->Km_N_per_m;
        K = q * p->Kt_N_per_m / (q + p->Kt_N_per_m);
    }
    if (dF_de) *dF_de = K;
    return K * (e_m > 0.0 ? e_m : 0.0);
}

double muscle_xm_static(const struct muscle_params *p, double A, double e_m)
{
    /* x_m = F/(A Km) = Kt e/(A Km + Kt): the form that stays finite at A = 0 (x_m = e, the muscle
     * takes all the length while the tendon is slack); e <= 0 leaves the tendon slack too. */
    if (!(A > 0.0) || !(e_m > 0.0)) return e_m;
    return p->Kt_N_per_m * e_m / (A * p->Km_N_per_m + p->Kt_N_per_m);
}
