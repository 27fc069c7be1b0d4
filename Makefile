# handsim: one settings block, strict warnings, pkg-config for every dependency.
# Targets: all (the handsim binary and libhandsim.so), deps, test, test-reference, reference, asan, demo, bench,
# plan-example, format-check, format, install, clean.

CC      ?= cc
PKGS    := ode ccd nlopt gsl libconfig libpng osmesa glu
TESTPKG := cmocka
DEBS    := libode-dev libccd-dev libnlopt-dev libgsl-dev libosmesa6-dev libglu1-mesa-dev \
           libpng-dev libconfig-dev libcmocka-dev pkg-config
WARN    := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
           -Wpointer-arith -Wcast-qual -Wwrite-strings -Wvla -Wformat=2
# -ffp-contract=off: no fused multiply-add behind our back, so results are the same
# at every optimisation level on this machine (the determinism test relies on it).
OPT     ?= -O2 -g
CFLAGS  := -std=c11 -D_POSIX_C_SOURCE=200809L $(OPT) -ffp-contract=off $(WARN) -MMD -MP
PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   = $(shell pkg-config --libs $(PKGS) 2>/dev/null) $(CMARK_EXT_LIBS) -lm
TEST_LIBS  = $(shell pkg-config --libs $(TESTPKG) 2>/dev/null)
BUILD   ?= build
# For the tests and the benchmark only (tests/test_export.c, bench/bench_step.c): MuJoCo, the second engine the
# exported model is checked against (Debian ships no pkg-config file for it: -lmujoco), and xmllint for the
# OpenSim export. The simulator itself never links MuJoCo.
DEBS    += libmujoco-dev libxml2-utils
MUJOCO_LIBS := -lmujoco
# The HTML pages of the reports (REPORT.html, PLAN.html: src/app/view_markdown.c): libcmark-gfm, GitHub's
# CommonMark library, with its table extension (which has no pkg-config file of its own).
PKGS    += libcmark-gfm
DEBS    += libcmark-gfm-dev libcmark-gfm-extensions-dev
CMARK_EXT_LIBS := -lcmark-gfm-extensions
# The pictures' text (render/text.c): FreeType, and a real font to draw with (DejaVu Sans).
PKGS    += freetype2
DEBS    += libfreetype-dev fonts-dejavu-core

# Layers, bottom to top, one folder each (README, "Layout"):
#   src/        names (hand), errors, the TSV reader (table), rng and statistics (stats): below all;
#   src/laws/   the physical laws, pure: muscle, passive, pad (and friction), visco, contact geometry;
#   src/model/  the model built from its data files (loaders), kinematics, muscle paths, surgeries;
#   src/step/   the environment's contacts, dynamics (ODE), the implicit step, sim, the meter;
#   src/solve/  statics and the optimizer (each core folder sees itself and the folders before it);
#   src/io/     scenes, file paths, the outputs and their publication, the model exporters;
#   src/study/  the experiments (scene -> typed spec -> run -> outputs) and the passive-law fit;
#   src/sweep/  sweeps: variants of a scene, run in parallel or on Slurm, collected;
#   render/     the pictures (OSMesa), reading the physics, io and study layers;
#   src/app/    the command line, the public library interface (api.c) and handsim plan: composes all.
# A layer is compiled with the include paths of its own folder and the layers below it only, so a
# file that includes a header from above does not compile (headers are always included by bare
# name, never by a path: tests/test_layers.c checks both). APP_SRC: the application files that are
# not in the library archive (main.c and its two renderer choices); APP_LIB_SRC: the one of them the
# tests also link (in libhandsim.a, not in libhandsim.so).
APP_SRC     := src/app/main.c src/app/still.c src/app/norender.c src/app/view.c src/app/view_page.c
APP_LIB_SRC := src/app/still.c src/app/view.c src/app/view_page.c
CORE_SRC    := $(filter-out $(APP_SRC),$(wildcard src/*.c src/laws/*.c src/model/*.c src/step/*.c src/solve/*.c src/io/*.c src/study/*.c src/sweep/*.c src/app/*.c))
RENDER_SRC  := $(wildcard render/*.c)
CORE_OBJ    := $(CORE_SRC:%.c=$(BUILD)/%.o)
RENDER_OBJ  := $(RENDER_SRC:%.c=$(BUILD)/%.o)
APP_LIB_OBJ := $(APP_LIB_SRC:%.c=$(BUILD)/%.o)
# the core's folders, each seeing itself and those below: base < laws < model < step < solve
INC_BASE    := -Isrc
INC_LAWS    := $(INC_BASE) -Isrc/laws
INC_MODEL   := $(INC_LAWS) -Isrc/model
INC_STEP    := $(INC_MODEL) -Isrc/step
INC_SOLVE   := $(INC_STEP) -Isrc/solve
INC_PHYSICS := $(INC_SOLVE)
INC_IO      := $(INC_PHYSICS) -Isrc/io
INC_STUDY   := $(INC_IO) -Isrc/study
INC_SWEEP   := $(INC_IO) -Isrc/sweep
INC_RENDER  := $(INC_STUDY) -Irender
INC_APP     := $(INC_STUDY) -Isrc/sweep -Irender -Isrc/app -Iinclude
INC_ALL     := $(INC_APP)

# Libraries: each belongs to the files named in OWN_<lib>; every other file of src/ and render/ is
# compiled with a folder of headers of that library's names that hold only an #error
# (build/poison/<lib>/), found before the real ones, so that including it anywhere else fails to
# compile with the owner's name. tests/test_layers.c checks both rules on probe files. libconfig's
# owner is one module, the scene reader (scene.h), in four files: scene.c (the file and its top-level
# keys), scene_keys.c (the key readers), scene_hand.c (the hand, object and surgery groups) and
# scene_node.c (settings as a tree); they share scene_internal.h. The files that edit or write libconfig
# text (the sweep's variant scenes, the generated scenes and sweep files of handsim plan) do it through
# scene.h's node and tree functions, so no file outside the scene reader includes it.
OWN_ode       := src/step/dynamics.c
OWN_nlopt     := src/solve/opt_local.c
OWN_gsl       := src/solve/opt_global.c src/solve/opt_lsq.c src/stats.c
OWN_libconfig := src/io/scene.c src/io/scene_keys.c src/io/scene_hand.c src/io/scene_node.c
OWN_png       := render/png.c
OWN_gl        := render/gl.c
OWN_freetype  := render/text.c
OWN_mujoco    :=
OWN_cmark     := src/app/view_markdown.c
POISON_LIBS   := ode nlopt gsl libconfig png gl freetype mujoco cmark
POISON_H_ode       := ode/ode.h
POISON_H_nlopt     := nlopt.h
POISON_H_gsl       := gsl/gsl_qrng.h gsl/gsl_rng.h gsl/gsl_randist.h gsl/gsl_statistics.h gsl/gsl_math.h \
                      gsl/gsl_cdf.h gsl/gsl_sort.h gsl/gsl_errno.h
POISON_H_libconfig := libconfig.h
POISON_H_png       := png.h
POISON_H_gl        := GL/gl.h GL/glu.h GL/osmesa.h
POISON_H_freetype  := ft2build.h
POISON_H_mujoco    := mujoco/mujoco.h mujoco.h
POISON_H_cmark     := cmark-gfm.h cmark-gfm-core-extensions.h
LAYER_INC  = $(strip $(if $(filter render/%,$1),$(INC_RENDER),$(if $(filter src/app/%,$1),$(INC_APP),\
  $(if $(filter src/sweep/%,$1),$(INC_SWEEP),$(if $(filter src/study/%,$1),$(INC_STUDY),\
  $(if $(filter src/io/%,$1),$(INC_IO),$(call CORE_INC,$1)))))))
CORE_INC   = $(if $(filter src/solve/%,$1),$(INC_SOLVE),$(if $(filter src/step/%,$1),$(INC_STEP),\
  $(if $(filter src/model/%,$1),$(INC_MODEL),$(if $(filter src/laws/%,$1),$(INC_LAWS),$(INC_BASE)))))
POISON_FOR = $(foreach l,$(POISON_LIBS),$(if $(filter $1,$(OWN_$(l))),,-I$(BUILD)/poison/$(l)))
LAYER_FLAGS = $(call POISON_FOR,$1) $(call LAYER_INC,$1)
TEST_SRC   := $(wildcard tests/test_*.c)
TEST_BIN   := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)

VERSION := $(shell cat VERSION 2>/dev/null || echo 0.0.0)
GITREV  := $(shell git rev-parse --short HEAD 2>/dev/null || echo unknown)

.PHONY: handsim all deps test asan valgrind fuzz demo bench bench-step clean check-deps reproduce

all: handsim

# The binary lives in the build folder; ./handsim is a link to the default build. handsim-core is the
# same command line without the renderer (src/app/norender.c in place of render/ and still.c), linked with
# the core's libraries only: no OSMesa and the LLVM behind it, whose loading costs each process about
# 0.1 s of CPU. Sweeps run their variants with it, scripts/reproduce its runs without frames.
CORE_PKGS := ode ccd nlopt gsl libconfig libcmark-gfm
CORE_LIBS  = $(shell pkg-config --libs $(CORE_PKGS) 2>/dev/null) $(CMARK_EXT_LIBS) -lm
handsim: $(BUILD)/handsim $(BUILD)/handsim-core
	@ln -sf $(BUILD)/handsim handsim

$(BUILD)/handsim: $(BUILD)/src/app/main.o $(BUILD)/libhandsim.a
	@echo "  LD      $@"
	@$(CC) $(CFLAGS) -o $@ $^ $(PKG_LIBS)

$(BUILD)/handsim-core: $(BUILD)/src/app/main.o $(BUILD)/src/app/norender.o $(CORE_OBJ)
	@echo "  LD      $@"
	@$(CC) $(CFLAGS) -o $@ $^ $(CORE_LIBS)

$(BUILD)/libhandsim.a: $(CORE_OBJ) $(RENDER_OBJ) $(APP_LIB_OBJ)
	@rm -f $@
	@ar rcs $@ $^

$(BUILD)/src/app/main.o: CFLAGS += -DHANDSIM_VERSION='"$(VERSION)"' -DHANDSIM_GITREV='"$(GITREV)"'

$(BUILD)/poison/.made: Makefile
	@rm -rf $(BUILD)/poison
	@$(foreach l,$(POISON_LIBS),$(foreach h,$(POISON_H_$(l)),mkdir -p $(dir $(BUILD)/poison/$(l)/$(h)) && \
	  printf '#error "handsim layers: $(l) belongs to $(or $(OWN_$(l)),the tests and the benchmark) only (Makefile, OWN_$(l))"\n' \
	  > $(BUILD)/poison/$(l)/$(h) && )) touch $@

# print-layer-flags FILE=src/x.c: the layer flags a file of the tree is compiled with (tests/test_layers.c)
print-layer-flags: $(BUILD)/poison/.made
	@echo $(call LAYER_FLAGS,$(FILE))

$(BUILD)/%.o: %.c | $(BUILD)/poison/.made
	@mkdir -p $(dir $@)
	@echo "  CC      $<"
	@$(CC) $(CFLAGS) $(call LAYER_FLAGS,$<) $(PKG_CFLAGS) -c -o $@ $<

$(BUILD)/tests/%: tests/%.c $(BUILD)/libhandsim.a
	@mkdir -p $(dir $@)
	@echo "  LD      $@"
	@$(CC) $(CFLAGS) $(PKG_CFLAGS) $(INC_ALL) -o $@ $< $(BUILD)/libhandsim.a $(PKG_LIBS) $(TEST_LIBS)

$(BUILD)/tests/test_export: TEST_LIBS += $(MUJOCO_LIBS)
$(BUILD)/tests/test_export_engines: TEST_LIBS += $(MUJOCO_LIBS)
# The OpenSim export's test reads the .osim with libxml2 (the tests only).
DEBS    += libxml2-dev
$(BUILD)/tests/test_export_osim: CFLAGS += $(shell pkg-config --cflags libxml-2.0 2>/dev/null)
$(BUILD)/tests/test_export_osim: TEST_LIBS += $(shell pkg-config --libs libxml-2.0 2>/dev/null)

# Two simulations in two threads (tests/test_sim_state.c): the one test that links -pthread.
$(BUILD)/tests/test_sim_state: TEST_LIBS += -pthread
# Two searches, loads and experiments at once (tests/test_threads.c).
$(BUILD)/tests/test_threads: TEST_LIBS += -pthread

# Install the Debian packages that are missing: as root with apt-get, otherwise print the command.
deps:
	@missing=""; for p in $(DEBS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -z "$$missing" ]; then echo "deps: all Debian packages present"; \
	elif [ "$$(id -u)" = 0 ]; then echo "deps: installing$$missing"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing) || \
	  { echo "deps: apt-get failed; install by hand: apt-get install$$missing" >&2; exit 1; }; \
	else echo "deps: missing$$missing; run: sudo apt-get install$$missing" >&2; exit 1; fi
	@opt=""; for p in $(OPTDEBS); do dpkg -s $$p >/dev/null 2>&1 || opt="$$opt $$p"; done; \
	[ -z "$$opt" ] || echo "deps: optional, for scripts/render-all (videos) and scripts/plot (charts):$$opt; make deps-optional installs them"

# Optional, for scripts/render-all (ffmpeg: videos, contact sheets) and scripts/plot (gnuplot-nox):
# installed as root with apt-get, otherwise the command is printed. The core never needs them.
OPTDEBS := ffmpeg gnuplot-nox
.PHONY: deps-optional
deps-optional:
	@missing=""; for p in $(OPTDEBS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -z "$$missing" ]; then echo "deps-optional: ffmpeg and gnuplot-nox present"; \
	elif [ "$$(id -u)" = 0 ]; then echo "deps-optional: installing$$missing"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing) || \
	  { echo "deps-optional: apt-get failed; install by hand: apt-get install$$missing" >&2; exit 1; }; \
	else echo "deps-optional: missing$$missing; run: sudo apt-get install$$missing" >&2; exit 1; fi

# The viewer (viewer/, docs/viewer.md): the 3D player that `handsim run --viewer` puts into view.html, three.js
# bundled by esbuild, both pinned in viewer/package.json and its lockfile. Nothing else of the project needs it:
# make and make test work without node (tests/test_viewer then says it did not run). make deps-viewer installs
# what it needs from Debian when missing (as root with apt-get, else the command is printed): node and npm
# (packages nodejs and npm; a machine whose node already carries npm is left alone) and chromium for the
# browser test, then `npm ci` in viewer/ (the lockfile's exact versions, from the npm registry, into
# viewer/node_modules/; again only when the lockfile changed: node_modules/.handsim-lock is its copy). make viewer builds viewer/dist/view-template.html (node viewer/build.mjs), which
# handsim finds in its data folder at run time.
VIEWER_DEBS := nodejs npm chromium
.PHONY: deps-viewer viewer test-viewer
deps-viewer:
	@missing=""; command -v node >/dev/null 2>&1 || missing="$$missing nodejs"; \
	command -v npm >/dev/null 2>&1 || missing="$$missing npm"; \
	command -v chromium >/dev/null 2>&1 || missing="$$missing chromium"; \
	if [ -z "$$missing" ]; then echo "deps-viewer: node, npm and chromium present"; \
	elif [ "$$(id -u)" = 0 ]; then echo "deps-viewer: installing$$missing"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing) || \
	  { echo "deps-viewer: apt-get failed; install by hand: apt-get install$$missing" >&2; exit 1; }; \
	else echo "deps-viewer: missing$$missing; run: sudo apt-get install$$missing" >&2; exit 1; fi
	@cmp -s viewer/package-lock.json viewer/node_modules/.handsim-lock 2>/dev/null || \
	  { echo "deps-viewer: npm ci in viewer/"; cd viewer && npm ci --no-audit --no-fund --loglevel=error && \
	    cp package-lock.json node_modules/.handsim-lock; }

VIEWER_SRC := viewer/build.mjs viewer/package-lock.json $(wildcard viewer/src/*)
viewer: deps-viewer viewer/dist/view-template.html
viewer/dist/view-template.html: $(VIEWER_SRC)
	@cd viewer && node build.mjs

# The browser test alone (make test runs it too, when chromium and the built viewer are there).
test-viewer: viewer handsim
	@bash tests/test_viewer

# Tests run one binary per module; each ends with cmocka's summary. The last line
# is the plain total that CI reads.
# test_builds compares the results of this build with those of the same sources at -O0, built into
# build-O0/ here (incremental after the first time; warnings not fatal there: gcc's flow-dependent
# warnings differ at -O0, and -Werror is for the real build).
O0_MAKE = $(MAKE) --no-print-directory BUILD=build-O0 OPT="-O0 -g" WARN="-Wall -Wextra" build-O0/handsim
test: deps
	@$(MAKE) --no-print-directory handsim $(TEST_BIN)
	@$(O0_MAKE) >/dev/null 2>&1 || { echo "test: the -O0 build failed; see: $(O0_MAKE)" >&2; exit 1; }
	@ref=0; BIN=$(BUILD)/handsim-core bash scripts/reference check || ref=1; \
	  HANDSIM_O0=./build-O0/handsim PYTHON=$(PYTHON) HANDSIM_LIB=$(BUILD)/libhandsim.so bash tests/run-all $(TEST_BIN) tests/python-tests tests/test_viewer; \
	  rc=$$?; [ $$ref = 0 ] || echo "make test: the reference comparison failed (make test-reference; its differences are printed first)"; \
	  [ $$rc = 0 ] && [ $$ref = 0 ]

# The reference results (tests/reference/, docs/reference.md): every shipped scene, sweep example and
# example plan run again and compared with its committed table figure by figure, within the tolerances of
# tests/reference/tolerances.tsv (make test runs it first); `make reference` rewrites the references, and
# tests/reference/CHANGES.md says why (strace records the files each figure depends on).
.PHONY: reference test-reference
test-reference: handsim
	@BIN=$(BUILD)/handsim-core bash scripts/reference check
reference: handsim
	@BIN=$(BUILD)/handsim-core bash scripts/reference make

# The suite under ASan+UBSan in build-asan/ (the tests reach the binary through $$HANDSIM). -O2 as in the
# normal build, so that gcc's flow-dependent warnings (-Wformat-truncation ...) are the same under -Werror;
# libconfig's own lexer leak is suppressed (tests/fuzz/lsan.supp), everything else fails the test.
asan: deps
	@$(MAKE) --no-print-directory BUILD=build-asan \
	  OPT="-O2 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" \
	  build-asan/handsim build-asan/handsim-core $(TEST_BIN:$(BUILD)/%=build-asan/%)
	@HANDSIM=./build-asan/handsim ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/fuzz/lsan.supp:print_suppressions=0 UBSAN_OPTIONS=print_stacktrace=1 \
	  bash tests/run-all $(TEST_BIN:$(BUILD)/%=build-asan/%)

# Benchmarks (scripts/bench): figures printed as one table and written to bench/results.tsv. The bench
# programs are built with the project's flags less -Werror (bench_render.c and bench_optimize.c name
# that compile line); bench_rss runs a command and reports its wall time and peak memory.
# bench/stages counts the step's instructions by stage on a second build of bench_step with -fno-inline
# (build-prof/: every function its own entry in the profile; the figures themselves come from $(BUILD)).
BENCH_BIN    := $(BUILD)/bench_step $(BUILD)/bench_optimize $(BUILD)/bench_render $(BUILD)/bench_rss
BENCH_CFLAGS := $(filter-out -Werror,$(CFLAGS))
PROF_BUILD   := build-prof
# without -Werror, as build-O0: gcc's flow-dependent warnings differ without inlining (sweep.c's calloc size
# under -fno-inline), and -Werror is for the real build
PROF_WARN    := $(filter-out -Werror,$(WARN))
bench: deps
	@$(MAKE) --no-print-directory handsim $(BENCH_BIN)
	@$(MAKE) --no-print-directory BUILD=$(PROF_BUILD) OPT="-O2 -g -fno-inline" WARN="$(PROF_WARN)" $(PROF_BUILD)/bench_step
	@BUILD=$(BUILD) PROF_BUILD=$(PROF_BUILD) bash scripts/bench
# the step's figures alone (bench_step's speeds and bench/stages' counts, about 2 minutes), not written to results.tsv
bench-step: deps
	@$(MAKE) --no-print-directory handsim $(BUILD)/bench_step
	@$(MAKE) --no-print-directory BUILD=$(PROF_BUILD) OPT="-O2 -g -fno-inline" WARN="$(PROF_WARN)" $(PROF_BUILD)/bench_step
	@BUILD=$(BUILD) PROF_BUILD=$(PROF_BUILD) BENCH_ONLY=step bash scripts/bench

$(BUILD)/bench_%: bench/bench_%.c $(BUILD)/libhandsim.a
	@mkdir -p $(dir $@)
	@echo "  LD      $@"
	@$(CC) $(BENCH_CFLAGS) $(PKG_CFLAGS) $(INC_ALL) -o $@ $< $(BUILD)/libhandsim.a $(PKG_LIBS) \
	  $(if $(filter $(BUILD)/bench_step,$@),$(MUJOCO_LIBS))

# The C sources' formatting (.clang-format, clang-format 14): format-check fails, naming each file and line,
# where clang-format would change a line of src/, render/, include/, tests/ or bench/; format rewrites them.
# clang-format is installed here when missing (as root), as valgrind is below; the core never needs it.
FORMAT_SRC = $(shell find src render include tests bench -name '*.[ch]' | LC_ALL=C sort)
.PHONY: format-check format
format-check format:
	@command -v clang-format >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then echo "$@: installing clang-format"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang-format) || exit 1; \
	  else echo "$@: clang-format missing; run: sudo apt-get install clang-format" >&2; exit 1; fi; }
	@$(if $(filter format,$@),clang-format -i --style=file $(FORMAT_SRC),\
	  bad=0; for f in $(FORMAT_SRC); do \
	    out=$$(clang-format --dry-run --Werror --style=file "$$f" 2>&1) && continue; bad=$$((bad + 1)); \
	    echo "$$out" | grep -m 3 ': error: ' >&2; \
	    echo "  ($$(echo "$$out" | grep -c ': error: ') places in $$f)" >&2; \
	  done; \
	  if [ $$bad = 0 ]; then echo "format-check: $(words $(FORMAT_SRC)) files as .clang-format has them"; \
	  else echo "format-check: $$bad of $(words $(FORMAT_SRC)) files differ from .clang-format (make format rewrites them)" >&2; exit 1; fi)

# Valgrind memcheck over whole runs of the binary (not part of `make test`: about a minute): a static
# scene, a short dynamic one, a grasp case and a bad input. Any leak or error fails (exit 1).
valgrind: deps
	@command -v valgrind >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then echo "valgrind: installing valgrind"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq valgrind) || exit 1; \
	  else echo "valgrind: missing; run: sudo apt-get install valgrind" >&2; exit 1; fi; }
	@$(MAKE) --no-print-directory handsim
	@bash tests/valgrind-runs $(BUILD)/handsim

# libFuzzer harnesses (tests/fuzz/): the scene loader, the data-table loaders, the sweep file
# loader, the command line, the excitation file reader and handsim plan's profile and plan readers. clang is not one of the core packages: installed here when missing (as root). Each
# harness runs FUZZ_RUNS inputs or FUZZ_SECONDS, whichever ends first (the scene and sweep
# harnesses run in memory and pass a million inputs well within the ten minutes); the corpus grows
# in build-fuzz/corpus/, crashes land in build-fuzz/ (copy them into tests/fuzz/regress/ once
# fixed: the test suite replays that folder).
FUZZ_SECONDS ?= 600
FUZZ_RUNS    ?= 1000000
FUZZ_CC      ?= clang
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_BIN     := build-fuzz/fuzz_scene build-fuzz/fuzz_tables build-fuzz/fuzz_sweep build-fuzz/fuzz_cli \
                build-fuzz/fuzz_excitation build-fuzz/fuzz_plan
fuzz: deps
	@command -v $(FUZZ_CC) >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then echo "fuzz: installing clang"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang) || exit 1; \
	  else echo "fuzz: clang missing; run: sudo apt-get install clang" >&2; exit 1; fi; }
	@$(MAKE) --no-print-directory BUILD=build-fuzz CC=$(FUZZ_CC) OPT="-O1 -g $(FUZZ_SAN) -fsanitize=fuzzer-no-link" \
	  $(FUZZ_BIN)
	@bash tests/fuzz/run $(FUZZ_SECONDS) $(FUZZ_RUNS)

# the command-line harness compiles main.c into itself (and so needs the renderer's objects)
build-fuzz/fuzz_cli: tests/fuzz/fuzz_cli.c src/app/main.c $(CORE_SRC:%.c=build-fuzz/%.o) $(RENDER_SRC:%.c=build-fuzz/%.o) $(APP_LIB_SRC:%.c=build-fuzz/%.o)
	@echo "  LD      $@"
	@$(CC) $(CFLAGS) -fsanitize=fuzzer $(PKG_CFLAGS) $(INC_ALL) -DFUZZ_DATA_DIR='"$(CURDIR)"' -o $@ \
	  tests/fuzz/fuzz_cli.c $(CORE_SRC:%.c=build-fuzz/%.o) $(RENDER_SRC:%.c=build-fuzz/%.o) $(APP_LIB_SRC:%.c=build-fuzz/%.o) $(PKG_LIBS)

build-fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_targets.c tests/fuzz/fuzz_targets.h $(CORE_SRC:%.c=build-fuzz/%.o)
	@echo "  LD      $@"
	@$(CC) $(CFLAGS) -fsanitize=fuzzer $(PKG_CFLAGS) $(INC_ALL) -DFUZZ_DATA_DIR='"$(CURDIR)"' -o $@ \
	  tests/fuzz/fuzz_$*.c tests/fuzz/fuzz_targets.c $(CORE_SRC:%.c=build-fuzz/%.o) $(PKG_LIBS)

# The headline experiments with frames of the grasps, into out/ (see out/REPORT.md).
demo: deps
	@$(MAKE) --no-print-directory handsim
	./handsim pose MCP_flex=45 PIP_flex=60 DIP_flex=30
	@bash scripts/reproduce --frames out
	@echo "demo: tables and frames in out/, summary in out/REPORT.md"

# A real one-node Slurm cluster on this machine (tests/slurm-cluster: installs slurm-wlm and munge when
# missing, as root; starts its own munged, slurmctld and slurmd from a temporary folder, submits an example
# sweep's job array and collect step with sbatch, compares sweep.tsv with a local run, stops its daemons).
.PHONY: test-slurm
test-slurm: deps
	@$(MAKE) --no-print-directory handsim
	@bash tests/slurm-cluster $(BUILD)/handsim scenes/sweeps/palmar_grasp_object.cfg

# The 5-95% band of every figure of every shipped experiment over the registry of estimates
# (scenes/estimates/, docs/uncertainty.md; scripts/uncertainty, 256 draws each; the key and tip pinch's optimized
# case searched in the nominal only, so it has no band, docs/uncertainty.md "Speed"; 460 s CPU on two cores):
# UNCERTAINTY_OUT/uncertainty/bands.tsv and UNCERTAINTY_OUT/UNCERTAINTY.md (default out/), which the next
# `make reproduce` includes in out/REPORT.md. UNCERTAINTY_DRAWS=N and UNCERTAINTY_DESIGN=sobol change the study;
# UNCERTAINTY_FULL=1 searches the pinch's optimized case in every draw too (its band: hours on 2 cores).
UNCERTAINTY_OUT ?= out
.PHONY: uncertainty
uncertainty: deps
	@$(MAKE) --no-print-directory handsim
	@bash scripts/uncertainty $(UNCERTAINTY_OUT)

# The example plan (scenes/plans/, docs/plan.md): seven interventions x six tasks (65 paired draws of the
# registry of estimates) into out/plan-example/PLAN.md (docs/plan.md, "The
# example", has the measurement). Every run of it is accepted, so any non-zero exit of handsim plan
# (1: some runs failed, counted in PLAN.md) is this target's failure too.
.PHONY: plan-example
plan-example: deps
	@$(MAKE) --no-print-directory handsim
	@./handsim plan scenes/plans/tetraplegic_high.cfg scenes/plans/plan_tetraplegic_high.cfg -o out/plan-example --quiet \
	  >/dev/null; rc=$$?; \
	  [ $$rc -eq 0 ] || { echo "plan-example: handsim plan exited $$rc; out/plan-example/PLAN.md counts the failed runs" >&2; exit $$rc; }; \
	  echo "plan-example: out/plan-example/PLAN.md"

# Every experiment into out/ with out/REPORT.md and its key charts (FRAMES=1 adds PNG frames of the
# dynamic ones, PLOTS=all every chart of every run). The Debian package check (about a second: a dpkg
# per package) runs only when there is no binary yet; a built tree needs only the build brought up to date.
# The dynamic runs' view.html need the built viewer: brought up to date here once make deps-viewer has
# installed its packages (no download here), else scripts/reproduce says the runs have none.
reproduce: $(if $(wildcard $(BUILD)/handsim),handsim,deps)
	@$(if $(wildcard $(BUILD)/handsim),,$(MAKE) --no-print-directory handsim)
	@if command -v npm >/dev/null 2>&1 && [ -d viewer/node_modules ]; then $(MAKE) --no-print-directory viewer/dist/view-template.html; fi
	@bash scripts/reproduce $(if $(FRAMES),--frames) $(if $(filter all,$(PLOTS)),--all-plots) out

# Every chart (scripts/plot --all: time series of every case, about 230) of every run folder in out/.
.PHONY: plots
plots:
	@bash scripts/plot --all

# make install [PREFIX=/usr/local] [DESTDIR=]: the binary, its data (muscles/, scenes/ with the hand tables,
# the sweeps and the stimulation examples, and the viewer's template when make viewer has built it) under share/handsim, the documentation under share/doc/handsim
# and the man page. The installed binary finds share/handsim next to its bin/ folder (src/io/paths.h), so the
# tree may be moved as a whole; HANDSIM_DATA overrides it. Every path is quoted (a PREFIX or DESTDIR with
# spaces works). install writes the list of every file it put there, relative to PREFIX, into
# share/handsim/install-manifest.txt; make uninstall removes exactly those files (nothing when there is no
# manifest), then the folders they were in when they are empty, never a file install did not list.
PREFIX  ?= /usr/local
ROOT     = $(DESTDIR)$(PREFIX)
MANIFEST = share/handsim/install-manifest.txt
.PHONY: install install-files uninstall
install: handsim
	@$(MAKE) --no-print-directory install-files
# the copying alone, of INSTALL_BIN (tests/test_install.c installs the binary it tests this way).
# put MODE SRC DEST: one file copied to ROOT/DEST and listed in the manifest being written.
INSTALL_BIN ?= $(BUILD)/handsim
put = install -D -m $(1) "$(2)" "$$root/$(3)" && printf '%s\n' "$(3)" >> "$$list"
install-files:
	@set -e; root="$(ROOT)"; list="$$root/$(MANIFEST).new"; \
	  mkdir -p "$$root/share/handsim"; : > "$$list"; \
	  $(call put,755,$(INSTALL_BIN),bin/handsim); \
	  $(call put,755,$(INSTALL_BIN)-core,bin/handsim-core); \
	  find muscles scenes -type f | LC_ALL=C sort | while IFS= read -r f; do $(call put,644,$$f,share/handsim/$$f); done; \
	  $(call put,644,docs/handsim.1,share/man/man1/handsim.1); \
	  for f in README.md LICENSE; do $(call put,644,$$f,share/doc/handsim/$$f); done; \
	  for f in docs/*.md; do $(call put,644,$$f,share/doc/handsim/$$f); done; \
	  $(call put,644,include/handsim.h,include/handsim.h); \
	  if [ -f viewer/dist/view-template.html ]; then \
	    $(call put,644,viewer/dist/view-template.html,share/handsim/viewer/dist/view-template.html); fi; \
	  $(call put,755,$(INSTALL_LIB),lib/$(SO_REAL)); \
	  ln -sf "$(SO_REAL)" "$$root/lib/$(SO_NAME)"; printf '%s\n' "lib/$(SO_NAME)" >> "$$list"; \
	  ln -sf "$(SO_NAME)" "$$root/lib/libhandsim.so"; printf '%s\n' lib/libhandsim.so >> "$$list"; \
	  mkdir -p "$$root/lib/pkgconfig"; printf '%s\n' "$$HANDSIM_PC" > "$$root/lib/pkgconfig/handsim.pc"; \
	  chmod 644 "$$root/lib/pkgconfig/handsim.pc"; printf '%s\n' lib/pkgconfig/handsim.pc >> "$$list"; \
	  printf '%s\n' "$(MANIFEST)" >> "$$list"; mv "$$list" "$$root/$(MANIFEST)"; \
	  echo "install: $$(wc -l < "$$root/$(MANIFEST)") files into $$root (listed in $(MANIFEST))"

# Exactly the manifest's files (read line by line: names with spaces stay whole), each only when it is a
# file or a link (never a folder), then the folders that held them, deepest first, when empty.
uninstall:
	@root="$(ROOT)"; m="$$root/$(MANIFEST)"; \
	if [ ! -f "$$m" ]; then echo "uninstall: no $$m: nothing removed (install writes it)"; exit 0; fi; \
	dirs=$$(mktemp); n=0; \
	while IFS= read -r f; do \
	  case "$$f" in ''|/*|../*|*/../*|*/..) echo "uninstall: skipping '$$f' (not a path inside PREFIX)" >&2; continue ;; esac; \
	  if [ -L "$$root/$$f" ] || [ -f "$$root/$$f" ]; then rm -f -- "$$root/$$f" && n=$$((n + 1)); fi; \
	  d=$${f%/*}; while [ "$$d" != "$$f" ] && [ -n "$$d" ]; do printf '%s\n' "$$d" >> "$$dirs"; f=$$d; d=$${d%/*}; done; \
	done < "$$m"; \
	LC_ALL=C sort -u "$$dirs" | awk '{ print length($$0) "\t" $$0 }' | LC_ALL=C sort -rn | cut -f2- | \
	  while IFS= read -r d; do rmdir -- "$$root/$$d" 2>/dev/null || true; done; \
	rm -f "$$dirs"; echo "uninstall: removed $$n files from $$root"

clean:
	rm -rf build build-asan build-fuzz build-O0 build-prof handsim
	rm -rf python/handsim/__pycache__ python/tests/__pycache__ python/.pytest_cache
	rm -rf python/build python/handsim.egg-info python/_build/__pycache__ python/handsim/_prefix.txt

# ---- the library interface: include/handsim.h, libhandsim.so, handsim.pc, the Python package ------------
# libhandsim.so is linked from its own position-independent objects (build/pic/), compiled with
# -fvisibility=hidden so that it exports exactly what include/handsim.h marks HS_API (the internal
# hs_* helpers stay hidden). Its soname carries the major version of VERSION: libhandsim.so.MAJOR,
# with libhandsim.so.MAJOR and libhandsim.so as links to libhandsim.so.VERSION. The Python package
# (python/handsim, ctypes) loads it: $$HANDSIM_LIB, else build/libhandsim.so beside the package, else
# the system's. `make test` runs its pytest suite after the cmocka binaries (tests/python-tests).
SO_MAJOR := $(firstword $(subst ., ,$(VERSION)))
SO_REAL  := libhandsim.so.$(VERSION)
SO_NAME  := libhandsim.so.$(SO_MAJOR)
PIC_OBJ  := $(CORE_SRC:%.c=$(BUILD)/pic/%.o)
# the Python that apt's python3-numpy and python3-pytest serve (/usr/bin/python3), else the first one
PYTHON  ?= $(shell test -x /usr/bin/python3 && echo /usr/bin/python3 || echo python3)
# python3-setuptools, python3-wheel and python3-venv: pip install ./python offline, and its test
DEBS    += python3-numpy python3-pytest python3-setuptools python3-wheel python3-venv
# make reference records with strace the files each reference figure depends on (scripts/reference)
DEBS    += strace

.PHONY: lib
all: lib
test: lib
# The Python package's record of the library (python/handsim/_prefix.txt, not committed; pip install ./python
# carries it along): line 1 PREFIX, where `make install` puts libhandsim.so.0, line 2 this build's own library.
# Rewritten only when it changes, so that `make install PREFIX=/opt/x` records /opt/x.
PY_PREFIX := python/handsim/_prefix.txt
lib: $(BUILD)/libhandsim.so
	@p='$(subst ','\'',$(PREFIX))'; b='$(subst ','\'',$(abspath $(BUILD)/libhandsim.so))'; \
	  printf '%s\n%s\n' "$$p" "$$b" > $(PY_PREFIX).tmp && \
	  { cmp -s $(PY_PREFIX).tmp $(PY_PREFIX) && rm -f $(PY_PREFIX).tmp || mv -f $(PY_PREFIX).tmp $(PY_PREFIX); }

# tests/test_api.c: two simulations in two threads, and the exports of the shared library
$(BUILD)/tests/test_api: TEST_LIBS += -pthread
$(BUILD)/tests/test_api: $(BUILD)/libhandsim.so
# tests/test_host.c: a run cancelled from another thread, and the shared library's undefined symbols
$(BUILD)/tests/test_host: TEST_LIBS += -pthread
$(BUILD)/tests/test_host: $(BUILD)/libhandsim.so

$(BUILD)/src/app/api.o $(BUILD)/pic/src/app/api.o: CFLAGS += -DHANDSIM_VERSION='"$(VERSION)"' -DHANDSIM_GITREV='"$(GITREV)"'

$(BUILD)/pic/%.o: %.c | $(BUILD)/poison/.made
	@mkdir -p $(dir $@)
	@echo "  CC      $< (PIC)"
	@$(CC) $(CFLAGS) -fPIC -fvisibility=hidden $(call LAYER_FLAGS,$<) $(PKG_CFLAGS) -c -o $@ $<

# --no-undefined: every symbol resolved at link time; --as-needed: no dependency on the renderer's libraries
$(BUILD)/$(SO_REAL): $(PIC_OBJ)
	@echo "  LD      $@"
	@$(CC) $(CFLAGS) -shared -Wl,-soname,$(SO_NAME) -Wl,--no-undefined -o $@ $^ -Wl,--as-needed $(PKG_LIBS)

$(BUILD)/libhandsim.so: $(BUILD)/$(SO_REAL)
	@ln -sf $(SO_REAL) $(BUILD)/$(SO_NAME)
	@ln -sf $(SO_NAME) $@

# The package description, for PREFIX: programs build with `pkg-config --cflags --libs handsim`.
# Static linking (pkg-config --static) adds the core's own dependencies.
# prefix is found from the file's own place (pkg-config's pcfiledir, PREFIX/lib/pkgconfig), so a moved
# install tree still builds.
define HANDSIM_PC
prefix=$${pcfiledir}/../..
libdir=$${prefix}/lib
includedir=$${prefix}/include

Name: handsim
Description: Simulator of the human thumb and index finger (muscles, passive joints, finger pads)
Version: $(VERSION)
Requires.private: ode ccd nlopt gsl libconfig
Libs: -L$${libdir} -lhandsim
Libs.private: -lm
Cflags: -I$${includedir}
endef
export HANDSIM_PC

install: lib
# (install-files installs the library, its header and handsim.pc too; INSTALL_LIB: the library it copies,
# tests/test_install.c installs the build's this way)
INSTALL_LIB ?= $(BUILD)/$(SO_REAL)

-include $(shell find $(BUILD) build-asan build-fuzz build-O0 -name '*.d' 2>/dev/null)
