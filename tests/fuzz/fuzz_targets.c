/* fuzz_targets.c: see fuzz_targets.h. */
#include "fuzz_targets.h"
#include "excitation.h"
#include "fsutil.h"
#include "plan_internal.h"
#include "model.h"
#include "pad.h"
#include "passive.h"
#include "scene.h"
#include "sweep.h"
#include "table.h"
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *const fuzz_table_path[FUZZ_NTABLES] = {
    "scenes/hand/segments.tsv", "scenes/hand/bases.tsv",    "scenes/hand/joints.tsv", "muscles/muscles.tsv",
    "muscles/moment_arms.tsv",  "muscles/tendons.tsv",      "muscles/geometric.tsv",  "scenes/hand/passive.tsv",
    "scenes/hand/pads.tsv",     "scenes/hand/friction.tsv", "scenes/hand/contact.tsv"};

static char tmp_dir[256]; /* "" until fuzz_init */
static char data_root[512];

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    char *buf = NULL;
    size_t n = 0, cap = 0;
    for (;;) {
        if (n == cap) {
            cap = cap ? 2 * cap : 4096;
            char *b = realloc(buf, cap);
            if (!b) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = b;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    fclose(f);
    *len = n;
    return buf;
}

static int spit(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    int ok = fwrite(data, 1, len, f) == len;
    return fclose(f) == 0 && ok ? 0 : -1;
}

static void path_in(char *out, size_t n, const char *dir, const char *rel) { snprintf(out, n, "%s/%s", dir, rel); }

int fuzz_init(const char *data_dir)
{
    if (tmp_dir[0]) return 0;
    snprintf(data_root, sizeof data_root, "%s", data_dir);
    const char *t = getenv("TMPDIR");
    snprintf(tmp_dir, sizeof tmp_dir, "%s/handsim-fuzz-XXXXXX", t && t[0] ? t : "/tmp");
    if (!mkdtemp(tmp_dir)) {
        perror("fuzz_init: mkdtemp");
        tmp_dir[0] = '\0';
        return -1;
    }
    char p[1024];
    static const char *const sub[] = {"hand", "scenes", "scenes/hand", "muscles", "scenes/sweeps"};
    for (int i = 0; i < 5; i++) {
        path_in(p, sizeof p, tmp_dir, sub[i]);
        if (mkdir(p, 0700)) {
            perror(p);
            return -1;
        }
    }
    char src[1024];
    size_t len;
    path_in(src, sizeof src, data_dir, "scenes/hand/default.cfg");
    char *d = slurp(src, &len);
    if (!d) {
        fprintf(stderr, "fuzz_init: cannot read %s\n", src);
        return -1;
    }
    path_in(p, sizeof p, tmp_dir, "hand/default.cfg");
    int rc = spit(p, d, len);
    path_in(p, sizeof p, tmp_dir, "scenes/hand/default.cfg"); /* for the scenes' own include */
    if (!rc) rc = spit(p, d, len);
    free(d);
    if (rc) return -1;
    /* the live scenes, the bases a sweep file in scenes/sweeps/ names as ../NAME.cfg */
    path_in(src, sizeof src, data_dir, "scenes");
    DIR *sd = opendir(src);
    for (struct dirent *e; sd && (e = readdir(sd));) {
        size_t L = strlen(e->d_name);
        if (L < 5 || strcmp(e->d_name + L - 4, ".cfg") != 0) continue;
        char a[1400], b[1400];
        snprintf(a, sizeof a, "%s/%s", src, e->d_name);
        snprintf(b, sizeof b, "%s/scenes/%s", tmp_dir, e->d_name);
        char *body = slurp(a, &len);
        if (!body || spit(b, body, len)) {
            free(body);
            closedir(sd);
            return -1;
        }
        free(body);
    }
    if (sd) closedir(sd);
    for (int k = 0; k < FUZZ_NTABLES; k++) { /* the data folder a sweep's base scene names */
        path_in(src, sizeof src, data_dir, fuzz_table_path[k]);
        char *body = slurp(src, &len);
        if (!body) {
            fprintf(stderr, "fuzz_init: cannot read %s\n", src);
            return -1;
        }
        path_in(p, sizeof p, tmp_dir, fuzz_table_path[k]);
        rc = spit(p, body, len);
        free(body);
        if (rc) return -1;
    }
    return 0;
}

static void plan_template_free(void);

void fuzz_fini(void)
{
    plan_template_free();
    if (!tmp_dir[0]) return;
    fs_remove_tree(tmp_dir, NULL, 0); /* never follows links */
    tmp_dir[0] = '\0';
}

/* x to a quarter of an octave (sign kept, 0 kept): hands that differ by less build the same kind
 * of model (the loader's range checks already bound every value). */
static double bucket(double x) { return x == 0 || !isfinite(x) ? x : copysign(exp2(round(4 * log2(fabs(x))) / 4), x); }

/* Has this process already built a model from a hand like spec? model_load costs milliseconds
 * (most of them the passive data's checks, the same for every hand), which bound the harness to a
 * few hundred inputs a second; building a hand like one built before exercises nothing new. So
 * each kind of hand is built once: the same passive level and surgeries (kind, joint, muscle,
 * which arms set), and sizes, strength, firing period, angles and arms within a quarter octave
 * (bucket). The first input of a kind builds it, so a crash reproduces from that input alone. */
static int hand_seen(const struct model_spec *spec)
{
    enum { NSLOT = 1 << 16 };
    static uint64_t slot[NSLOT];
    uint64_t h = 0xcbf29ce484222325ULL;
#define MIX(x)                                                            \
    do {                                                                  \
        uint64_t b_ = 0;                                                  \
        memcpy(&b_, &(x), sizeof b_ < sizeof(x) ? sizeof b_ : sizeof(x)); \
        h = (h ^ b_) * 0x100000001b3ULL;                                  \
    } while (0)
#define MIXD(x)                \
    do {                       \
        double d_ = bucket(x); \
        MIX(d_);               \
    } while (0)
    uint64_t level = (uint64_t)spec->passive_level, ns = (uint64_t)spec->nsurgeries;
    MIXD(spec->hand_length_m);
    MIXD(spec->hand_breadth_m);
    MIX(level);
    MIXD(spec->firing_period_s);
    MIXD(spec->strength_scale);
    MIX(ns);
    for (int i = 0; i < spec->nsurgeries && i < MAX_SURGERIES; i++) {
        const struct surgery *sg = &spec->surgery[i];
        uint64_t k = (uint64_t)sg->kind, d = (uint64_t)sg->dof, mu = (uint64_t)sg->muscle;
        MIX(k);
        MIX(d);
        MIXD(sg->angle_rad);
        MIX(mu);
        for (int j = 0; j < DOF_COUNT; j++) {
            uint64_t set = (uint64_t)sg->set[j];
            MIX(set);
            MIXD(sg->arm_m[j]);
        }
    }
#undef MIX
#undef MIXD
    if (h == 0) h = 1;
    for (uint64_t i = h % NSLOT, n = 0; n < NSLOT; i = (i + 1) % NSLOT, n++) {
        if (slot[i] == h) return 1;
        if (slot[i] == 0) {
            slot[i] = h;
            return 0;
        }
    }
    return 0; /* full: build it */
}

int fuzz_scene_one(const uint8_t *data, size_t size)
{
    /* in memory: the input as the text of a scene, its includes looked up in the private folder */
    char *text = malloc(size + 1);
    if (!text) return -1;
    memcpy(text, data, size);
    text[size] = '\0';
    static struct scene sc;
    static struct hand_model m;
    struct hs_error err = {0};
    int rc = scene_load_text(text, size, "fuzz.cfg", tmp_dir, data_root, &sc, &err);
    if (rc == HS_OK) {
        char *resolved = scene_resolved_text(&sc);
        free(resolved);
        int first = 1;
        for (int c = 0; c < sc.ncases; c++) {
            struct model_spec spec;
            struct environment env;
            int r = scene_case_hand(&sc, c, &spec, &err);
            if (!r) r = scene_case_object(&sc, c, &env, &err);
            if (!r && first && !hand_seen(&spec)) {
                r = model_load(&m, &spec, &err);
                first = 0;
                if (!r) (void)env_palm_overlap(&m, &env, NULL); /* the palm check of the palmar runner */
            }
            if (r && !rc) rc = r;
        }
        int r = hand_seen(&sc.hand) ? HS_OK : model_load(&m, &sc.hand, &err);
        if (r && !rc) rc = r;
    }
    scene_free(&sc);
    free(text);
    return rc;
}

int fuzz_tables_one(const uint8_t *data, size_t size)
{
    if (size < 1) return -1;
    int k = data[0] % FUZZ_NTABLES;
    const char *text = (const char *)data + 1;
    size_t len = size - 1;
    /* in memory: the bytes as table k's text, first through the reader alone ... */
    char path[1024];
    path_in(path, sizeof path, data_root, fuzz_table_path[k]);
    struct hs_error err = {0};
    struct table *t = NULL;
    int rc = table_load_text(text, len, path, &t, &err);
    if (rc == HS_OK) {
        for (int r = 0; r < t->nrows; r++)
            for (int c = 0; c < t->ncols; c++) {
                double v;
                table_double_or(t, r, c, 0.0, &v, &err);
                (void)table_find(t, c, table_cell(t, r, c));
            }
        (void)table_col(t, "abbr", &err);
    }
    table_free(t);
    /* ... then through the loader of table k, which finds them under the path it builds for that
     * table (table_memory_set) and reads every other table from the repository's own files. The
     * loader that reads table k, not the whole model: model_load costs milliseconds in the passive
     * data's checks whatever table changed. The geometry tables (0-2) go through
     * model_load_geometry, the passive (7), pad (8) and friction (9) tables through their own
     * loaders, the muscle tables (3-6) and the contact shapes (10), read only inside model_load,
     * through model_load. */
    table_memory_set(path, text, len);
    static struct hand_model m;
    struct model_spec spec;
    model_spec_default(&spec);
    snprintf(spec.data_dir, sizeof spec.data_dir, "%s", data_root);
    int r2;
    static struct passive_params pp[PASSIVE_LEVEL_COUNT][DOF_COUNT];
    static struct pad_params pads[PAD_COUNT];
    static double dmax[PAD_COUNT];
    static struct friction_params fr;
    if (k <= 2) r2 = model_load_geometry(&m, data_root, spec.hand_length_m, spec.hand_breadth_m, &err);
    else if (k == 7) r2 = passive_load(path, pp, &err);
    else if (k == 8) r2 = pad_load_range(path, pads, dmax, &err);
    else if (k == 9) r2 = friction_load(path, &fr, &err);
    else r2 = model_load(&m, &spec, &err);
    table_memory_set(NULL, NULL, 0);
    return rc ? rc : r2;
}

int fuzz_sweep_one(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return -1;
    memcpy(text, data, size);
    text[size] = '\0';
    char path[1024];
    path_in(path, sizeof path, tmp_dir, "scenes/sweeps/fuzz.cfg"); /* named, never written */
    static struct sweep sw;
    struct hs_error err = {0};
    int rc = sweep_load_text(text, size, path, tmp_dir, &sw, &err);
    if (rc == HS_OK) {
        /* every value as the tables and scene files would show it */
        char val[96];
        for (int v = 0; v < sw.nvariants && v < 64; v++)
            for (int p = 0; p < sw.nparams; p++) sweep_value_text(sweep_value_of(&sw, v, p), val, sizeof val);
        (void)sweep_variant_has_data(&sw);
    }
    sweep_free(&sw);
    free(text);
    return rc;
}

int fuzz_excitation_one(const uint8_t *data, size_t size)
{
    if (size < 1) return -1;
    double act_max = 1 - data[0] / 512.0;
    struct excitation e;
    struct hs_error err = {0};
    int rc = excitation_load_text((const char *)data + 1, size - 1, "fuzz.csv", act_max, &e, &err);
    if (rc == HS_OK) {
        double a[MUS_COUNT] = {0};
        const double t[] = {-1, 0, e.t_s[0], e.t_s[e.nrows - 1], 0.5 * (e.t_s[0] + e.t_s[e.nrows - 1]), 1e300};
        for (size_t k = 0; k < sizeof t / sizeof t[0]; k++) {
            excitation_eval(&e, t[k], a);
            for (int u = 0; u < MUS_COUNT; u++)
                if (!(a[u] >= 0 && a[u] <= act_max)) abort(); /* the reader's own bound, interpolated */
        }
    }
    excitation_free(&e);
    return rc;
}

/* The shipped profile and the protocols a plan's units run, read once: they do not depend on the
 * input, and reading them (four scene files, parsed) for every input would bound the harness to a
 * few hundred inputs a second. Each plan input gets them as shallow copies, taken back before plan_free. */
static struct plan plan_template;
static int plan_template_state; /* 0 not read, 1 read, -1 failed */

static int plan_template_get(void)
{
    if (plan_template_state) return plan_template_state;
    char profile[1024];
    path_in(profile, sizeof profile, data_root, "scenes/plans/tetraplegic_high.cfg");
    struct hs_error err = {0};
    int rc = plan_read_profile(profile, data_root, &plan_template, &err);
    if (!rc) rc = plan_read_protocols(data_root, &plan_template, &err);
    if (rc) fprintf(stderr, "fuzz_plan: the shipped profile or protocols do not read: %s\n", err.msg);
    return plan_template_state = rc ? -1 : 1;
}

int fuzz_plan_one(const uint8_t *data, size_t size)
{
    if (size < 1 || plan_template_get() < 0) return -1;
    int is_plan = data[0] & 1;
    char path[1024];
    path_in(path, sizeof path, tmp_dir, is_plan ? "fuzz_plan.cfg" : "fuzz_profile.cfg");
    if (spit(path, data + 1, size - 1)) return -1;
    static struct plan p;
    memset(&p, 0, sizeof p);
    struct hs_error err = {0};
    int rc;
    if (!is_plan) {
        rc = plan_read_profile(path, data_root, &p, &err);
        plan_free(&p);
        unlink(path);
        return rc;
    }
    p.hand = plan_template.hand, p.hand_surgeries = plan_template.hand_surgeries;
    memcpy(p.protocol, plan_template.protocol, sizeof p.protocol);
    rc = plan_read_plan(path, data_root, &p, &err);
    if (!rc) {
        for (int t = 0; t < p.ntask; t++) {
            for (int i = 0; i < p.nint; i++)
                for (int k = 0; k < (p.task[t].nobj ? p.task[t].nobj : 1); k++) {
                    struct sbuf b = {0};
                    plan_scene_text(&p, &p.task[t], &p.iv[i], k, &b);
                    free(b.p);
                }
            for (int i = 0; i < p.nint; i++) {
                struct sbuf b = {0};
                plan_sweep_text(&p, &p.task[t], &p.iv[i], &b);
                free(b.p);
            }
        }
    }
    memset(&p.hand, 0, sizeof p.hand), memset(&p.hand_surgeries, 0, sizeof p.hand_surgeries);
    memset(p.protocol, 0, sizeof p.protocol); /* the template's: not freed here */
    plan_free(&p);
    unlink(path);
    return rc;
}

static void plan_template_free(void)
{
    if (plan_template_state > 0) plan_free(&plan_template);
    memset(&plan_template, 0, sizeof plan_template);
    plan_template_state = 0;
}
