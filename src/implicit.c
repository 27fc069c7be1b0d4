/* implicit.c: the joint-space implicit solve (see implicit.h for the equations). */
#include "implicit.h"
#include "linalg.h"
#include <math.h>
#include <string.h>

#define NU IMPLICIT_NU

/* Velocity Jacobian (3 x NU, row-major) of a world point x on segment s, relative to the object
 * when rel_obj (its point at x moves with v + w_z z x (x - c)). */
static void point_jacobian(const struct hand_pose *p, int s, const double x[3], const double *obj_c, int nobj,
                           double J[3][NU])
{
    memset(J, 0, sizeof(double) * 3 * NU);
    for (int d = 0; d < DOF_COUNT; d++) {
        if (!kin_dof_moves((enum hs_dof)d, (enum hs_segment)s)) continue;
        const double *a = p->axis[d], *c = p->centre_m[d];
        double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
        J[0][d] = a[1] * r[2] - a[2] * r[1];
        J[1][d] = a[2] * r[0] - a[0] * r[2];
        J[2][d] = a[0] * r[1] - a[1] * r[0];
    }
    if (nobj) {   /* minus the object's point velocity */
        double rx = x[0] - obj_c[0], ry = x[1] - obj_c[1];
        J[0][DOF_COUNT] = -1, J[1][DOF_COUNT + 1] = -1;
        J[0][DOF_COUNT + 2] = ry, J[1][DOF_COUNT + 2] = -rx;   /* -(z x r) = (r_y, -r_x, 0) */
    }
}

/* H += m Jv^T Jv + Jw^T I Jw for one segment */
static void add_segment_mass(const struct hand_model *m, const struct hand_pose *p, int s, double H[NU][NU])
{
    const struct segment_geom *g = &m->seg[s];
    double com[3], Jv[3][NU], Jw[3][NU], Iw[3][3];
    kin_com(m, p, (enum hs_segment)s, com);
    point_jacobian(p, s, com, NULL, 0, Jv);
    memset(Jw, 0, sizeof Jw);
    for (int d = 0; d < DOF_COUNT; d++)
        if (kin_dof_moves((enum hs_dof)d, (enum hs_segment)s))
            for (int i = 0; i < 3; i++) Jw[i][d] = p->axis[d][i];
    /* world inertia R diag(Ia, It, It) R^T, local x = long axis */
    const double *R = p->seg[s].R, Ib[3] = {g->inertia_axial_kg_m2, g->inertia_trans_kg_m2, g->inertia_trans_kg_m2};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double v = 0;
            for (int k = 0; k < 3; k++) v += R[3 * i + k] * Ib[k] * R[3 * j + k];
            Iw[i][j] = v;
        }
    /* only the DoFs that move this segment (at most the digit's four) contribute */
    int idx[DOF_COUNT], nd = 0;
    for (int d = 0; d < DOF_COUNT; d++)
        if (kin_dof_moves((enum hs_dof)d, (enum hs_segment)s)) idx[nd++] = d;
    double IJ[3][DOF_COUNT];   /* Iw Jw for those columns */
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < nd; k++) IJ[i][k] = Iw[i][0] * Jw[0][idx[k]] + Iw[i][1] * Jw[1][idx[k]] + Iw[i][2] * Jw[2][idx[k]];
    for (int x = 0; x < nd; x++)
        for (int y = 0; y < nd; y++) {
            int a = idx[x], b = idx[y];
            double v = g->mass_kg * (Jv[0][a] * Jv[0][b] + Jv[1][a] * Jv[1][b] + Jv[2][a] * Jv[2][b]);
            v += Jw[0][a] * IJ[0][y] + Jw[1][a] * IJ[1][y] + Jw[2][a] * IJ[2][y];
            H[a][b] += v;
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

int implicit_solve(const struct hand_model *m, const struct hand_pose *p, const double qd[DOF_COUNT],
                   const struct object_state *obj, double obj_mass_kg, double obj_radius_m,
                   const double Q0[DOF_COUNT], const double K[DOF_COUNT], const int locked[DOF_COUNT],
                   int nc, const struct implicit_contact *c, double dt, struct implicit_out *out)
{
    const int nobj = obj ? 3 : 0, n = DOF_COUNT + nobj;
    double H[NU][NU], u[NU] = {0}, G[DOF_COUNT];
    memset(H, 0, sizeof H);
    for (int s = 0; s < SEG_COUNT; s++) add_segment_mass(m, p, s, H);
    if (nobj) {
        H[DOF_COUNT][DOF_COUNT] = H[DOF_COUNT + 1][DOF_COUNT + 1] = obj_mass_kg;
        H[DOF_COUNT + 2][DOF_COUNT + 2] = 0.5 * obj_mass_kg * obj_radius_m * obj_radius_m;
        u[DOF_COUNT] = obj->vel_m_s[0], u[DOF_COUNT + 1] = obj->vel_m_s[1], u[DOF_COUNT + 2] = obj->omega_rad_s[2];
    }
    memcpy(u, qd, sizeof(double) * DOF_COUNT);
    /* gravity moments at this pose */
    memset(G, 0, sizeof G);
    for (int s = 0; s < SEG_COUNT; s++) {
        double com[3], F[3];
        kin_com(m, p, (enum hs_segment)s, com);
        for (int i = 0; i < 3; i++) F[i] = m->seg[s].mass_kg * m->gravity_m_per_s2[i];
        kin_force_to_moments(p, (enum hs_segment)s, com, F, G);
    }
    /* contact Jacobians: normal row and two tangent rows each */
    static double Jn[IMPLICIT_MAX_CONTACTS][NU], Jt[IMPLICIT_MAX_CONTACTS][2][NU];
    if (nc > IMPLICIT_MAX_CONTACTS) nc = IMPLICIT_MAX_CONTACTS;
    for (int k = 0; k < nc; k++) {
        double J[3][NU], t1[3], t2[3];
        point_jacobian(p, c[k].seg, c[k].point_m, nobj ? obj->centre_m : NULL, nobj, J);
        tangents(c[k].normal, t1, t2);
        for (int j = 0; j < n; j++) {
            /* penetration rate = -n . (relative velocity) */
            Jn[k][j] = -(c[k].normal[0] * J[0][j] + c[k].normal[1] * J[1][j] + c[k].normal[2] * J[2][j]);
            Jt[k][0][j] = t1[0] * J[0][j] + t1[1] * J[1][j] + t1[2] * J[2][j];
            Jt[k][1][j] = t2[0] * J[0][j] + t2[1] * J[1][j] + t2[2] * J[2][j];
        }
        out->active[k] = 1;
    }
    /* each contact's rows are non-zero only at its digit's DoFs and the object's: assemble on those */
    int nz[IMPLICIT_MAX_CONTACTS][NU], nnz[IMPLICIT_MAX_CONTACTS];
    for (int k = 0; k < nc; k++) {
        nnz[k] = 0;
        for (int j = 0; j < n; j++)
            if (Jn[k][j] != 0 || Jt[k][0][j] != 0 || Jt[k][1][j] != 0) nz[k][nnz[k]++] = j;
    }
    for (int pass = 0; pass < 4; pass++) {
        double A[NU][NU], rhs[NU];
        for (int i = 0; i < n; i++) {
            rhs[i] = 0;
            for (int j = 0; j < n; j++) { A[i][j] = H[i][j]; rhs[i] += H[i][j] * u[j]; }
        }
        for (int d = 0; d < DOF_COUNT; d++) {
            A[d][d] += dt * K[d];
            rhs[d] += dt * (Q0[d] + G[d]);
        }
        for (int k = 0; k < nc; k++) {
            if (!out->active[k]) continue;
            const double kn = dt * c[k].k_N_s_per_m, kt = dt * c[k].friction_c_N_s_per_m;
            for (int a = 0; a < nnz[k]; a++) {
                int i = nz[k][a];
                rhs[i] -= dt * Jn[k][i] * c[k].F0_N;   /* b = -J_n^T F0 */
                for (int b2 = 0; b2 < nnz[k]; b2++) {
                    int j = nz[k][b2];
                    A[i][j] += kn * Jn[k][i] * Jn[k][j] + kt * (Jt[k][0][i] * Jt[k][0][j] + Jt[k][1][i] * Jt[k][1][j]);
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
        if (linalg_solve_spd(n, NU, &A[0][0], rhs, out->u_new) != 0) return -1;
        int dropped = 0;
        for (int k = 0; k < nc; k++) {
            if (!out->active[k]) continue;
            double rate = 0;
            for (int j = 0; j < n; j++) rate += Jn[k][j] * out->u_new[j];
            if (c[k].F0_N + c[k].k_N_s_per_m * rate < 0) { out->active[k] = 0; dropped = 1; }
        }
        if (!dropped) break;
    }
    for (int d = 0; d < DOF_COUNT; d++) {
        out->joint_moment_Nm[d] = Q0[d] - K[d] * out->u_new[d];
        out->gravity_Nm[d] = G[d];
    }
    for (int k = 0; k < nc; k++) {
        memset(out->force_N[k], 0, sizeof out->force_N[k]);
        if (!out->active[k]) continue;
        double rate = 0, vt[2] = {0, 0}, t1[3], t2[3];
        for (int j = 0; j < n; j++) {
            rate += Jn[k][j] * out->u_new[j];
            vt[0] += Jt[k][0][j] * out->u_new[j];
            vt[1] += Jt[k][1][j] * out->u_new[j];
        }
        tangents(c[k].normal, t1, t2);
        double ln = c[k].F0_N + c[k].k_N_s_per_m * rate;
        for (int i = 0; i < 3; i++)
            out->force_N[k][i] = ln * c[k].normal[i] - c[k].friction_c_N_s_per_m * (vt[0] * t1[i] + vt[1] * t2[i]);
    }
    return 0;
}
