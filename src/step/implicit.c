/* implicit.c: the joint-space implicit solve (see implicit.h for the equations). */
#include "implicit.h"
#include "linalg.h"
#include <math.h>
#include <string.h>

#define NU IMPLICIT_NU

/* The DoFs that move each segment, listed once per implicit_prepare: the Jacobians below visit only
 * those columns (the others are zero). They are the range kin_dof_first..kin_dof_end (kin.h), ascending,
 * so the list is filled from it rather than by asking kin_dof_moves of every pair. */
struct seg_dofs {
    int n[SEG_COUNT], dof[SEG_COUNT][DOF_COUNT];
};

static void seg_dofs_list(struct seg_dofs *sd)
{
    for (int s = 0; s < SEG_COUNT; s++) {
        const int first = kin_dof_first((enum hs_segment)s), end = kin_dof_end((enum hs_segment)s);
        sd->n[s] = end - first;
        for (int d = first; d < end; d++) sd->dof[s][d - first] = d;
    }
}

/* Velocity Jacobian (3 x NU, row-major) of a world point x on segment s, relative to the object
 * when nobj (its point at x moves with v + w_z z x (x - c)): written on the DoFs that move s and on the
 * object's nobj columns only (the caller reads nothing else, or clears J first). */
static void point_jacobian(const struct hand_pose *p, const struct seg_dofs *sd, int s, const double x[3],
                           const double *obj_c, const double *obj_axis, int nobj, double J[3][NU])
{
    for (int k = 0; k < sd->n[s]; k++) {
        const int d = sd->dof[s][k];
        const double *a = p->axis[d], *c = p->centre_m[d];
        double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
        J[0][d] = a[1] * r[2] - a[2] * r[1];
        J[1][d] = a[2] * r[0] - a[0] * r[2];
        J[2][d] = a[0] * r[1] - a[1] * r[0];
    }
    if (nobj == 1) { /* the meter: minus its velocity along its axis */
        for (int i = 0; i < 3; i++) J[i][DOF_COUNT] = -obj_axis[i];
    } else if (nobj) { /* minus the object's point velocity */
        double rx = x[0] - obj_c[0], ry = x[1] - obj_c[1];
        J[0][DOF_COUNT] = -1, J[1][DOF_COUNT] = 0, J[2][DOF_COUNT] = 0;
        J[0][DOF_COUNT + 1] = 0, J[1][DOF_COUNT + 1] = -1, J[2][DOF_COUNT + 1] = 0;
        J[0][DOF_COUNT + 2] = ry, J[1][DOF_COUNT + 2] = -rx, J[2][DOF_COUNT + 2] = 0; /* -(z x r) = (r_y, -r_x, 0) */
    }
}

/* The velocity Jacobian of a world point x on segment s on the DoFs that move it only: column k is
 * DoF sd->dof[s][k]'s axis x (x - its centre), as point_jacobian's column of that DoF. */
static void point_jacobian_dofs(const struct hand_pose *p, const struct seg_dofs *sd, int s, const double x[3],
                                double J[3][DOF_COUNT])
{
    for (int k = 0; k < sd->n[s]; k++) {
        const int d = sd->dof[s][k];
        const double *a = p->axis[d], *c = p->centre_m[d];
        double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
        J[0][k] = a[1] * r[2] - a[2] * r[1];
        J[1][k] = a[2] * r[0] - a[0] * r[2];
        J[2][k] = a[0] * r[1] - a[1] * r[0];
    }
}

/* The DoF axes' dot products a_x . a_y within each digit (x, y of one digit, y <= x): the angular part of H
 * below takes them for every segment the two DoFs move. */
static void axis_gram(const struct hand_pose *p, double gram[DOF_COUNT][DOF_COUNT])
{
    for (int x = 0; x < DOF_COUNT; x++)
        for (int y = x / DOFS_PER_DIGIT * DOFS_PER_DIGIT; y <= x; y++) {
            const double *a = p->axis[x], *b = p->axis[y];
            gram[x][y] = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        }
}

/* H += m Jv^T Jv + Jw^T I Jw for one segment, on the DoFs that move it (at most the digit's four), the lower
 * triangle only (implicit_prepare mirrors it). Jw's column x is DoF x's axis a_x, and the segment is a solid
 * of revolution about its long axis e (R's first column: local x): its world inertia about the centre of mass
 * is I = It 1 + (Ia - It) e e^T, so that Jw_x^T I Jw_y = It (a_x . a_y) + (Ia - It)(e . a_x)(e . a_y), without
 * forming R diag(Ia, It, It) R^T. */
static void add_segment_mass(const struct hand_model *m, const struct hand_pose *p, const struct seg_dofs *sd, int s,
                             const double gram[DOF_COUNT][DOF_COUNT], double H[NU][NU])
{
    const struct segment_geom *g = &m->seg[s];
    const int nd = sd->n[s], f = sd->dof[s][0]; /* the DoFs f..f + nd (a range, seg_dofs_list) */
    double com[3], Jv[3][DOF_COUNT];            /* Jv: the columns of DoFs f..f + nd */
    kin_com(m, p, (enum hs_segment)s, com);
    point_jacobian_dofs(p, sd, s, com, Jv);
    const double *R = p->seg[s].R, mass = g->mass_kg, It = g->inertia_trans_kg_m2;
    const double dI = g->inertia_axial_kg_m2 - It;
    double ea[DOF_COUNT], dea[DOF_COUNT]; /* e . a_x and (Ia - It) e . a_x */
    for (int k = 0; k < nd; k++) {
        const double *a = p->axis[f + k];
        ea[k] = R[0] * a[0] + R[3] * a[1] + R[6] * a[2];
        dea[k] = dI * ea[k];
    }
    for (int x = 0; x < nd; x++) {
        double *Hx = &H[f + x][f];
        const double *gx = &gram[f + x][f], vx0 = Jv[0][x], vx1 = Jv[1][x], vx2 = Jv[2][x], dx = dea[x];
        for (int y = 0; y <= x; y++)
            Hx[y] += mass * (vx0 * Jv[0][y] + vx1 * Jv[1][y] + vx2 * Jv[2][y]) + It * gx[y] + dx * ea[y];
    }
}

static void tangents(const double n[3], double t1[3], double t2[3])
{
    double a[3] = {0, 0, 0};
    int small = fabs(n[0]) < fabs(n[1]) ? (fabs(n[0]) < fabs(n[2]) ? 0 : 2) : (fabs(n[1]) < fabs(n[2]) ? 1 : 2);
    a[small] = 1;
    t1[0] = n[1] * a[2] - n[2] * a[1], t1[1] = n[2] * a[0] - n[0] * a[2], t1[2] = n[0] * a[1] - n[1] * a[0];
    double l = sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (int i = 0; i < 3; i++) t1[i] /= l;
    t2[0] = n[1] * t1[2] - n[2] * t1[1], t2[1] = n[2] * t1[0] - n[0] * t1[2], t2[2] = n[0] * t1[1] - n[1] * t1[0];
}

int implicit_prepare(const struct hand_model *m, const struct hand_pose *p, const double qd[DOF_COUNT],
                     const double G_Nm[DOF_COUNT], const struct object_state *obj, const double *obj_axis,
                     double obj_mass_kg, double obj_radius_m, int nc, const struct implicit_contact *c,
                     struct implicit_system *sys)
{
    const int nobj = obj ? (obj_axis ? 1 : 3) : 0, n = DOF_COUNT + nobj;
    if (nc > IMPLICIT_MAX_CONTACTS) return -1;
    sys->n = n, sys->nc = nc;
    memset(sys->H, 0, sizeof sys->H);
    memset(sys->u, 0, sizeof sys->u);
    struct seg_dofs sd;
    seg_dofs_list(&sd);
    double gram[DOF_COUNT][DOF_COUNT];
    axis_gram(p, gram);
    for (int s = 0; s < SEG_COUNT; s++) add_segment_mass(m, p, &sd, s, (const double(*)[DOF_COUNT])gram, sys->H);
    for (int x = 0; x < DOF_COUNT; x++) /* H symmetric: the upper triangle of each digit's block from the lower */
        for (int y = x / DOFS_PER_DIGIT * DOFS_PER_DIGIT; y < x; y++) sys->H[y][x] = sys->H[x][y];
    if (nobj == 1) { /* the meter's slide: its mass, its velocity along the axis */
        sys->H[DOF_COUNT][DOF_COUNT] = obj_mass_kg;
        sys->u[DOF_COUNT] = obj->vel_m_s[0] * obj_axis[0] + obj->vel_m_s[1] * obj_axis[1] +
                            obj->vel_m_s[2] * obj_axis[2];
    } else if (nobj) {
        sys->H[DOF_COUNT][DOF_COUNT] = sys->H[DOF_COUNT + 1][DOF_COUNT + 1] = obj_mass_kg;
        sys->H[DOF_COUNT + 2][DOF_COUNT + 2] = 0.5 * obj_mass_kg * obj_radius_m * obj_radius_m;
        sys->u[DOF_COUNT] = obj->vel_m_s[0], sys->u[DOF_COUNT + 1] = obj->vel_m_s[1];
        sys->u[DOF_COUNT + 2] = obj->omega_rad_s[2];
    }
    memcpy(sys->u, qd, sizeof(double) * DOF_COUNT);
    memcpy(sys->G, G_Nm, sizeof sys->G); /* the caller's, from kin_gravity_moments at this pose */
    /* each row's non-zeros of H, from hfirst to hlast (the digits' blocks and the object's diagonal): the
     * products below skip the exact zeros outside, which add nothing */
    for (int i = 0; i < n; i++) sys->hfirst[i] = sys->hlast[i] = i;
    /* a segment couples every pair of the DoFs that move it, and the distal segment is moved by all of its
     * digit's (kin.h's ranges, which every other segment's lies in): each DoF couples with its digit's */
    static const enum hs_segment distal[DIGIT_COUNT] = {SEG_THUMB_DP, SEG_INDEX_DP};
    for (int g = 0; g < DIGIT_COUNT; g++)
        for (int a = kin_dof_first(distal[g]); a < kin_dof_end(distal[g]); a++)
            sys->hfirst[a] = kin_dof_first(distal[g]), sys->hlast[a] = kin_dof_end(distal[g]) - 1;
    for (int i = 0; i < n; i++) {
        sys->Hu[i] = 0;
        for (int j = sys->hfirst[i]; j <= sys->hlast[i]; j++) sys->Hu[i] += sys->H[i][j] * sys->u[j];
    }
    /* contact Jacobians: normal row and two tangent rows each */
    for (int k = 0; k < nc; k++) {
        double J[3][NU], *t1 = sys->t1[k], *t2 = sys->t2[k];
        if (c[k].other_seg >= 0) {
            /* between the digits: the segment's point velocity relative to the other segment's at the same
             * place, J = J_seg(x) - J_other(x); the object's velocities do not enter */
            double Jo[3][NU];
            memset(J, 0, sizeof J), memset(Jo, 0, sizeof Jo); /* each is read on the other's columns too */
            point_jacobian(p, &sd, c[k].seg, c[k].point_m, NULL, NULL, 0, J);
            point_jacobian(p, &sd, c[k].other_seg, c[k].point_m, NULL, NULL, 0, Jo);
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < NU; j++) J[i][j] -= Jo[i][j];
        } else {
            point_jacobian(p, &sd, c[k].seg, c[k].point_m, nobj ? obj->centre_m : NULL, obj_axis, nobj, J);
        }
        tangents(c[k].normal, t1, t2);
        memcpy(sys->normal[k], c[k].normal, sizeof sys->normal[k]);
        /* the columns J can fill, ascending: the DoFs that move either segment (merged), the object's */
        int col[NU], ncol = 0;
        const int *da = sd.dof[c[k].seg], na = sd.n[c[k].seg];
        const int *db = c[k].other_seg >= 0 ? sd.dof[c[k].other_seg] : NULL, nb = db ? sd.n[c[k].other_seg] : 0;
        for (int x = 0, y = 0; x < na || y < nb;) {
            if (y == nb || (x < na && da[x] < db[y])) col[ncol++] = da[x++];
            else if (x == na || db[y] < da[x]) col[ncol++] = db[y++];
            else col[ncol++] = da[x++], y++;
        }
        if (c[k].other_seg < 0)
            for (int j = DOF_COUNT; j < n; j++) col[ncol++] = j;
        /* each contact's rows are non-zero only there: kept (and assembled) on the columns nz that are
         * not exact zeros; Jn and Jt hold nothing else */
        sys->nnz[k] = 0;
        for (int a = 0; a < ncol; a++) {
            const int j = col[a];
            /* penetration rate = -n . (relative velocity) */
            const double *nk = c[k].normal, J0 = J[0][j], J1 = J[1][j], J2 = J[2][j];
            const double jn = -(nk[0] * J0 + nk[1] * J1 + nk[2] * J2);
            const double jt0 = t1[0] * J0 + t1[1] * J1 + t1[2] * J2, jt1 = t2[0] * J0 + t2[1] * J1 + t2[2] * J2;
            sys->Jn[k][j] = jn, sys->Jt[k][0][j] = jt0, sys->Jt[k][1][j] = jt1;
            if (jn != 0 || jt0 != 0 || jt1 != 0) sys->nz[k][sys->nnz[k]++] = j;
        }
    }
    /* the envelope of every matrix implicit_solve assembles from this system: H's non-zeros and each
     * contact's columns (the diagonal terms and the locked rows' zeros stay inside it) */
    for (int i = 0; i < n; i++) sys->first[i] = sys->hfirst[i];
    for (int k = 0; k < nc; k++)
        for (int a = 0; a < sys->nnz[k]; a++) {
            int i = sys->nz[k][a], j0 = sys->nz[k][0]; /* nz ascending: its first is the row's reach */
            if (j0 < sys->first[i]) sys->first[i] = j0;
        }
    return 0;
}

/* The friction law's matrix D and offset in contact k's tangent basis (t1, t2). */
static void friction_matrix(const struct implicit_system *sys, int k, const struct implicit_contact *c, double D[2][2],
                            double off[2])
{
    /* d = the slip direction in the basis, each sum from 0 as a loop over i would take it */
    const double *dir = c->friction_dir, *t1 = sys->t1[k], *t2 = sys->t2[k];
    const double d0 = 0.0 + dir[0] * t1[0] + dir[1] * t1[1] + dir[2] * t1[2];
    const double d1 = 0.0 + dir[0] * t2[0] + dir[1] * t2[1] + dir[2] * t2[2];
    const double cc = c->friction_c_N_s_per_m, cd = c->friction_c_dir_N_s_per_m;
    D[0][0] = cc + cd * d0 * d0, D[0][1] = 0.0 + cd * d0 * d1;
    D[1][0] = 0.0 + cd * d1 * d0, D[1][1] = cc + cd * d1 * d1;
    off[0] = c->friction_off_N * d0, off[1] = c->friction_off_N * d1;
}

/* What the solve's u_new makes: the joint moments Q0 - K u_new, each contact's rate, normal force and
 * force vector (zero when dropped). */
static void solve_outputs(const struct implicit_system *sys, const double Q0[NU], const double K[NU],
                          const struct implicit_contact *c, const double (*D)[2][2], const double (*off)[2],
                          struct implicit_out *out)
{
    const int nc = sys->nc;
    for (int d = 0; d < DOF_COUNT; d++) out->joint_moment_Nm[d] = Q0[d] - K[d] * out->u_new[d];
    for (int k = 0; k < nc; k++) {
        double rate = 0, vt[2] = {0, 0};
        for (int a = 0; a < sys->nnz[k]; a++) {
            const int j = sys->nz[k][a];
            rate += sys->Jn[k][j] * out->u_new[j];
            vt[0] += sys->Jt[k][0][j] * out->u_new[j];
            vt[1] += sys->Jt[k][1][j] * out->u_new[j];
        }
        out->rate_m_per_s[k] = rate;
        out->normal_N[k] = 0;
        memset(out->force_N[k], 0, sizeof out->force_N[k]);
        if (!out->active[k]) continue;
        const double *t1 = sys->t1[k], *t2 = sys->t2[k], (*Dk)[2] = D[k], *offk = off[k];
        double ln = c[k].F0_N + c[k].k_N_s_per_m * rate;
        double ft0 = -(Dk[0][0] * vt[0] + Dk[0][1] * vt[1] + offk[0]),
               ft1 = -(Dk[1][0] * vt[0] + Dk[1][1] * vt[1] + offk[1]);
        out->normal_N[k] = ln;
        const double *nk = sys->normal[k];
        double *F = out->force_N[k];
        F[0] = ln * nk[0] + ft0 * t1[0] + ft1 * t2[0];
        F[1] = ln * nk[1] + ft0 * t1[1] + ft1 * t2[1];
        F[2] = ln * nk[2] + ft0 * t1[2] + ft1 * t2[2];
    }
}

int implicit_solve(const struct implicit_system *sys, const double Q0[IMPLICIT_NU], const double K[IMPLICIT_NU],
                   const int locked[DOF_COUNT], const struct implicit_contact *c, double dt, int active_set,
                   struct implicit_out *out)
{
    if (implicit_solve_velocity(sys, Q0, K, locked, c, dt, active_set, out) != 0) return -1;
    implicit_outputs(sys, Q0, K, c, out);
    return 0;
}

void implicit_outputs(const struct implicit_system *sys, const double Q0[IMPLICIT_NU], const double K[IMPLICIT_NU],
                      const struct implicit_contact *c, struct implicit_out *out)
{
    solve_outputs(sys, Q0, K, c, (const double(*)[2][2])out->friction_D, (const double(*)[2])out->friction_off_N, out);
}

int implicit_solve_velocity(const struct implicit_system *sys, const double Q0[IMPLICIT_NU],
                            const double K[IMPLICIT_NU], const int locked[DOF_COUNT], const struct implicit_contact *c,
                            double dt, int active_set, struct implicit_out *out)
{
    const int n = sys->n, nc = sys->nc;
    double(*D)[2][2] = out->friction_D, (*off)[2] = out->friction_off_N; /* each contact's friction law, once */
    for (int k = 0; k < nc; k++) {
        out->active[k] = 1;
        friction_matrix(sys, k, &c[k], D[k], off[k]);
    }
    for (int pass = 0; pass < 4; pass++) {
        double(*A)[NU] = out->L, rhs[NU];
        memcpy(A, sys->H, sizeof out->L);
        memcpy(rhs, sys->Hu, sizeof rhs);
        for (int d = 0; d < n; d++) A[d][d] += dt * K[d];
        for (int d = 0; d < DOF_COUNT; d++) rhs[d] += dt * (Q0[d] + sys->G[d]);
        for (int d = DOF_COUNT; d < n; d++) rhs[d] += dt * (Q0[d] + 0.0); /* the object's: no gravity moment */
        for (int k = 0; k < nc; k++) {
            if (!out->active[k]) continue;
            const double kn = dt * c[k].k_N_s_per_m;
            const double *Jn = sys->Jn[k], *Jt0 = sys->Jt[k][0], *Jt1 = sys->Jt[k][1];
            const double(*Dk)[2] = D[k], *offk = off[k];
            /* A += kn Jn Jn^T + dt Jt^T D Jt on the contact's non-zero columns, as
             * A_ij += a_i Jn_j + b_i Jt0_j + e_i Jt1_j with a = kn Jn, (b, e) = dt D^T (Jt0, Jt1);
             * the lower triangle only (j <= i; nz is ascending): the Cholesky factor reads nothing else */
            const int nnz = sys->nnz[k], *nz = sys->nz[k];
            for (int x = 0; x < nnz; x++) {
                int i = nz[x];
                double a = kn * Jn[i], b = dt * (Jt0[i] * Dk[0][0] + Jt1[i] * Dk[1][0]);
                double e = dt * (Jt0[i] * Dk[0][1] + Jt1[i] * Dk[1][1]);
                rhs[i] -= dt *
                          (Jn[i] * c[k].F0_N + Jt0[i] * offk[0] + Jt1[i] * offk[1]); /* b = -J_n^T F0 - J_t^T f_off */
                for (int y = 0; y <= x; y++) {
                    int j = nz[y];
                    A[i][j] += a * Jn[j] + b * Jt0[j] + e * Jt1[j];
                }
            }
        }
        /* locked DoFs: velocity held at zero */
        for (int d = 0; d < DOF_COUNT; d++) {
            if (!locked[d]) continue;
            for (int j = 0; j < n; j++) A[d][j] = A[j][d] = 0;
            A[d][d] = 1, rhs[d] = 0;
        }
        /* H is positive definite and the added terms semi-definite, locked rows are identity rows:
         * the system is symmetric positive definite */
        if (linalg_solve_spd_envelope(n, NU, &A[0][0], rhs, out->u_new, sys->first) != 0) return -1;
        int dropped = 0;
        for (int k = 0; k < nc && active_set; k++) {
            if (!out->active[k]) continue;
            double rate = 0; /* over the contact's non-zero columns: the others add exact zeros */
            for (int a = 0; a < sys->nnz[k]; a++) rate += sys->Jn[k][sys->nz[k][a]] * out->u_new[sys->nz[k][a]];
            if (c[k].F0_N + c[k].k_N_s_per_m * rate < 0) {
                out->active[k] = 0;
                dropped = 1;
            }
        }
        if (!dropped) break;
    }
    return 0;
}

void implicit_solve_chord(const struct implicit_system *sys, const double Q0[IMPLICIT_NU], const double K[IMPLICIT_NU],
                          const int locked[DOF_COUNT], const struct implicit_contact *c, double dt,
                          const double u_p[IMPLICIT_NU], const double *rate_m_per_s, const double (*v_t_m_per_s)[3],
                          struct implicit_out *out)
{
    const int n = sys->n, nc = sys->nc;
    double(*D)[2][2] = out->friction_D, (*off)[2] = out->friction_off_N, u[NU], r[NU], du[NU];
    memcpy(u, u_p, sizeof(double) * (size_t)n);
    for (int d = 0; d < DOF_COUNT; d++)
        if (locked[d]) u[d] = 0;
    /* r = b - A u = H (u0 - u) + dt (Q0 + G - K u) + dt sum_k (-J_n,k lambda_k + J_t,k^T f_t,k), the
     * contacts' linearised forces at u: lambda = F0 + k J_n u along the normal, f_t = -(D J_t u + f_off) */
    for (int i = 0; i < n; i++) {
        double Hu = 0;
        for (int j = sys->hfirst[i]; j <= sys->hlast[i]; j++) Hu += sys->H[i][j] * u[j];
        r[i] = sys->Hu[i] - Hu + dt * (Q0[i] + (i < DOF_COUNT ? sys->G[i] : 0) - K[i] * u[i]);
    }
    for (int k = 0; k < nc; k++) {
        out->active[k] = 1;
        friction_matrix(sys, k, &c[k], D[k], off[k]);
        const int nnz = sys->nnz[k], *nz = sys->nz[k];
        const double *Jn = sys->Jn[k], *Jt0 = sys->Jt[k][0], *Jt1 = sys->Jt[k][1];
        /* J_n u_p and J_t u_p, the latter from the world tangential velocity in the contact's basis */
        const double *v = v_t_m_per_s[k], *t1 = sys->t1[k], *t2 = sys->t2[k], rate = rate_m_per_s[k];
        const double vt0 = v[0] * t1[0] + v[1] * t1[1] + v[2] * t1[2], vt1 = v[0] * t2[0] + v[1] * t2[1] + v[2] * t2[2];
        const double ln = c[k].F0_N + c[k].k_N_s_per_m * rate;
        const double ft0 = -(D[k][0][0] * vt0 + D[k][0][1] * vt1 + off[k][0]);
        const double ft1 = -(D[k][1][0] * vt0 + D[k][1][1] * vt1 + off[k][1]);
        for (int a = 0; a < nnz; a++) {
            const int i = nz[a];
            r[i] += dt * (-Jn[i] * ln + Jt0[i] * ft0 + Jt1[i] * ft1);
        }
    }
    for (int d = 0; d < DOF_COUNT; d++)
        if (locked[d]) r[d] = 0; /* the locked rows are identity rows of the factored matrix, their velocity 0 */
    linalg_cholesky_solve_envelope(n, NU, &out->L[0][0], r, du, sys->first);
    for (int i = 0; i < n; i++) out->u_new[i] = u[i] + du[i];
}

double implicit_inertia_potential(const struct implicit_system *sys, const double u[IMPLICIT_NU], double dt)
{
    double e = 0, du[NU];
    for (int i = 0; i < sys->n; i++) du[i] = u[i] - sys->u[i];
    /* du^T H du / 2 from H's lower triangle (H is symmetric): sum_i du_i (H_ii du_i / 2 + sum_{j<i} H_ij du_j) */
    double q = 0;
    for (int i = 0; i < sys->n; i++) {
        double hi = 0.5 * sys->H[i][i] * du[i];
        for (int j = sys->hfirst[i]; j < i; j++) hi += sys->H[i][j] * du[j];
        q += du[i] * hi;
    }
    e += q / dt;
    for (int d = 0; d < DOF_COUNT; d++) e -= sys->G[d] * u[d];
    return e;
}

void implicit_contact_rates(const struct implicit_system *sys, const double u[IMPLICIT_NU], double *rate_m_per_s,
                            double (*v_t_m_per_s)[3])
{
    for (int k = 0; k < sys->nc; k++) {
        double r = 0, vt[2] = {0, 0};
        for (int a = 0; a < sys->nnz[k]; a++) {
            int j = sys->nz[k][a];
            r += sys->Jn[k][j] * u[j];
            vt[0] += sys->Jt[k][0][j] * u[j];
            vt[1] += sys->Jt[k][1][j] * u[j];
        }
        rate_m_per_s[k] = r;
        const double *t1 = sys->t1[k], *t2 = sys->t2[k];
        v_t_m_per_s[k][0] = vt[0] * t1[0] + vt[1] * t2[0];
        v_t_m_per_s[k][1] = vt[0] * t1[1] + vt[1] * t2[1];
        v_t_m_per_s[k][2] = vt[0] * t1[2] + vt[1] * t2[2];
    }
}
