/* test_hold.c: a held grasp settles. Once the object is held, every touching pad's normal force
 * changes by less than 0.5% from one step to the next, at the default step (1 ms) and at half of
 * it: the pads' and friction's rate terms, nearly sign functions of the rate, must not make the
 * forces cycle (they did, +-5% with a period of three steps, while their dampers lagged one step).
 * The experiments run in-process from their scenes; a frame hook called at every step records
 * the pads' normal forces. HOLD_VERBOSE=1 prints the largest change found in each run. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "scene_fixture.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define MAX_STEPS 4200
static double force_N[MAX_STEPS][PAD_COUNT], time_s[MAX_STEPS];
static int nsteps;

static int record(void *ctx, const struct sim *sim, const char *case_name, int index, char *err, size_t n)
{
    (void)ctx, (void)case_name, (void)index, (void)err, (void)n;
    if (nsteps < MAX_STEPS) {
        time_s[nsteps] = sim->s.t_s;
        memcpy(force_N[nsteps++], sim->s.pad_normal_N, sizeof force_N[0]);
    }
    return 0;
}

/* Run one case of a scene at step dt with the recording hook. */
static void run_case(const char *scene_path, const char *case_name, double dt)
{
    nsteps = 0;
    run_case_every_step(scene_path, case_name, dt, record, NULL);
}

/* From t_from on: the largest step-to-step change of any pad's normal force, relative to it, over
 * the pads that touch throughout (a pad that comes or goes is not a held contact). */
static double worst_change(double t_from, int *pad_out, double *t_out)
{
    double worst = 0;
    int first = -1;
    for (int i = 0; i < nsteps; i++)
        if (time_s[i] >= t_from - 1e-9) {
            first = i;
            break;
        }
    assert_true(first >= 0 && nsteps - first > 100);
    for (int p = 0; p < PAD_COUNT; p++) {
        int held = 1;
        for (int i = first; i < nsteps; i++) held &= force_N[i][p] > 0;
        if (!held) continue;
        for (int i = first + 1; i < nsteps; i++) {
            double c = fabs(force_N[i][p] - force_N[i - 1][p]) / force_N[i - 1][p];
            if (c > worst) worst = c, *pad_out = p, *t_out = time_s[i];
        }
    }
    return worst;
}

static void check_hold(const char *scene, const char *case_name, double t_from, int min_pads)
{
    static const double dts[2] = {1e-3, 5e-4};
    for (int k = 0; k < 2; k++) {
        run_case(scene, case_name, dts[k]);
        int pad = -1, touching = 0;
        double t = 0;
        for (int p = 0; p < PAD_COUNT; p++) touching += force_N[nsteps - 1][p] > 0;
        assert_true(touching >= min_pads);
        double w = worst_change(t_from, &pad, &t);
        if (w >= 0.005 || getenv("HOLD_VERBOSE"))
            print_error("%s case %s, dt %g s: the %s pad's force changes by %.2f%% in one step at t = %.4f s\n", scene,
                        case_name, dts[k], pad >= 0 ? hs_pad_name[pad] : "-", 100 * w, t);
        assert_true(w < 0.005);
    }
}

/* The 6 cm, 0.9 kg cylinder of palmar_dynamic case 4: it comes to rest at about 0.25 s (with this
 * data: held by the web space and the index's middle and distal pads; at least three pads touch);
 * the hold is the last 1.5 s. */
static void test_palmar_case4_hold(void **state)
{
    (void)state;
    check_hold("scenes/palmar_dynamic.cfg", "4", 0.5, 3);
}

/* Lateral pinch, IP fused at 20 deg, the adductor at full activation: the thumb's distal pad
 * presses on the plane; the hold is the last 0.5 s of the 1.5 s settle. */
static void test_lateral_pinch_hold(void **state)
{
    (void)state;
    check_hold("scenes/lateral_pinch.cfg", "fused_AdP_20", 1.0, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_palmar_case4_hold),
        cmocka_unit_test(test_lateral_pinch_hold),
    };
    return cmocka_run_group_tests_name("hold", tests, NULL, NULL);
}
