/* test_fmt.c: fmt_g7 against the C library's own "%.7g" (an independent implementation that rounds
 * the exact decimal value): random doubles over 40 decades, the values a trajectory holds (angles,
 * forces, times on a 1 ms grid), and the hard ones: ties, powers of ten, the edges of the fixed and
 * exponential notations, negative zero, non-finite values. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include "fmtg.h"
#include <math.h>
#include <stdio.h>
#include <string.h>

static void same_as_printf(double v)
{
    char want[64], got[FMTG_MAX];
    snprintf(want, sizeof want, "%.7g", v);
    int n = fmt_g7(v, got);
    if (strcmp(want, got) != 0 || n != (int)strlen(want))
        fail_msg("%.17g: printf \"%s\", fmt_g7 \"%s\" (length %d)", v, want, got, n);
}

static uint64_t next(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return *s >> 11;
}

static void test_random_decades(void **state)
{
    (void)state;
    uint64_t s = 42;
    for (int i = 0; i < 2000000; i++) {
        double u = (double)next(&s) / 9007199254740992.0; /* [0, 1) */
        double e = -20.0 + 40.0 * (double)next(&s) / 9007199254740992.0;
        double v = (0.5 + u) * pow(10.0, e);
        same_as_printf(next(&s) & 1 ? -v : v);
    }
}

static void test_trajectory_values(void **state)
{
    (void)state;
    for (int i = 0; i <= 600000; i++) same_as_printf(i * 0.001);    /* times */
    for (int i = -18000; i <= 18000; i++) same_as_printf(i * 0.01); /* angles in deg */
    for (int i = 0; i < 100000; i++) same_as_printf(sin(i) * 57.29577951308232);
    for (int i = 0; i < 100000; i++) same_as_printf(exp(-0.001 * i) * 12.5);
}

static void test_hard_cases(void **state)
{
    (void)state;
    const double v[] = {0.0,
                        -0.0,
                        1,
                        -1,
                        10,
                        0.1,
                        1e-4,
                        9.9999995e-5,
                        1e-5,
                        1e6,
                        1e7,
                        9999999,
                        9999999.5,
                        9999999.4999,
                        1234567.5,
                        1234568.5,
                        0.12345675,
                        0.5,
                        2.5,
                        1e16,
                        1e22,
                        1e23,
                        1e-22,
                        1e-23,
                        1e300,
                        1e-300,
                        4.9e-324,
                        1.7976931348623157e308,
                        123.4565,
                        0.000123456749999,
                        99999.995,
                        999999.95,
                        0.00099999995,
                        3.0000005,
                        6.02214076e23};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        same_as_printf(v[i]);
        same_as_printf(-v[i]);
    }
    for (int k = -30; k <= 30; k++) { /* every power of ten and its neighbours */
        double p = pow(10.0, k);
        same_as_printf(p), same_as_printf(nextafter(p, 0)), same_as_printf(nextafter(p, INFINITY));
        same_as_printf(p * 9.9999995), same_as_printf(p * 1.0000005);
    }
    same_as_printf(INFINITY), same_as_printf(-INFINITY), same_as_printf(NAN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_decades),
        cmocka_unit_test(test_trajectory_values),
        cmocka_unit_test(test_hard_cases),
    };
    return cmocka_run_group_tests_name("fmt", tests, NULL, NULL);
}
