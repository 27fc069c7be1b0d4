/* plan_units.c: a unit of handsim plan is one intervention x task sweep. Here: the statistics of
 * plan.h (quantiles and Spearman's rho from stats.h, ranks), reading a unit's sweep.tsv back into its figures per
 * draw, and the child processes of this binary the plan runs (handsim check of a generated scene,
 * handsim render of a still). Contract: a draw whose run failed has a NaN figure, never a number. */
#define _GNU_SOURCE /* memmem; fork, execv, waitpid, dup2 */
#include "plan.h"
#include "plan_internal.h"
#include "paths.h"
#include "stats.h"
#include "table.h"
#include "lost_line.h"
#include "fsutil.h"
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

/* ---- reading a unit's sweep.tsv ------------------------------------------------------------ */

/* The text of variant v's runs/NNNN/file beside the sweep table tsv (NULL: it has none). */
static char *run_file(const char *tsv, int v, const char *file)
{
    char path[PATH_MAX];
    const char *slash = strrchr(tsv, '/');
    int n = slash ? (int)(slash - tsv) : 0;
    snprintf(path, sizeof path, "%.*s%sruns/%04d/%s", n, tsv, n ? "/" : "", v, file);
    return fs_read_whole_file(path, NULL);
}

/* Did variant v stop because its object started where the opened hand could not make room for it (exp_palmar.c's
 * "the object cannot be reached")? Its runs/NNNN/error.txt says so. */
static int unreachable_start(const char *tsv, int v)
{
    char *text = run_file(tsv, v, "error.txt");
    int yes = text && strstr(text, "the object cannot be reached") != NULL;
    free(text);
    return yes;
}

/* A reason as the lost draws count it: one line of a run's stderr less its "handsim: " and a scene's place
 * ("DIR/scene.cfg:61: "), every number written # (the same stop at another time or depth counts with it). */
static void reason_key(const char *line, size_t len, char *out, size_t n)
{
    if (len >= 9 && strncmp(line, "handsim: ", 9) == 0) line += 9, len -= 9;
    const char *cfg = memmem(line, len, ".cfg:", 5);
    if (cfg) { /* past "FILE.cfg:LINE: " */
        const char *c = memchr(cfg + 5, ':', len - (size_t)(cfg + 5 - line));
        if (c && c + 2 <= line + len) len -= (size_t)(c + 2 - line), line = c + 2;
    }
    size_t o = 0;
    for (size_t i = 0; i < len && o + 1 < n; i++) {
        const int digit = line[i] >= '0' && line[i] <= '9';
        if (digit || ((line[i] == '.' || line[i] == '-') && i + 1 < len && line[i + 1] >= '0' && line[i + 1] <= '9' &&
                      (line[i] == '-' || (i > 0 && line[i - 1] >= '0' && line[i - 1] <= '9')))) {
            if (!(o > 0 && out[o - 1] == '#')) out[o++] = '#';
        } else out[o++] = line[i] == '\t' ? ' ' : line[i];
    }
    out[o] = '\0';
}

/* Was variant v's run lost to a numerical stop? A failed run (ok = 0) that exited with status 3 (the sweep's last
 * line of its error.txt) is, with its first line as the reason (or its case's lost line); so is a run that went on
 * and lost the unit's one case cs (log.txt's "handsim: case CS lost: REASON", lost_line.h). 1 with why, else 0. */
static int lost_run(const char *tsv, int v, int ok, const char *cs, char *why, size_t n)
{
    char *text = run_file(tsv, v, ok ? "log.txt" : "error.txt"), head[128];
    snprintf(head, sizeof head, LOST_HEAD "%s" LOST_MID, cs);
    const char *at = text ? strstr(text, head) : NULL;
    int lost = 1;
    if (at) at += strlen(head);
    else if (!ok && text && strstr(text, "exited with status 3\n")) at = text;
    else lost = 0;
    if (lost) reason_key(at, strcspn(at, "\n"), why, n);
    free(text);
    return lost;
}

/* One lost draw of u counted with its why (like reasons together). */
static void count_lost(struct unit *u, const char *why)
{
    u->nruns_lost++;
    for (int i = 0; i < u->nlost_why; i++)
        if (!strcmp(u->lost[i].why, why)) {
            u->lost[i].n++;
            return;
        }
    if (u->nlost_why == PLAN_MAX_WHY) {
        u->nlost_other++;
        return;
    }
    struct plan_lost *l = &u->lost[u->nlost_why++];
    l->n = 1;
    snprintf(l->why, sizeof l->why, "%s", why);
}

/* One sweep's table into u: the draws' parameter values and raw figures (object k of a grasp). The table:
 * variant, status, one column per parameter, experiment, case, quantity, value, unit (sweep.h); a parameter
 * may be named like a fixed column, so the header's names may repeat: variant and status are the first
 * of their name, experiment, case, quantity and value the last. */
int plan_read_unit(const char *tsv, const struct task *t, const struct intervention *iv, int draws, int k,
                   struct unit *u, struct hs_error *err)
{
    if (!u->raw) {
        u->fig = malloc((size_t)draws * sizeof *u->fig);
        u->par = malloc((size_t)draws * SWEEP_MAX_PARAMS * sizeof *u->par);
        u->raw = malloc((size_t)draws * 2 * PLAN_MAX_OBJECTS * sizeof *u->raw);
        if (!u->fig || !u->par || !u->raw) return hs_fail(err, HS_EINTERNAL, tsv, 0, "", "out of memory");
        for (int i = 0; i < draws * SWEEP_MAX_PARAMS; i++) u->par[i] = NAN;
        for (int i = 0; i < draws * 2 * PLAN_MAX_OBJECTS; i++) u->raw[i] = NAN;
    }
    struct table *tb = NULL;
    struct hs_error terr = {0};
    if (table_load_opt(tsv, TABLE_REPEATED_COLUMNS | TABLE_WIDE, &tb, &terr)) {
        char why[1200];
        hs_error_format(&terr, why, sizeof why);
        return hs_fail(err, HS_EINTERNAL, tsv, 0, "", "cannot read the sweep's table: %s", why);
    }
    const int ivar = table_col(tb, "variant", NULL), ist = table_col(tb, "status", NULL),
              iexp = table_col_last(tb, "experiment", NULL), icase = table_col_last(tb, "case", NULL),
              iq = table_col_last(tb, "quantity", NULL), ival = table_col_last(tb, "value", NULL);
    if (ivar < 0 || ist < 0 || iexp < 0 || icase < 0 || iq < 0 || ival < 0 || iexp - ist - 1 > SWEEP_MAX_PARAMS) {
        table_free(tb);
        return hs_fail(err, HS_EINTERNAL, tsv, 1, "", "not a sweep table (its header lacks a column)");
    }
    char lc[64], why[320];
    plan_lateral_case(t, iv, lc, sizeof lc);
    /* the one case the unit's runs compute (the case of their lost lines) */
    const char *ucase = plan_kind_has_pattern(t->kind) ? lc : t->kind == KIND_GRASP ? "object" : iv->name;
    char notok[PLAN_MAX_DRAWS + 1] = {0};
    u->nruns += draws;
    u->npar = iexp - ist - 1;
    for (int c = 0; c < u->npar; c++) snprintf(u->parname[c], sizeof u->parname[c], "%s", tb->cols[ist + 1 + c]);
    for (int r = 0; r < tb->nrows; r++) {
        int v = atoi(table_cell(tb, r, ivar));
        if (v < 0 || v >= draws) continue;
        for (int c = 0; c < u->npar; c++)
            u->par[v * SWEEP_MAX_PARAMS + c] = strtod(table_cell(tb, r, ist + 1 + c), NULL);
        const char *q = table_cell(tb, r, iq), *cs = table_cell(tb, r, icase);
        double x = strtod(table_cell(tb, r, ival), NULL), *av = u->raw + 2 * PLAN_MAX_OBJECTS * v;
        if (strcmp(table_cell(tb, r, ist), "ok") != 0) { /* one row per variant that is not ok */
            /* a cylinder the drawn hand cannot take at its start is a grasp that holds nothing there: an
             * outcome of that hand (docs/plan.md, "Runs that fail"), not a missing figure */
            notok[v] = 1;
            if (t->kind == KIND_GRASP && unreachable_start(tsv, v)) av[k] = 0, u->nruns_unreachable++;
            else if (lost_run(tsv, v, 0, ucase, why, sizeof why)) count_lost(u, why);
            else u->nruns_failed++;
            continue;
        }
        if (t->kind == KIND_LATERAL) {
            if (strcmp(cs, lc) != 0) continue;
            if (!strcmp(q, "force")) av[0] = x;
            if (!strcmp(q, "ip_stable")) av[1] = x;
        } else if (plan_kind_is_meter(t->kind)) {
            static const char *const mq[] = {"pinch_force", "index_stable", "meter_held", "feasible", "on_pads"};
            if (strcmp(cs, lc) != 0) continue;
            for (int m = 0; m < 5; m++)
                if (!strcmp(q, mq[m])) av[m] = x;
        } else if (t->kind == KIND_GRASP) {
            if (!strcmp(q, "success")) av[k] = x;
        } else if (!strcmp(cs, iv->name) && !strcmp(q, "objective")) av[0] = x;
    }
    table_free(tb);
    /* a run that went on but lost the unit's case: no figure, and its log says why */
    for (int v = 0; v < draws && v <= PLAN_MAX_DRAWS; v++) {
        const double *av = u->raw + 2 * PLAN_MAX_OBJECTS * v;
        const int none = t->kind == KIND_GRASP         ? isnan(av[k])
                         : plan_kind_is_meter(t->kind) ? isnan(av[PLAN_RAW_FORCE]) && isnan(av[PLAN_RAW_FEASIBLE])
                                                       : isnan(av[0]);
        if (!notok[v] && none && lost_run(tsv, v, 1, ucase, why, sizeof why)) count_lost(u, why);
    }
    return HS_OK;
}

/* A meter draw's figure: the reading a clinic would accept, the meter's pinch_force when the index held stable
 * (index_stable: the meter held, its faces within 2 % and at rest, every index joint within its range), else 0 N:
 * a reading taken while the index gives way, or with the meter squeezed out or still moving, is no usable pinch,
 * and an optimized case none of whose patterns held the meter (feasible = 0, no force reported) has none either.
 * Each zero is counted by why (u->n_unstable, n_off_pads, n_not_held, n_no_pattern). NaN when the run reported neither a
 * force nor feasible = 0 (it failed, or its table lacks the rows). */
static double meter_figure(const double *av, struct unit *u)
{
    if (av[PLAN_RAW_FEASIBLE] == 0) {
        u->n_no_pattern++;
        return 0;
    }
    if (!isfinite(av[PLAN_RAW_FORCE]) || !isfinite(av[PLAN_RAW_STABLE])) return NAN;
    if (av[PLAN_RAW_STABLE] == 1) return av[PLAN_RAW_FORCE];
    if (av[PLAN_RAW_HELD] == 1 && av[PLAN_RAW_ON_PADS] == 0) u->n_off_pads++;
    else if (av[PLAN_RAW_HELD] == 1) u->n_unstable++;
    else u->n_not_held++;
    return 0;
}

/* Each draw's figure from the raw ones: a posture's is the RMS of its angle errors over the task's
 * targeted DoFs, sqrt(objective / ntargets) in degrees (the optimizer's objective is their sum of
 * squares in deg^2, Eq. 3); a lateral pinch's force counts only with a stable IP (an IP that
 * hyperextends holds no pinch: 0 N); a meter pinch's only with the index stable (meter_figure); a grasp's
 * is the percentage held of the objects whose run succeeded in that draw. */
void plan_finish_unit(const struct task *t, int draws, struct unit *u)
{
    int ntargets = 0;
    for (int d = 0; d < 4; d++) ntargets += isfinite(t->target_deg[d]) != 0;
    for (int v = 0; v < draws && u->raw; v++) {
        const double *av = u->raw + 2 * PLAN_MAX_OBJECTS * v;
        double y = av[0];
        if (t->kind == KIND_TIP_PINCH || t->kind == KIND_RECIPROCAL)
            y = ntargets && av[0] >= 0 ? sqrt(av[0] / ntargets) : NAN;
        else if (t->kind == KIND_LATERAL) y = av[0] * av[1];
        else if (plan_kind_is_meter(t->kind)) y = meter_figure(av, u);
        else if (t->kind == KIND_GRASP) {
            double held = 0;
            int ran = 0;
            for (int k = 0; k < t->nobj; k++)
                if (isfinite(av[k])) held += av[k], ran++;
            y = ran ? 100 * held / ran : NAN;
        }
        u->fig[v] = y;
        u->nfailed += !isfinite(y);
    }
}

/* The unit's median draw: nearest its median among its draws with a figure, the lowest on a tie (the draw
 * PLAN.md's pictures and --viewer's runs show); -1 when no draw ran. */
int plan_median_draw(const struct unit *u, int draws, double med)
{
    int best = -1;
    for (int v = 0; v < draws; v++)
        if (isfinite(u->fig[v]) && (best < 0 || fabs(u->fig[v] - med) < fabs(u->fig[best] - med))) best = v;
    return best;
}

/* exe run with args (NULL-terminated, without the program) in its own process, its stdout discarded and
 * its stderr into log, with HANDSIM_DATA set to data_dir when that is not NULL: the exit status, or -1 when
 * it did not exit normally. */
int plan_run_child(const char *exe, const char *const *cargs, const char *log, const char *data_dir)
{
    char *args[20]; /* execv's type; the strings are not written (memcpy: no const cast) */
    int n = 0;
    memcpy(&args[n++], &exe, sizeof exe);
    for (int i = 0; cargs[i] && n < 19; i++) memcpy(&args[n++], &cargs[i], sizeof cargs[i]);
    args[n] = NULL;
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644), nul = open("/dev/null", O_WRONLY);
        if (fd >= 0) dup2(fd, 2);
        if (nul >= 0) dup2(nul, 1);
        if (data_dir && setenv("HANDSIM_DATA", data_dir, 1) != 0) _exit(127);
        execv(exe, args);
        _exit(127);
    }
    int st;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* This binary run so (plan_run_child). */
static int run_self(const char *const *cargs, const char *log, const char *data_dir)
{
    char exe[PATH_MAX];
    if (hs_self_exe(exe, sizeof exe)) return -1;
    return plan_run_child(exe, cargs, log, data_dir);
}

/* One picture by `handsim render` in its own process (a run's output folder is this process's; the
 * renderer's run would be a second one), with the data folder data_dir (NULL: this process's): 0 when
 * the PNG was written; its stderr goes to log. */
int plan_render_still(const char *scene, const char *case_name, const char *at_s, const char *png, const char *log,
                      const char *data_dir)
{
    const char *args[16] = {"render", scene, "--size", "480x360", "-o", png, "--quiet"};
    int n = 7;
    if (case_name) args[n++] = "--case", args[n++] = case_name;
    if (at_s) args[n++] = "--at", args[n++] = at_s;
    return run_self(args, log, data_dir) == 0 ? 0 : -1;
}

/* `handsim check` of a generated scene: what only the model knows (a fusion angle outside the joint's
 * stops, a transfer of a geometric muscle) is the intervention's error in the plan, not a failure of
 * every draw. 0, or HS_EINPUT with err at the intervention's line. */
int plan_check_unit(const char *scene, const char *log, const char *planfile, const struct task *t,
                    const struct intervention *iv, int index, struct hs_error *err)
{
    const char *args[] = {"check", scene, NULL};
    int s = run_self(args, log, NULL);
    if (s == 0) return HS_OK;
    char *text = fs_read_whole_file(log, NULL);
    const char *m = text ? text : "";
    if (strncmp(m, "handsim: ", 9) == 0) m += 9;
    const char *at = strstr(m, "scene.cfg:");
    if (at) { /* "DIR/scene.cfg:11: surgeries[0].angle_deg: ..." less the generated file's place */
        const char *c = strchr(at + 10, ':');
        m = c ? c + 1 + (c[1] == ' ') : m;
    }
    char key[64];
    snprintf(key, sizeof key, "interventions[%d]", index);
    int r = hs_fail(err, s == 2 ? HS_EINPUT : HS_EINTERNAL, planfile, iv->line, key, "in task %s: %.*s", t->name,
                    (int)strcspn(m, "\n"), m);
    free(text);
    return r;
}

void plan_unit_rel(const struct plan *p, int t, int i, int k, char *rel, size_t n)
{
    const struct task *tk = &p->task[t];
    if (tk->kind == KIND_GRASP && tk->nobj > 1) snprintf(rel, n, "%s/%s/object%d", tk->name, p->iv[i].name, k + 1);
    else snprintf(rel, n, "%s/%s", tk->name, p->iv[i].name);
}
