/* traj.c: time series of one case (output.h, traj_*): rows streamed to the staging folder as they
 * come (a 600 s run at 1 ms is 600 000 rows: held in memory it took half a gigabyte), as
 *   trajectory[_<case>].csv  "time_s,<names>": every column, angles as "<name>_deg" in degrees and speeds
 *                            as "<name>_rate_deg_s" in deg/s, the others as given (their unit in their name)
 *   trajectory[_<case>].mot  OpenSim motion file: the angle columns, in degrees (inDegrees=yes), labelled by
 *                            coordinate name, as OpenSim's motion readers and the exported model expect
 *   trajectory[_<case>].sto  OpenSim states file: "<state>/value" (rad) and "<state>/speed" (rad/s) of each
 *                            coordinate, <state> its path /jointset/<joint>/<coordinate> (inDegrees=no: SI)
 * The OpenSim files follow the Storage text format (OpenSim 3/4 read it):
 *   <name>            first line: the file's name (here its stem, e.g. trajectory_FDS)
 *   version=1
 *   nRows=<N>         data rows
 *   nColumns=<M>      columns including time
 *   inDegrees=yes|no
 *   endheader
 *   time\t<c1>\t...   column labels, tab-separated
 *   <rows>            tab-separated numbers
 * Both OpenSim files are always written, even when one holds only the time column, so a reader
 * can count on them. Times are printed with %.9g (a time step of 1e-5 s over 10 s stays distinct), values with %.7g.
 * The OpenSim header needs the row count, known only at traj_end: their rows go to <stem>.mot.rows
 * and <stem>.sto.rows in staging, and traj_end writes each file as its header plus those rows, then
 * removes the .rows files. The .csv is written directly. */
#include "output.h"
#include "output_internal.h"
#include "fmtg.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define DEG_PER_RAD (180.0 / 3.14159265358979323846)

struct traj {
    struct out *o;   /* NULL once the run ended before this trajectory did (orphan) */
    char *case_name; /* "" for the unnamed trajectory */
    char *stem;      /* "trajectory" or "trajectory_<case>" */
    int ncols;
    char **names;      /* as given (without "_deg") */
    char **sto_labels; /* the .sto label of an angle or speed column ("<state>/value"), else NULL */
    enum traj_kind *kinds;
    FILE *csv, *rows[2]; /* the .csv, and the rows of the .mot [0] and .sto [1] */
    char csv_path[4096], rows_path[2][4096];
    double last_time_s;
    unsigned formats; /* TRAJ_CSV | TRAJ_MOT | TRAJ_STO */
    int failed;       /* a write failed: traj_end reports it */
    char *line[3];    /* one row of the .csv, .mot and .sto as it is assembled */
    size_t nrows;
};

static void traj_free(struct traj *t)
{
    if (!t) return;
    if (t->names)
        for (int i = 0; i < t->ncols; i++) free(t->names[i]);
    free(t->names);
    if (t->sto_labels)
        for (int i = 0; i < t->ncols; i++) free(t->sto_labels[i]);
    free(t->sto_labels);
    free(t->kinds);
    for (int k = 0; k < 3; k++) free(t->line[k]);
    if (t->csv) fclose(t->csv);
    for (int k = 0; k < 2; k++)
        if (t->rows[k]) fclose(t->rows[k]);
    free(t->case_name);
    free(t->stem);
    free(t);
}

/* A column label for .csv and the tab-separated OpenSim files: no comma, no white space, no
 * control character. */
static int is_clean_label(const char *s)
{
    if (!s || !s[0]) return 0;
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        if (*c <= 0x20 || *c == 0x7f || *c == ',') return 0;
    return 1;
}

/* A case name that goes into a file name: no separator, no white space, not "." or "..". */
static int is_clean_file_part(const char *s)
{
    if (strcmp(s, ".") == 0 || strcmp(s, "..") == 0) return 0;
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        if (*c <= 0x20 || *c == 0x7f || *c == '/' || *c == '\\') return 0;
    return 1;
}

/* The .csv label of column i (angles and speeds carry their unit). */
static void csv_label(const struct traj *t, int i, char *buf, size_t n)
{
    snprintf(buf, n, "%s%s", t->names[i],
             t->kinds[i] == TRAJ_ANGLE_RAD     ? "_deg"
             : t->kinds[i] == TRAJ_SPEED_RAD_S ? "_rate_deg_s"
                                               : "");
}

static char *dup_str(const char *s)
{
    char *d = malloc(strlen(s) + 1);
    if (d) strcpy(d, s);
    return d;
}

static int open_streams(struct traj *t, struct hs_error *err);

struct traj *traj_begin(struct out *o, const char *case_name, int ncols, const char *const *names,
                        const enum traj_kind *kinds, struct hs_error *err)
{
    return traj_begin_formats(o, case_name, ncols, names, kinds, TRAJ_ALL, err);
}

struct traj *traj_begin_formats(struct out *o, const char *case_name, int ncols, const char *const *names,
                                const enum traj_kind *kinds, unsigned formats, struct hs_error *err)
{
    return traj_begin_states(o, case_name, ncols, names, kinds, NULL, formats, err);
}

struct traj *traj_begin_states(struct out *o, const char *case_name, int ncols, const char *const *names,
                               const enum traj_kind *kinds, const char *const *states, unsigned formats,
                               struct hs_error *err)
{
    if (!(formats & TRAJ_ALL)) formats = TRAJ_ALL;
    if (!case_name) case_name = "";
    if (!o) {
        hs_fail(err, HS_EINTERNAL, "", 0, "", "traj_begin without a run");
        return NULL;
    }
    char where[1024];
    char file[600];
    snprintf(file, sizeof file, "trajectory%s%s.csv", case_name[0] ? "_" : "", case_name);
    out_final_path(o, file, where, sizeof where);
    if (!is_clean_file_part(case_name)) {
        hs_fail(err, HS_EINPUT, where, 0, "", "case name '%s' cannot be part of a file name", case_name);
        return NULL;
    }
    if (ncols < 1 || !names || !kinds) {
        hs_fail(err, HS_EINTERNAL, where, 0, "", "a trajectory needs at least one named column");
        return NULL;
    }
    for (int i = 0; i < ncols; i++) {
        if (!is_clean_label(names[i]) || (states && states[i] && !is_clean_label(states[i]))) {
            hs_fail(err, HS_EINPUT, where, 0, names[i] ? names[i] : "",
                    "column %d: name empty or holding a comma, white space or control character", i + 1);
            return NULL;
        }
        if (kinds[i] != TRAJ_ANGLE_RAD && kinds[i] != TRAJ_SPEED_RAD_S && kinds[i] != TRAJ_OTHER) {
            hs_fail(err, HS_EINTERNAL, where, 0, names[i], "unknown column kind %d", (int)kinds[i]);
            return NULL;
        }
    }
    struct traj *t = calloc(1, sizeof *t);
    if (!t || !(t->names = calloc((size_t)ncols, sizeof *t->names)) ||
        !(t->sto_labels = calloc((size_t)ncols, sizeof *t->sto_labels)) ||
        !(t->kinds = malloc((size_t)ncols * sizeof *t->kinds)) || !(t->case_name = dup_str(case_name)) ||
        !(t->stem = malloc(strlen(case_name) + sizeof "trajectory_")) ||
        !(t->line[0] = malloc((size_t)(ncols + 2) * FMTG_MAX + 2)) ||
        !(t->line[1] = malloc((size_t)(ncols + 2) * FMTG_MAX + 2)) ||
        !(t->line[2] = malloc((size_t)(ncols + 2) * FMTG_MAX + 2))) {
        traj_free(t);
        hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
        return NULL;
    }
    t->ncols = ncols;
    t->formats = formats & TRAJ_ALL;
    sprintf(t->stem, "trajectory%s%s", case_name[0] ? "_" : "", case_name);
    for (int i = 0; i < ncols; i++) {
        t->kinds[i] = kinds[i];
        const char *state = states && states[i] ? states[i] : names[i];
        const char *suffix = kinds[i] == TRAJ_ANGLE_RAD ? "/value" : "/speed";
        if (kinds[i] != TRAJ_OTHER && (t->sto_labels[i] = malloc(strlen(state) + 8)))
            sprintf(t->sto_labels[i], "%s%s", state, suffix);
        if (!(t->names[i] = dup_str(names[i])) || (kinds[i] != TRAJ_OTHER && !t->sto_labels[i])) {
            traj_free(t);
            hs_fail(err, HS_EINTERNAL, where, 0, "", "out of memory");
            return NULL;
        }
    }
    /* Labels must be unique as they appear in the .csv (a "<x>_deg" angle next to a column named
     * "<x>_deg"), and none may be the time column. */
    for (int i = 0; i < ncols; i++) {
        char a[300], b[300];
        csv_label(t, i, a, sizeof a);
        if (strcmp(t->names[i], "time") == 0 || strcmp(a, "time_s") == 0) {
            hs_fail(err, HS_EINPUT, where, 0, t->names[i], "column name reserved for the time column");
            traj_free(t);
            return NULL;
        }
        for (int j = 0; j < i; j++) {
            csv_label(t, j, b, sizeof b);
            /* an angle and a speed of one coordinate share its name (their labels differ) */
            int pair = t->kinds[i] != t->kinds[j] && t->kinds[i] != TRAJ_OTHER && t->kinds[j] != TRAJ_OTHER;
            if (strcmp(a, b) == 0 || (!pair && strcmp(t->names[i], t->names[j]) == 0)) {
                hs_fail(err, HS_EINPUT, where, 0, t->names[i], "column %d and column %d have the same name", j + 1,
                        i + 1);
                traj_free(t);
                return NULL;
            }
        }
    }
    if (out_claim_traj(o, case_name, &t->o, err)) {
        traj_free(t);
        return NULL;
    }
    t->o = o;
    if (open_streams(t, err)) {
        out_release_traj(o, &t->o);
        traj_free(t);
        return NULL;
    }
    return t;
}

int traj_row(struct traj *t, double time_s, const double *values, struct hs_error *err)
{
    if (!t || !values) return hs_fail(err, HS_EINTERNAL, "", 0, "", "traj_row without a trajectory or values");
    char file[700];
    snprintf(file, sizeof file, "%s.csv", t->stem);
    if (!isfinite(time_s))
        return hs_fail(err, HS_ENUMERIC, file, 0, "time_s", "row %zu: non-finite time %g", t->nrows + 1, time_s);
    for (int i = 0; i < t->ncols; i++)
        if (!isfinite(values[i]))
            return hs_fail(err, HS_ENUMERIC, file, 0, t->names[i], "non-finite value %g in column %s at t=%.9g s",
                           values[i], t->names[i], time_s);
    if (t->nrows > 0 && time_s < t->last_time_s)
        return hs_fail(err, HS_EINTERNAL, file, 0, "time_s", "time goes backwards: %.9g s after %.9g s", time_s,
                       t->last_time_s);
    if (!t->o || (!t->csv && !t->rows[0] && !t->rows[1]))
        return 0; /* an orphan (the run ended first): nowhere to write; traj_end reports it */
    /* the same numbers into the files asked for: .csv (comma), .mot angles and .sto the rest (tab);
     * each number formatted once (fmt_g7: printf's "%.7g", 7 significant digits, 1e-4 deg at 100 deg)
     * and each row written whole */
    FILE *f[3] = {t->csv, t->rows[0], t->rows[1]};
    char *end[3] = {t->line[0], t->line[1], t->line[2]};
    char tnum[2 * FMTG_MAX];
    int n = snprintf(tnum, sizeof tnum, "%.9g", time_s); /* time: 9 digits, a 1 ms row of a 600 s run */
    for (int k = 0; k < 3; k++) memcpy(end[k], tnum, (size_t)n), end[k] += n;
    for (int i = 0; i < t->ncols; i++) {
        /* the .csv and .mot in degrees (and deg/s), the .sto in SI as given (rad, rad/s) */
        int conv = t->kinds[i] != TRAJ_OTHER;
        char num[FMTG_MAX], si[FMTG_MAX];
        int len = fmt_g7(conv ? values[i] * DEG_PER_RAD : values[i], num);
        *end[0]++ = ',';
        memcpy(end[0], num, (size_t)len), end[0] += len;
        if (t->kinds[i] == TRAJ_ANGLE_RAD) {
            *end[1]++ = '\t';
            memcpy(end[1], num, (size_t)len), end[1] += len;
        }
        if (conv) {
            int ls = fmt_g7(values[i], si);
            *end[2]++ = '\t';
            memcpy(end[2], si, (size_t)ls), end[2] += ls;
        }
    }
    const char *failed_path = NULL; /* the file a write failed on (disk full, I/O error): named in full */
    int failed_errno = 0;
    for (int k = 0; k < 3; k++) {
        if (!f[k]) continue;
        *end[k]++ = '\n';
        size_t len = (size_t)(end[k] - t->line[k]);
        if ((fwrite(t->line[k], 1, len, f[k]) != len || ferror(f[k])) && !failed_path) {
            failed_errno = errno;
            failed_path = k == 0 ? t->csv_path : t->rows_path[k - 1];
        }
    }
    t->last_time_s = time_s;
    t->nrows++;
    if (failed_path) t->failed = 1;
    return failed_path ? hs_fail(err, HS_EINTERNAL, failed_path, 0, "", "write failed: %s", strerror(failed_errno))
           : t->failed ? hs_fail(err, HS_EINTERNAL, t->csv_path, 0, "", "an earlier write failed")
                       : 0;
}

static FILE *open_file(struct traj *t, const char *ext, const char *mode, char *path, size_t n, struct hs_error *err)
{
    char name[700];
    snprintf(name, sizeof name, "%s.%s", t->stem, ext);
    if (out_stage_file(t->o, name, path, n, err)) return NULL;
    FILE *f = fopen(path, mode);
    if (!f) hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot create: %s", strerror(errno));
    return f;
}

/* The .csv with its header, and the two .rows files. */
static int open_streams(struct traj *t, struct hs_error *err)
{
    if (((t->formats & TRAJ_CSV) && !(t->csv = open_file(t, "csv", "w", t->csv_path, sizeof t->csv_path, err))) ||
        ((t->formats & TRAJ_MOT) &&
         !(t->rows[0] = open_file(t, "mot.rows", "w+", t->rows_path[0], sizeof t->rows_path[0], err))) ||
        ((t->formats & TRAJ_STO) &&
         !(t->rows[1] = open_file(t, "sto.rows", "w+", t->rows_path[1], sizeof t->rows_path[1], err))))
        return err ? (int)err->status : HS_EINTERNAL;
    if (!t->csv) return 0;
    fputs("time_s", t->csv);
    for (int i = 0; i < t->ncols; i++) {
        char label[300];
        csv_label(t, i, label, sizeof label);
        fprintf(t->csv, ",%s", label);
    }
    fputc('\n', t->csv);
    return 0;
}

/* 1 when column i goes to the .mot (is_mot) or the .sto. */
static int in_file(const struct traj *t, int i, int is_mot)
{
    return is_mot ? t->kinds[i] == TRAJ_ANGLE_RAD : t->kinds[i] != TRAJ_OTHER;
}

/* The .mot (the angles, in degrees) or the .sto (the states, SI): the header, then the rows streamed so
 * far; the .rows file is removed. */
static int write_opensim(struct traj *t, int is_mot, struct hs_error *err)
{
    char path[4096];
    int k = is_mot ? 0 : 1;
    FILE *in = t->rows[k];
    t->rows[k] = NULL;
    if (fflush(in) != 0 || ferror(in)) {
        fclose(in);
        return hs_fail(err, HS_EINTERNAL, t->rows_path[k], 0, "", "write failed: %s", strerror(errno));
    }
    FILE *f = open_file(t, is_mot ? "mot" : "sto", "w", path, sizeof path, err);
    if (!f) {
        fclose(in);
        return err ? err->status : HS_EINTERNAL;
    }
    int m = 1;
    for (int i = 0; i < t->ncols; i++) m += in_file(t, i, is_mot);
    fprintf(f, "%s\nversion=1\nnRows=%zu\nnColumns=%d\ninDegrees=%s\nendheader\ntime", t->stem, t->nrows, m,
            is_mot ? "yes" : "no");
    for (int i = 0; i < t->ncols; i++)
        if (in_file(t, i, is_mot)) fprintf(f, "\t%s", is_mot ? t->names[i] : t->sto_labels[i]);
    fputc('\n', f);
    rewind(in);
    char buf[1 << 16];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, in)) > 0) fwrite(buf, 1, got, f);
    int bad_in = ferror(in);
    fclose(in);
    unlink(t->rows_path[k]);
    int rc = out_close_staged(f, path, err);
    return rc == 0 && bad_in ? hs_fail(err, HS_EINTERNAL, t->rows_path[k], 0, "", "cannot read back") : rc;
}

int traj_end(struct traj *t, struct hs_error *err)
{
    if (!t) return hs_fail(err, HS_EINTERNAL, "", 0, "", "traj_end without a trajectory");
    int rc;
    if (!t->o)
        rc = hs_fail(err, HS_EINTERNAL, t->stem, 0, "",
                     "the run was committed or aborted before this trajectory ended; nothing written");
    else {
        FILE *csv = t->csv;
        t->csv = NULL;
        rc = t->failed ? hs_fail(err, HS_EINTERNAL, t->csv_path, 0, "", "a write failed during the run") : 0;
        if (csv) {
            if (rc == 0) rc = out_close_staged(csv, t->csv_path, err);
            else fclose(csv);
        }
        if (rc == 0 && t->rows[0]) rc = write_opensim(t, 1, err);
        if (rc == 0 && t->rows[1]) rc = write_opensim(t, 0, err);
        out_release_traj(t->o, &t->o);
    }
    traj_free(t);
    return rc;
}
