/* main.c: the handsim command line. Parses, dispatches, prints fatal errors; the only exit(). */
#include "error.h"
#include "hand.h"
#include "kin.h"
#include "model.h"
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef HANDSIM_VERSION
#define HANDSIM_VERSION "0.0.0"
#endif
#ifndef HANDSIM_GITREV
#define HANDSIM_GITREV "unknown"
#endif

/* The data folder (holding scenes/hand and muscles): $HANDSIM_DATA, else the folder above the
 * build folder the binary lives in, else the current folder. */
static void data_dir(char *out, size_t n)
{
    const char *env = getenv("HANDSIM_DATA");
    if (env && env[0]) { snprintf(out, n, "%s", env); return; }
    char exe[PATH_MAX];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len > 0) {
        exe[len] = '\0';
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = '\0';                       /* .../build */
            slash = strrchr(exe, '/');
            if (slash) {
                *slash = '\0';                   /* repository root */
                char probe[PATH_MAX + 32];
                snprintf(probe, sizeof probe, "%s/scenes/hand/segments.tsv", exe);
                if (access(probe, R_OK) == 0) { snprintf(out, n, "%s", exe); return; }
            }
        }
    }
    snprintf(out, n, ".");
}

static int fail(const struct hs_error *err)
{
    char buf[1400];
    hs_error_format(err, buf, sizeof buf);
    fprintf(stderr, "handsim: %s\n", buf);
    return err->status ? (int)err->status : 1;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: handsim COMMAND [options]\n"
            "commands:\n"
            "  pose [--deg DOF=ANGLE ...] [--hand-length-cm L] [--hand-breadth-cm B]\n"
            "        print segment endpoints and fingertips (cm, palm frame) at the given joint angles\n"
            "        (degrees; DOFs: CMC_flex CMC_add MP_flex IP_flex MCP_flex MCP_add PIP_flex DIP_flex;\n"
            "        all 0 when none are given)\n"
            "  --version, --help\n");
}

static int cmd_pose(int argc, char **argv)
{
    double q[DOF_COUNT] = {0}, hl = 19, hb = 9;
    struct hs_error err = {0};
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0) { usage(stdout); return 0; }
        if ((strcmp(a, "--hand-length-cm") == 0 || strcmp(a, "--hand-breadth-cm") == 0) && i + 1 < argc) {
            char *end;
            double v = strtod(argv[++i], &end);
            if (*end) return fail(&(struct hs_error){HS_EINPUT, "", 0, "", "not a number"}), 2;
            if (a[7] == 'l') hl = v; else hb = v;
            continue;
        }
        if (strcmp(a, "--deg") == 0) continue;   /* the DOF=ANGLE words may follow it */
        const char *eq = strchr(a, '=');
        if (!eq) {
            hs_fail(&err, HS_EINPUT, "", 0, a, "expected DOF=ANGLE_DEG (see handsim pose --help)");
            return fail(&err);
        }
        char name[64];
        snprintf(name, sizeof name, "%.*s", (int)(eq - a), a);
        int d = hs_dof_from_name(name);
        char *end;
        double v = strtod(eq + 1, &end);
        if (d < 0) { hs_fail(&err, HS_EINPUT, "", 0, name, "unknown degree of freedom"); return fail(&err); }
        if (*end || end == eq + 1) { hs_fail(&err, HS_EINPUT, "", 0, name, "'%s' is not an angle in degrees", eq + 1); return fail(&err); }
        q[d] = v * HS_DEG;
    }
    char dir[PATH_MAX];
    data_dir(dir, sizeof dir);
    static struct hand_model m;
    if (model_load_geometry(&m, dir, hl / 100, hb / 100, &err)) return fail(&err);
    struct hand_pose p;
    kin_forward(&m, q, &p);
    printf("# handsim pose: palm frame, cm (X distal, Y palmar, Z radial); hand %.1f x %.1f cm\n", hl, hb);
    printf("# angles (deg):");
    for (int d = 0; d < DOF_COUNT; d++) printf(" %s=%g", hs_dof_name[d], q[d] / HS_DEG);
    printf("\nsegment\tproximal_x\tproximal_y\tproximal_z\tdistal_x\tdistal_y\tdistal_z\tdiameter\n");
    for (int s = 0; s < SEG_COUNT; s++) {
        double dl[3] = {m.seg[s].length_m, 0, 0}, e[3];
        kin_point(&p, s, dl, e);
        const double *o = p.seg[s].origin_m;
        printf("%s\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\t%.3f\n", hs_segment_name[s], 100 * o[0], 100 * o[1],
               100 * o[2], 100 * e[0], 100 * e[1], 100 * e[2], 200 * m.seg[s].radius_m);
    }
    printf("fingertip\tx\ty\tz\n");
    static const char *const dn[DIGIT_COUNT] = {"thumb", "index"};
    for (int d = 0; d < DIGIT_COUNT; d++)
        printf("%s\t%.3f\t%.3f\t%.3f\n", dn[d], 100 * p.tip_m[d][0], 100 * p.tip_m[d][1], 100 * p.tip_m[d][2]);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("handsim %s (git %s)\n", HANDSIM_VERSION, HANDSIM_GITREV);
        return 0;
    }
    if (strcmp(argv[1], "pose") == 0) return cmd_pose(argc - 2, argv + 2);
    fprintf(stderr, "handsim: unknown command '%s' (handsim --help lists them)\n", argv[1]);
    return 2;
}
