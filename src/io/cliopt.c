/* cliopt.c: getopt_long with handsim's messages (cliopt.h). */
#define _GNU_SOURCE /* getopt_long's permutation and optind = 0 (a full restart) are GNU's */
#include "cliopt.h"
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cli_begin(struct cli *c, const char *cmd, int argc, char *const *argv, const char *shortopts,
              const struct option *longopts, struct hs_error *err)
{
    memset(c, 0, sizeof *c);
    c->cmd = cmd;
    c->longopts = longopts;
    snprintf(c->shorts, sizeof c->shorts, ":%s", shortopts);
    c->shortopts = c->shorts;
    c->av = calloc((size_t)(argc > 0 ? argc : 0) + 2, sizeof *c->av);
    if (!c->av) return hs_fail(err, HS_EINTERNAL, "", 0, cmd, "out of memory");
    /* getopt reads argv[0] only as the program's name and never writes it (the cast through uintptr_t
     * only drops const for argv's type) */
    c->av[0] = (char *)(uintptr_t) "handsim";
    for (int i = 0; i < argc; i++) c->av[i + 1] = argv[i];
    c->ac = argc + 1;
    optind = 0; /* GNU: start again from scratch (a plan runs sweep_main many times in one process) */
    opterr = 0;
    return HS_OK;
}

/* The long option whose val is v, or NULL. */
static const struct option *long_of(const struct cli *c, int v)
{
    for (const struct option *o = c->longopts; o && o->name; o++)
        if (o->val == v) return o;
    return NULL;
}

int cli_next(struct cli *c, struct hs_error *err)
{
    int li = -1;
    int v = getopt_long(c->ac, c->av, c->shortopts, c->longopts, &li);
    if (v == -1) return CLI_DONE;
    /* the word as typed, up to any '=': what the user sees in the message */
    const char *typed = optind > 0 && optind - 1 < c->ac ? c->av[optind - 1] : "";
    if (v == '?' || v == ':') {
        const char *eq = strchr(typed, '=');
        int is_long = strncmp(typed, "--", 2) == 0;
        if (is_long) snprintf(c->flag, sizeof c->flag, "%.*s", eq ? (int)(eq - typed) : 60, typed);
        else snprintf(c->flag, sizeof c->flag, "-%c", optopt ? optopt : '?');
        const struct option *o = optopt ? long_of(c, optopt) : NULL;
        if (v == ':')
            return hs_fail(err, HS_EINPUT, "", 0, c->flag, "needs a value (handsim %s --help)", c->cmd), CLI_ERROR;
        if (is_long && eq && o && o->has_arg == no_argument)
            return hs_fail(err, HS_EINPUT, "", 0, c->flag, "takes no value: write %s alone", c->flag), CLI_ERROR;
        return hs_fail(err, HS_EINPUT, "", 0, c->flag, "unknown option (handsim %s --help lists them)", c->cmd),
               CLI_ERROR;
    }
    if (li >= 0) snprintf(c->flag, sizeof c->flag, "--%s", c->longopts[li].name);
    else snprintf(c->flag, sizeof c->flag, "-%c", v);
    c->arg = optarg;
    return v;
}

int cli_operands(const struct cli *c, char ***out)
{
    int first = optind < 1 ? 1 : optind;
    *out = c->av + first;
    return c->ac - first > 0 ? c->ac - first : 0;
}

void cli_end(struct cli *c)
{
    free(c->av);
    c->av = NULL;
    optind = 0;
}

int cli_double(const char *flag, const char *v, double lo, double hi, const char *what, const char *unit, double *out,
               struct hs_error *err)
{
    char *end = NULL;
    double x = v ? strtod(v, &end) : NAN;
    const char *sp = unit && unit[0] ? " " : "";
    if (!v || end == v || *end || !isfinite(x))
        return hs_fail(err, HS_EINPUT, "", 0, flag, "'%s' is not a number: %s from %g to %g%s%s is accepted",
                       v ? v : "", what, lo, hi, sp, unit ? unit : "");
    if (!(x >= lo && x <= hi))
        return hs_fail(err, HS_EINPUT, "", 0, flag, "%s%s%s is too %s: %s from %g to %g%s%s is accepted", v, sp,
                       unit ? unit : "", x < lo ? "small" : "large", what, lo, hi, sp, unit ? unit : "");
    *out = x;
    return HS_OK;
}

int cli_int(const char *flag, const char *v, int lo, int hi, const char *what, int *out, struct hs_error *err)
{
    char *end = NULL;
    long x = v ? strtol(v, &end, 10) : 0;
    if (!v || end == v || *end)
        return hs_fail(err, HS_EINPUT, "", 0, flag, "'%s' is not a whole number: %s from %d to %d is accepted",
                       v ? v : "", what, lo, hi);
    if (x < lo || x > hi)
        return hs_fail(err, HS_EINPUT, "", 0, flag, "%s is too %s: %s from %d to %d is accepted", v,
                       x < lo ? "small" : "large", what, lo, hi);
    *out = (int)x;
    return HS_OK;
}
