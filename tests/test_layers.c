/* test_layers.c: the layers the Makefile enforces (its "Layers" block) hold, and can be broken: a
 * probe file compiled with the flags of a core file cannot include a library that another file
 * owns (ODE, libconfig, NLopt, GSL, libpng, GL) nor a header of a higher layer (base < laws < model <
 * step < solve < io < study <
 * sweep, render < app), and compiles when given the owner's flags; no source includes a header by a
 * path (which would step around the include paths). The flags come from the Makefile itself (make print-layer-flags FILE=...), so
 * the test reads the rule the build uses, not a copy of it. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "handsim_run.h"

static char tmp[512];

static int setup(void **state)
{
    (void)state;
    (void)handsim_run; /* the header's runner of handsim: this test runs the compiler instead */
    return make_tmp(tmp, sizeof tmp, "layers") ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    remove_tree(tmp);
    return 0;
}

/* Compile (syntax only) a file holding `line` with the layer flags of `as_file`; 0 when it
 * compiles. *msg: the compiler's messages (caller frees). */
static int compile_as(const char *as_file, const char *line, char **msg)
{
    char probe[700], flags_path[700], err_path[700], cmd[4000];
    snprintf(probe, sizeof probe, "%s/probe.c", tmp);
    snprintf(flags_path, sizeof flags_path, "%s/flags", tmp);
    snprintf(err_path, sizeof err_path, "%s/cc.err", tmp);
    write_text_or_fail(probe, line);
    snprintf(cmd, sizeof cmd, "make -s --no-print-directory print-layer-flags FILE=%s > %s", as_file, flags_path);
    assert_int_equal(system(cmd), 0);
    char *flags = read_all(flags_path, NULL);
    assert_non_null(flags);
    for (char *c = flags; *c; c++)
        if (*c == '\n') *c = ' ';
    snprintf(cmd, sizeof cmd,
             "cc -std=c11 -fsyntax-only %s $(pkg-config --cflags ode libconfig libpng 2>/dev/null) %s 2> %s", flags,
             probe, err_path);
    free(flags);
    int rc = system(cmd);
    *msg = read_all(err_path, NULL);
    return rc;
}

static void refused_then_owned(const char *line, const char *core_file, const char *owner, const char *says)
{
    char *msg = NULL;
    assert_int_not_equal(compile_as(core_file, line, &msg), 0);
    assert_non_null(msg);
    if (says && !strstr(msg, says)) fail_msg("%s as %s: expected \"%s\" in: %s", line, core_file, says, msg);
    free(msg);
    assert_int_equal(compile_as(owner, line, &msg), 0);
    free(msg);
}

static void test_libraries_belong_to_their_owner(void **state)
{
    (void)state;
    refused_then_owned("#include <ode/ode.h>\n", "src/step/sim.c", "src/step/dynamics.c",
                       "ode belongs to src/step/dynamics.c");
    /* libconfig's owner is one module, the scene reader, in four files (Makefile, OWN_libconfig) */
#define SCENE_READER \
    "libconfig belongs to src/io/scene.c src/io/scene_keys.c src/io/scene_hand.c src/io/scene_node.c only"
    refused_then_owned("#include <libconfig.h>\n", "src/model/model_load.c", "src/io/scene.c", SCENE_READER);
    refused_then_owned("#include <libconfig.h>\n", "src/io/scene_include.c", "src/io/scene_keys.c", SCENE_READER);
    refused_then_owned("#include <libconfig.h>\n", "src/io/results.c", "src/io/scene_hand.c", SCENE_READER);
    refused_then_owned("#include \"scene_internal.h\"\n", "src/io/paths.c", "src/io/scene_node.c", SCENE_READER);
    /* the sweep and plan code edit and write scene text through scene.h, not libconfig itself */
    refused_then_owned("#include <libconfig.h>\n", "src/sweep/sweep.c", "src/io/scene.c", SCENE_READER);
    refused_then_owned("#include <libconfig.h>\n", "src/app/cmd_plan.c", "src/io/scene.c", SCENE_READER);
    refused_then_owned("#include <nlopt.h>\n", "src/solve/statics.c", "src/solve/opt_local.c",
                       "nlopt belongs to src/solve/opt_local.c");
    /* the optimizer's other files reach NLopt through opt_local.h only */
    refused_then_owned("#include <nlopt.h>\n", "src/solve/opt_global.c", "src/solve/opt_local.c",
                       "nlopt belongs to src/solve/opt_local.c");
    /* GSL: the optimizer's Sobol starts and the statistics module; the sweeps' bands go through stats.h */
    refused_then_owned("#include <gsl/gsl_statistics.h>\n", "src/sweep/sweep_bands.c", "src/stats.c",
                       "gsl belongs to src/solve/opt_global.c src/solve/opt_lsq.c src/stats.c");
    refused_then_owned("#include <gsl/gsl_cdf.h>\n", "src/io/estimates.c", "src/stats.c", "gsl belongs to");
    refused_then_owned("#include <png.h>\n", "render/render.c", "render/png.c", "png belongs to render/png.c");
    refused_then_owned("#include <GL/gl.h>\n", "render/frames.c", "render/gl.c", "gl belongs to render/gl.c");
}

static void test_core_never_includes_the_renderer(void **state)
{
    (void)state;
    /* no message to match: the header is simply not on the core's path */
    refused_then_owned("#include \"render.h\"\n", "src/step/sim.c", "render/frames.c", "render.h");
    refused_then_owned("#include \"frames.h\"\n", "src/study/experiment.c", "src/app/still.c", "frames.h");
    /* the pictures' descriptors are filled below the renderer and read by it, never the reverse */
    refused_then_owned("#include \"present.h\"\n", "src/study/picture.c", "render/frames.c", "present.h");
}

static void test_each_layer_sees_only_those_below(void **state)
{
    (void)state;
    refused_then_owned("#include \"scene.h\"\n", "src/step/sim.c", "src/io/results.c", "scene.h");
    refused_then_owned("#include \"experiment.h\"\n", "src/io/scene.c", "src/study/exp_palmar.c", "experiment.h");
    refused_then_owned("#include \"sweep.h\"\n", "src/study/experiment.c", "src/sweep/sweep_run.c", "sweep.h");
    refused_then_owned("#include \"sweep.h\"\n", "render/frames.c", "src/app/main.c", "sweep.h");
    refused_then_owned("#include \"handsim.h\"\n", "src/study/experiment.c", "src/app/api.c", "handsim.h");
}

/* The core's folders (Makefile, INC_BASE < INC_LAWS < INC_MODEL < INC_STEP < INC_SOLVE): a law sees no
 * model, step or solve header, a model file no step or solve header, a step file no solve header, the base
 * none of them; each header compiles from its own folder. */
static void test_core_folders_run_one_way(void **state)
{
    (void)state;
    refused_then_owned("#include \"model.h\"\n", "src/laws/pad.c", "src/model/model.c", "model.h");
    refused_then_owned("#include \"kin.h\"\n", "src/laws/contact.c", "src/model/path.c", "kin.h");
    refused_then_owned("#include \"sim.h\"\n", "src/laws/muscle.c", "src/step/sim.c", "sim.h");
    refused_then_owned("#include \"sim.h\"\n", "src/model/model_load.c", "src/step/env.c", "sim.h");
    refused_then_owned("#include \"statics.h\"\n", "src/model/kin.c", "src/solve/statics.c", "statics.h");
    refused_then_owned("#include \"statics.h\"\n", "src/step/sim.c", "src/solve/statics.c", "statics.h");
    refused_then_owned("#include \"pad.h\"\n", "src/table.c", "src/laws/padseries.c", "pad.h");
}

/* An include by path ("io/scene.h", "../src/x.h") would find a higher layer's header from the
 * including file's own folder: none may exist in src/ or render/. The same search, run on a probe
 * that has one, finds it (so the check can fail). */
static void test_no_include_by_path(void **state)
{
    (void)state;
    const char *grep = "grep -rlE '^[[:space:]]*#[[:space:]]*include[[:space:]]*\"[^\"]*/' ";
    char cmd[1500], probe[700];
    snprintf(cmd, sizeof cmd, "%s src render > %s/by-path.txt", grep, tmp);
    int rc = system(cmd);
    char path[700];
    snprintf(path, sizeof path, "%s/by-path.txt", tmp);
    char *found = read_all(path, NULL);
    assert_non_null(found);
    if (rc == 0) fail_msg("headers included by a path in: %s", found);
    free(found);
    snprintf(probe, sizeof probe, "%s/probe_path.c", tmp);
    write_text_or_fail(probe, "#include \"io/scene.h\"\n");
    snprintf(cmd, sizeof cmd, "%s %s > /dev/null", grep, probe);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_libraries_belong_to_their_owner),
        cmocka_unit_test(test_core_never_includes_the_renderer),
        cmocka_unit_test(test_each_layer_sees_only_those_below),
        cmocka_unit_test(test_core_folders_run_one_way),
        cmocka_unit_test(test_no_include_by_path),
    };
    return cmocka_run_group_tests_name("layers", tests, setup, teardown);
}
