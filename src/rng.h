/* rng.h: the one pseudo-random generator (the sweeps' random draws, fit-passive's synthetic noise):
 * splitmix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number generators"), small,
 * and the same stream on every machine for a seed, so a sweep or a synthetic loop is reproduced
 * exactly from its seed. The optimizer's starts are quasi-random instead (GSL's Sobol sequence,
 * optimize.c). */
#ifndef HANDSIM_RNG_H
#define HANDSIM_RNG_H

#include <stdint.h>

uint64_t rng_next(uint64_t *state);
double rng_uniform(uint64_t *state);        /* [0, 1), 53 bits */
double rng_uniform_open(uint64_t *state);   /* (0, 1), 53 bits: safe under log */

#endif
