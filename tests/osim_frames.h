/* osim_frames.h: 3x3 row-major rotations for composing OpenSim frames in the export tests (test_export.c,
 * test_export_osim.c): the tests read the exported .osim and rebuild its kinematics with these alone. */
#ifndef HANDSIM_TEST_OSIM_FRAMES_H
#define HANDSIM_TEST_OSIM_FRAMES_H
#include <math.h>
#include <string.h>

static inline void mat_mul(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) T[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    memcpy(C, T, sizeof T);
}

/* rotation by q about axis 0 (x), 1 (y) or 2 (z) */
static inline void rot_axis(int axis, double q, double R[9])
{
    double c = cos(q), s = sin(q);
    double X[9] = {1, 0, 0, 0, c, -s, 0, s, c}, Y[9] = {c, 0, s, 0, 1, 0, -s, 0, c},
           Z[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    memcpy(R, axis == 0 ? X : axis == 1 ? Y : Z, sizeof X);
}

/* OpenSim's orientation property: body-fixed X-Y-Z angles, R = Rx(a) Ry(b) Rz(c) */
static inline void euler_xyz(const double o[3], double R[9])
{
    double A[9], B[9], C[9];
    rot_axis(0, o[0], A), rot_axis(1, o[1], B), rot_axis(2, o[2], C);
    mat_mul(A, B, R);
    mat_mul(R, C, R);
}
#endif
