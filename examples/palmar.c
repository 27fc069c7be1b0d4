/* palmar.c: a palmar grasp through libhandsim: the grasp of case 1 of scenes/palmar_dynamic.cfg (a
 * 4 cm, 0.3 kg cylinder on the table) and its grip, as `handsim run` reports it. Build:
 *   cc palmar.c $(pkg-config --cflags --libs handsim) -o palmar */
#include <handsim.h>
#include <stdio.h>

int main(int argc, char **argv)
{
    char path[4200];
    if (argc > 1) snprintf(path, sizeof path, "%s", argv[1]);
    else snprintf(path, sizeof path, "%s/scenes/palmar_dynamic.cfg", hs_data_folder());
    hs_scene *sc = hs_scene_load(path);
    hs_results *res = sc ? hs_run(sc, "1", NULL) : NULL;   /* NULL: keep the figures only */
    double grip_N, success;
    if (!res || hs_results_find(res, "1", "grip", &grip_N) || hs_results_find(res, "1", "success", &success)) {
        fprintf(stderr, "palmar: %s\n", hs_error_message());
        return hs_error_status();
    }
    printf("handsim %s: palmar grasp of a 4 cm cylinder: grip %.3f N, %s\n", hs_version(), grip_N,
           success ? "held" : "not held");
    hs_results_free(res);
    hs_scene_free(sc);
    return 0;
}
