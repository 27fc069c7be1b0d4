/* scene_ints.h: whole numbers in a libconfig text made safe for libconfig 1.5 (scene.c reads every
 * scene, sweep and plan text through it before libconfig parses it).
 *
 * libconfig 1.5 reads a whole number without the L suffix with atoi (and a hexadecimal one with
 * strtoul) into an int: 4294967297 becomes 1 and 3000000000 a negative number, silently, and the
 * setting's type says "int", so no later check can tell. Before libconfig sees a text, every
 * decimal or hexadecimal whole number outside the int range gets the L suffix, which makes it a
 * 64-bit setting holding the number written; each reader then holds it to its own bounds
 * (scene_num: "4.29497e+09 is out of range (expected 0 to 3600)" at its file, line and key).
 * A number beyond 64 bits is refused here, naming its line and key. Comments, strings and names
 * are copied untouched; the line structure is kept, so every line number stays what it was. */
#ifndef HANDSIM_SCENE_INTS_H
#define HANDSIM_SCENE_INTS_H

struct scene_int_error {
    int line;         /* 1-based line of text */
    char key[128];    /* "group.key" the number was given to ("" before any key) */
    char literal[64]; /* the number as written (cut at 40 characters) */
};

/* text with the L suffix added where needed, into *out (malloc'd, the caller frees); 0, -1 with *e
 * filled for a number beyond 64 bits, -2 out of memory. */
int scene_widen_ints(const char *text, char **out, struct scene_int_error *e);

#endif
