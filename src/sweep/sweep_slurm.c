/* sweep_slurm.c: a sweep as a Slurm job array (sweep.h, --slurm): DIR/sweep.sbatch, whose tasks run
 * `handsim sweep SWEEP -o DIR --task N --chunk C`, and DIR/collect.sh, which collects once they are done.
 * Every path goes into the scripts shell-quoted; a path sbatch would read itself (#SBATCH lines) is
 * refused unless it holds only characters that cannot end its quote. */
#include "fsutil.h"
#include "owned.h"
#include "sweep.h"
#include "sweep_internal.h"
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* 'text' quoted for the shell */
static void sq(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'') fputs("'\\''", f);
        else fputc(*s, f);
    }
    fputc('\'', f);
}

/* A path or name with a control character (a line break above all) cannot go into a generated
 * script or scene file: a newline in a comment line would start a command. */
int sweep_has_control(const char *s)
{
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        if (*c < 0x20 || *c == 0x7f) return 1;
    return 0;
}

/* Characters an #SBATCH line can carry inside double quotes: sbatch reads those lines itself (no
 * shell), so the shell's quoting does not apply and anything that could end the quote is refused. */
int sweep_slurm_path_ok(const char *s)
{
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
              strchr(" /._+,=@:~-", *c)))
            return 0;
    return 1;
}

/* The job name: the sweep's name with everything but letters, digits, '_', '-' and '.' as '_'. */
static void job_name(const char *name, char *out, size_t n)
{
    size_t o = 0;
    for (const unsigned char *c = (const unsigned char *)name; *c && o + 1 < n; c++)
        out[o++] = (char)(((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
                           *c == '_' || *c == '-' || *c == '.')
                              ? *c
                              : '_');
    out[o] = '\0';
}

int sweep_slurm_write(const struct sweep *sw, const char *dir, const char *exe, const char *data, int draws,
                      enum sweep_design design, const char *sweep_abs, int chunk, struct hs_error *err)
{
    int ntasks = (sw->nvariants + chunk - 1) / chunk;
    char path[PATH_MAX + 32], logdir[PATH_MAX + 16], job[128];
    if (!sweep_slurm_path_ok(dir))
        return hs_fail(err, HS_EINPUT, dir, 0, "-o",
                       "a Slurm script cannot name this folder in its #SBATCH lines (letters, digits, spaces and "
                       "/._+,=@:~- only)");
    if (sweep_has_control(sweep_abs) || sweep_has_control(exe) || sweep_has_control(data))
        return hs_fail(err, HS_EINPUT, sweep_abs, 0, "",
                       "a path with a line break or control character cannot go "
                       "into a Slurm script");
    job_name(sw->name, job, sizeof job);
    snprintf(logdir, sizeof logdir, "%s/slurm", dir);
    if (own_note(sw->own, "dir", logdir) || fs_mkdir_p(logdir, 0, NULL, 0))
        return hs_fail(err, HS_EINTERNAL, logdir, 0, "", "cannot create: %s", strerror(errno));
    /* the logs Slurm writes where the scripts say */
    for (int t = 0; t <= ntasks; t++) {
        char lp[PATH_MAX + 48];
        if (t < ntasks) snprintf(lp, sizeof lp, "%.4000s/task_%d.log", logdir, t);
        else snprintf(lp, sizeof lp, "%.4000s/collect.log", logdir);
        if (own_note(sw->own, "any", lp))
            return hs_fail(err, HS_EINTERNAL, lp, 0, "", "cannot record it: %s", strerror(errno));
    }
    for (int which = 0; which < 2; which++) {
        char *text = NULL;
        size_t len = 0;
        FILE *f = open_memstream(&text, &len);
        if (!f) return hs_fail(err, HS_EINTERNAL, dir, 0, "", "out of memory");
        fprintf(f, "#!/bin/bash\n");
        if (which == 0) {
            /* the folder in the comments is shell-quoted: the submit line is meant to be copied */
            fprintf(f,
                    "# Slurm job array of the handsim sweep %s: %d variants in %d tasks of at most %d.\n"
                    "# Submit with the collect step after it (from the sweep's folder):\n"
                    "#   jid=$(sbatch --parsable sweep.sbatch) && sbatch --dependency=afterany:$jid collect.sh\n"
                    "# Without Slurm: SLURM_ARRAY_TASK_ID=N bash sweep.sbatch for N = 0..%d, then bash collect.sh.\n"
                    "# A task that runs again skips its variants that are already done.\n# Folder: ",
                    job, sw->nvariants, ntasks, chunk, ntasks - 1);
            sq(f, dir);
            fprintf(f,
                    "\n#SBATCH --job-name=handsim-%s\n#SBATCH --array=0-%d\n#SBATCH --ntasks=1\n#SBATCH "
                    "--cpus-per-task=%d\n"
                    "#SBATCH --time=%s\n#SBATCH --output=\"%s/task_%%a.log\"\n",
                    job, ntasks - 1, sw->slurm_cpus, sw->slurm_time, logdir);
        } else {
            fprintf(f,
                    "# The collect step of the handsim sweep %s: aggregates DIR/runs into sweep.tsv and summary.md\n"
                    "# once the array is done (sbatch --dependency=afterany:<array job id> collect.sh, or bash "
                    "collect.sh).\n",
                    job);
            fprintf(f,
                    "#SBATCH --job-name=handsim-%s-collect\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
                    "#SBATCH --time=00:30:00\n#SBATCH --output=\"%s/collect.log\"\n",
                    job, logdir);
        }
        if (sw->slurm_partition[0]) fprintf(f, "#SBATCH --partition=%s\n", sw->slurm_partition);
        fprintf(f, "set -u\nexport HANDSIM_DATA=");
        sq(f, data);
        fprintf(f, "\nexec ");
        sq(f, exe);
        fprintf(f, " sweep ");
        sq(f, sweep_abs);
        fprintf(f, " -o ");
        sq(f, dir);
        if (draws) fprintf(f, " --draws %d", draws);
        if (design) fprintf(f, " --design %s", design == SWEEP_SOBOL ? "sobol" : design == SWEEP_OAT ? "oat" : "rank");
        if (which == 0)
            fprintf(f,
                    " --task \"${SLURM_ARRAY_TASK_ID:?set by sbatch --array, or by hand}\" --chunk %d"
                    " --jobs \"${SLURM_CPUS_PER_TASK:-%d}\" --quiet\n",
                    chunk, sw->slurm_cpus);
        else fprintf(f, " --collect\n");
        fclose(f);
        snprintf(path, sizeof path, "%s/%s", dir, which == 0 ? "sweep.sbatch" : "collect.sh");
        int w = own_write(sw->own, path, text, len);
        free(text);
        if (w || chmod(path, 0777 & ~fs_umask()))
            return hs_fail(err, HS_EINTERNAL, path, 0, "", "cannot write: %s", strerror(errno));
    }
    printf("wrote %s/sweep.sbatch (%d array tasks of at most %d variants) and %s/collect.sh\n"
           "submit: jid=$(sbatch --parsable '%s/sweep.sbatch') && sbatch --dependency=afterany:$jid '%s/collect.sh'\n",
           dir, ntasks, chunk, dir, dir, dir);
    return HS_OK;
}
