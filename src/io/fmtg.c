/* fmtg.c: "%.7g" by hand (see fmtg.h). */
#include "fmtg.h"
#include <math.h>
#include <stdio.h>

/* 10^0 .. 10^22: every one exactly representable as a double */
static const double pow10_exact[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                       1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* a * 10^k with one rounding, or -1 when 10^|k| is not exact */
static double scale(double a, int k)
{
    if (k > 22 || k < -22) return -1;
    return k >= 0 ? a * pow10_exact[k] : a / pow10_exact[-k];
}

static int fallback(double v, char buf[FMTG_MAX]) { return snprintf(buf, FMTG_MAX, "%.7g", v); }

int fmt_g7(double v, char buf[FMTG_MAX])
{
    if (!isfinite(v)) return fallback(v, buf);
    char *p = buf;
    if (v == 0) {
        if (signbit(v)) *p++ = '-';
        *p++ = '0', *p = '\0';
        return (int)(p - buf);
    }
    double a = fabs(v);
    /* X: the decimal exponent of v rounded to 7 digits, so that m = round(a 10^(6 - X)) has 7 */
    int X = (int)floor(log10(a));
    double s = scale(a, 6 - X);
    for (int tries = 0; tries < 2 && s >= 0; tries++) {
        /* which exponent is itself a rounding decision: near its edges, let printf decide */
        if (fabs(s - 999999.5) < 1e-6 || fabs(s - 9999999.5) < 1e-6) return fallback(v, buf);
        if (s < 999999.5) s = scale(a, 6 - --X);
        else if (s >= 9999999.5) s = scale(a, 6 - ++X);
        else break;
    }
    if (s < 999999.5 || s >= 9999999.5) return fallback(v, buf); /* also s = -1: 10^k not exact */
    double fl = floor(s);
    if (fabs(s - fl - 0.5) < 1e-6) return fallback(v, buf); /* near a tie: printf rounds exactly */
    long m = (long)(s - fl < 0.5 ? fl : fl + 1);
    char d[7];
    for (int i = 6; i >= 0; i--) d[i] = (char)('0' + m % 10), m /= 10;
    int last = 6; /* the last digit kept: no trailing zeros */
    while (last > 0 && d[last] == '0') last--;
    if (v < 0) *p++ = '-';
    if (X < -4 || X >= 7) { /* d.dddddde+XX */
        *p++ = d[0];
        if (last > 0) {
            *p++ = '.';
            for (int i = 1; i <= last; i++) *p++ = d[i];
        }
        *p++ = 'e', *p++ = X < 0 ? '-' : '+';
        int e = X < 0 ? -X : X;
        if (e >= 100) *p++ = (char)('0' + e / 100);
        *p++ = (char)('0' + e / 10 % 10), *p++ = (char)('0' + e % 10);
    } else if (X >= 0) { /* X + 1 integer digits */
        for (int i = 0; i <= X; i++) *p++ = d[i];
        if (last > X) {
            *p++ = '.';
            for (int i = X + 1; i <= last; i++) *p++ = d[i];
        }
    } else { /* 0.000ddddddd */
        *p++ = '0', *p++ = '.';
        for (int i = 0; i < -X - 1; i++) *p++ = '0';
        for (int i = 0; i <= last; i++) *p++ = d[i];
    }
    *p = '\0';
    return (int)(p - buf);
}
