/* bench_step.c: simulated seconds per wall-clock second of the hand grasping a free cylinder at the
 * default step (palmar_dynamic case 4: 6 cm, 0.9 kg), of bare ODE stepping the hand's bodies and
 * joints with no custom forces (part "bare": the six segments alone, the floor; "bare_object":
 * with the cylinder and its table joints too, the grasp's bodies), and of MuJoCo stepping the exported model of the same grasp (handsim
 * export --mjcf: the same object, dt = 1 ms, MuJoCo's default semi-implicit Euler; the neural inputs
 * held as the actuators' controls, the activations starting where handsim's do), measured in the same
 * run. Each figure is the median of 5 runs of 2 simulated seconds. Prints "figure value unit" lines
 * for scripts/bench; bench/stages counts instructions per stage with it under callgrind. */
#include "dynamics.h"
#include "export.h"
#include "model.h"
#include "sim.h"
#include "statics.h"
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <mujoco/mujoco.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* FNV-1a over n bytes */
static uint64_t fnv1a(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The exported model of the grasp (handsim export --mjcf), loaded once; NULL after a message */
static mjModel *load_mujoco(const struct hand_model *m, const struct environment *env, double dt, struct hs_error *err)
{
    char xml[] = "/tmp/handsim-bench-XXXXXX";
    int fd = mkstemp(xml);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f || export_mjcf(f, m, env, dt, NULL, "bench_step's grasp", err) || fclose(f)) {
        fprintf(stderr, "bench_step: cannot write the MuJoCo model %s\n", xml);
        return NULL;
    }
    char msg[1000] = "";
    mjModel *mm = mj_loadXML(xml, NULL, msg, sizeof msg);
    unlink(xml);
    if (!mm) {
        fprintf(stderr, "bench_step: MuJoCo: %s\n", msg);
        return NULL;
    }
    /* MuJoCo's default solver, as this benchmark has always timed it: the export's no-slip pass (which
     * a held grasp needs, docs/export.md) would add its own cost to MuJoCo's figure */
    mm->opt.noslip_iterations = 0;
    return mm;
}

/* handsim's grasp from q0, a0: nsteps of dt; simulated s per wall s (-1: failed). Adds the pads in
 * contact per step to *contacts and the end state's bits (angles, rates, pad forces, the object) to
 * *hash: a change meant to be only faster must leave them as they were. */
static double run_hand(const struct hand_model *m, const struct environment *env, enum sim_integrator integrator,
                       const double q0[DOF_COUNT], const double a0[MUS_COUNT], int nsteps, double dt, double *contacts,
                       uint64_t *hash)
{
    struct sim s;
    struct hs_error err = {0};
    if (sim_init(&s, m, env, q0, a0, &err)) {
        fprintf(stderr, "bench_step: %s\n", err.msg);
        return -1;
    }
    s.integrator = integrator;
    s.s.alpha[MUS_EI] = 0, s.s.alpha[MUS_FDS] = 0.757;
    double t0 = now();
    for (int i = 0; i < nsteps; i++) {
        if (sim_step(&s, dt, &err)) {
            fprintf(stderr, "bench_step: %s\n", err.msg);
            return -1;
        }
        for (int p = 0; p < PAD_COUNT; p++) *contacts += s.s.pad_normal_N[p] > 0;
    }
    double speed = nsteps * dt / (now() - t0);
    const struct hand_state *e = &s.s;
    *hash = fnv1a(*hash, e->q_rad, sizeof e->q_rad);
    *hash = fnv1a(*hash, e->qd_rad_s, sizeof e->qd_rad_s);
    *hash = fnv1a(*hash, e->pad_normal_N, sizeof e->pad_normal_N);
    *hash = fnv1a(*hash, e->pad_force_N, sizeof e->pad_force_N);
    *hash = fnv1a(*hash, &e->obj, sizeof e->obj);
    sim_free(&s);
    return speed;
}

/* bare ODE stepping the hand's bodies and joints from q0 with no custom forces; with env, the object
 * and its table joints as well (the grasp's bodies) */
static double run_bare(const struct hand_model *m, const struct environment *env, const double q0[DOF_COUNT],
                       int nsteps, double dt)
{
    struct hs_error err = {0};
    const struct dyn_object none = {0}, obj = env ? sim_dyn_object(m, env) : none;
    struct dyn *d = dyn_create(m, &obj, &err);
    if (!d) {
        fprintf(stderr, "bench_step: %s\n", err.msg);
        return -1;
    }
    struct dyn_inputs in;
    memset(&in, 0, sizeof in);
    double still[DOF_COUNT] = {0};
    dyn_set_posture(d, q0, still);
    double t0 = now();
    for (int i = 0; i < nsteps; i++) dyn_step(d, &in, dt, NULL);
    double speed = nsteps * dt / (now() - t0);
    dyn_destroy(d);
    return speed;
}

/* MuJoCo stepping the exported grasp from q0, the activations a0, the neural inputs held as the
 * actuators' controls; adds its contacts per step and its warnings */
static double run_mujoco(const mjModel *mm, const double q0[DOF_COUNT], const double a0[MUS_COUNT], int nsteps,
                         double dt, double *contacts, int *warnings)
{
    mjData *md = mj_makeData(mm);
    for (int q = 0; q < DOF_COUNT; q++) md->qpos[mm->jnt_qposadr[mj_name2id(mm, mjOBJ_JOINT, hs_dof_name[q])]] = q0[q];
    /* every actuator has an activation state, in actuator order (all are dyntype filter) */
    for (int u = 0; u < MUS_COUNT; u++) {
        int a = mj_name2id(mm, mjOBJ_ACTUATOR, hs_muscle_abbr[u]);
        if (a < 0) continue;
        md->act[a] = a0[u];
        md->ctrl[a] = u == MUS_EI ? 0 : u == MUS_FDS ? 0.757 : a0[u];
    }
    mj_forward(mm, md);
    double t0 = now();
    for (int i = 0; i < nsteps; i++) {
        mj_step(mm, md);
        *contacts += md->ncon;
    }
    double speed = nsteps * dt / (now() - t0);
    for (int w = 0; w < mjNWARNING; w++) *warnings += md->warning[w].number;
    mj_deleteData(md);
    return speed;
}

int main(int argc, char **argv)
{
    const char *data = argc > 1 ? argv[1] : ".";
    /* argv[2]: "hand", "hand2" (the grasp with the second-order step, src/step/scheme2.c), "bare",
     * "bare_object" or "mujoco"
     * runs only that part (for instruction counts under callgrind); argv[3]: the runs (default 5: one is
     * enough for counts, every run being the same) */
    const char *only = argc > 2 ? argv[2] : "";
    int do_hand = !only[0] || strcmp(only, "hand") == 0 || strcmp(only, "hand2") == 0;
    const int bare_object = strcmp(only, "bare_object") == 0;
    const int do_bare = !only[0] || strcmp(only, "bare") == 0 || bare_object;
    const int do_mujoco = !only[0] || strcmp(only, "mujoco") == 0;
    const enum sim_integrator integrator = strcmp(only, "hand2") == 0 ? SIM_SECOND_ORDER : SIM_JOINT_SPACE;
    const int reps = argc > 3 && atoi(argv[3]) > 0 && atoi(argv[3]) <= 5 ? atoi(argv[3]) : 5;
    static struct hand_model m;
    struct model_spec sp;
    model_spec_default(&sp);
    snprintf(sp.data_dir, sizeof sp.data_dir, "%s", data);
    struct hs_error err = {0};
    if (model_load(&m, &sp, &err)) {
        fprintf(stderr, "bench_step: %s: %s\n", err.file, err.msg);
        return 1;
    }
    const double dt = 1e-3, T = 2.0;
    const int nsteps = (int)(T / dt);
    struct environment env = environment_default(); /* every pad may touch */
    env.kind = ENV_FREE_CYLINDER;
    env.radius_m = 0.03, env.length_m = 0.12, env.mass_kg = 0.9;
    env.centre_m[0] = 0.105, env.centre_m[1] = 0.048, env.centre_m[2] = 0.02;
    double hand[5], bare[5], mujoco[5], contacts = 0, mj_contacts = 0;
    uint64_t state_hash = 1469598103934665603ull;
    int mj_warnings = 0;
    mjModel *mm = do_mujoco ? load_mujoco(&m, &env, dt, &err) : NULL;
    if (do_mujoco && !mm) return 1;
    for (int k = 0; k < reps; k++) {
        double q0[DOF_COUNT] = {0}, a0[MUS_COUNT] = {0};
        a0[MUS_EPB] = 0.5, a0[MUS_APB] = 0.3, a0[MUS_EI] = 0.18;
        /* the opened hand resting against the cylinder, as palmar_dynamic starts */
        struct environment fixed = env;
        fixed.kind = ENV_FIXED_CYLINDER;
        struct static_result sr;
        if (statics_solve(&m, &fixed, a0, q0, &sr, &err)) {
            fprintf(stderr, "bench_step: %s\n", err.msg);
            return 1;
        }
        memcpy(q0, sr.q_rad, sizeof q0);
        hand[k] = bare[k] = mujoco[k] = 0;
        if (do_hand && (hand[k] = run_hand(&m, &env, integrator, q0, a0, nsteps, dt, &contacts, &state_hash)) < 0)
            return 1;
        if (do_bare && (bare[k] = run_bare(&m, bare_object ? &env : NULL, q0, nsteps, dt)) < 0) return 1;
        if (do_mujoco) mujoco[k] = run_mujoco(mm, q0, a0, nsteps, dt, &mj_contacts, &mj_warnings);
    }
    if (mm) mj_deleteModel(mm);
    qsort(hand, reps, sizeof *hand, cmp);
    qsort(bare, reps, sizeof *bare, cmp);
    qsort(mujoco, reps, sizeof *mujoco, cmp);
    printf("grasp_sim_s_per_wall_s\t%.1f\tsim s/s\n", hand[reps / 2]);
    printf("bare_ode_sim_s_per_wall_s\t%.1f\tsim s/s\n", bare[reps / 2]);
    printf("step_cost_ratio_vs_bare_ode\t%.2f\tx\n", bare[reps / 2] / hand[reps / 2]);
    printf("grasp_mean_pads_in_contact\t%.2f\tpads\n", contacts / (reps * (double)nsteps));
    printf("steps_per_part\t%d\tsteps\n", reps * nsteps); /* each part's steps, for per-step instruction counts */
    if (do_hand) printf("grasp_end_state_hash\t%016llx\thash\n", (unsigned long long)state_hash);
    if (do_mujoco) {
        printf("mujoco_grasp_sim_s_per_wall_s\t%.1f\tsim s/s\n", mujoco[reps / 2]);
        printf("handsim_vs_mujoco_speed_ratio\t%.2f\tx\n", hand[reps / 2] / mujoco[reps / 2]);
        printf("mujoco_grasp_mean_contacts\t%.2f\tcontacts\n", mj_contacts / (reps * (double)nsteps));
        printf("mujoco_grasp_warnings\t%d\twarnings\n", mj_warnings);
    }
    return 0;
}
