/* cliopt.h: a command's options through getopt_long, with handsim's messages.
 *
 * Every command parses its arguments with cli_begin / cli_next / cli_end: `--opt=value` and `--opt value`,
 * `-h` and `--help`, options and operands in any order (GNU getopt_long permutes a private copy of the
 * arguments, so the caller's argv is left as it was and the parser can run again in the same process).
 * getopt's own messages are off (opterr = 0): an unknown option, a missing value or a value given to a
 * flag becomes an hs_error naming the option and where to read what is accepted. The number readers say
 * what would be accepted, with the unit: "--dt: 1 is out of range: a time step from 1e-06 to 0.1 s". */
#ifndef HANDSIM_CLIOPT_H
#define HANDSIM_CLIOPT_H

#include "error.h"
#include <getopt.h>

enum { CLI_DONE = -1, CLI_ERROR = -2 };

struct cli {
    char **av; /* a copy: av[0] the command, then the arguments, NULL */
    int ac;
    const char *cmd;       /* "run", for "(handsim run --help)" */
    const char *shortopts; /* ':' is put in front: a missing value is told apart from an unknown option */
    const struct option *longopts;
    const char *arg; /* the current option's value (NULL for a flag) */
    char flag[72];   /* the current option as a user would write it: "--dt", "-o" */
    char shorts[96];
};

/* Start parsing argc arguments argv (the command's own, without "handsim CMD"); 0, or HS_EINTERNAL in
 * err when out of memory. shortopts as getopt's, longopts ending with a zero row. */
int cli_begin(struct cli *c, const char *cmd, int argc, char *const *argv, const char *shortopts,
              const struct option *longopts, struct hs_error *err);

/* The next option's val (its value in c->arg, its name in c->flag); CLI_DONE after the last one;
 * CLI_ERROR with err filled for an unknown or ambiguous option, a missing value, or a value given to
 * an option that takes none. */
int cli_next(struct cli *c, struct hs_error *err);

/* The operands (the arguments that are not options, in order), after CLI_DONE: their count, *out
 * pointing into the copy (valid until cli_end). */
int cli_operands(const struct cli *c, char ***out);

void cli_end(struct cli *c);

/* v as a finite number in [lo, hi] into *out; else HS_EINPUT naming flag, saying that what is accepted
 * is `what` (e.g. "a time step") from lo to hi unit (e.g. "s"). */
int cli_double(const char *flag, const char *v, double lo, double hi, const char *what, const char *unit, double *out,
               struct hs_error *err);

/* v as a whole number in [lo, hi] into *out; the same messages. */
int cli_int(const char *flag, const char *v, int lo, int hi, const char *what, int *out, struct hs_error *err);

#endif
