/* fuzz_cli.c: libFuzzer harness for the command line: the input is split at line breaks into the
 * arguments of one handsim command, run through main.c's own main() (compiled in here under
 * another name). The first byte picks the command among those that return within milliseconds
 * whatever their arguments: pose (numbers, degree-of-freedom names, hand sizes), check (a scene
 * path; it only reads) and list. run, render and sweep
 * are left out: with a valid scene they would simulate or start processes. Built by `make fuzz`
 * with clang -fsanitize=fuzzer,address,undefined; FUZZ_DATA_DIR is the repository root. */
int handsim_cli_main(int argc, char **argv);
#define main handsim_cli_main
#include "../../src/app/main.c"
#undef main

#include <stdint.h>

#ifndef FUZZ_DATA_DIR
#define FUZZ_DATA_DIR "."
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int ready;
    if (!ready) {
        setenv("HANDSIM_DATA", FUZZ_DATA_DIR, 1);
        if (!freopen("/dev/null", "w", stdout)) abort(); /* pose prints tables */
        ready = 1;
    }
    if (size < 1 || size > 4096) return 0;
    static char name[] = "handsim", pose[] = "pose", check[] = "check", list[] = "list";
    char *const cmd[] = {pose, check, list};
    char *text = malloc(size);
    if (!text) return 0;
    memcpy(text, data + 1, size - 1);
    text[size - 1] = '\0';
    char *argv[66];
    int argc = 0;
    argv[argc++] = name;
    argv[argc++] = cmd[data[0] % 3];
    for (char *s = text; argc < 64;) {
        argv[argc++] = s;
        char *nl = strchr(s, '\n');
        if (!nl) break;
        *nl = '\0';
        s = nl + 1;
    }
    if (size == 1) argc = 2;
    argv[argc] = NULL;
    handsim_cli_main(argc, argv);
    free(text);
    return 0;
}
