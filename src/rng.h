/* rng.h: splitmix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number generators"), the
 * generator of fit-passive's synthetic noise alone: scenes/hand/examples/mcp_high_loop.csv was written with
 * it and tests/test_fitpassive.c regenerates that file byte for byte. Everything else draws from GSL through
 * stats.h (the sweeps' random mode, the registry's quasi-random designs, the optimizer's Sobol starts). */
#ifndef HANDSIM_RNG_H
#define HANDSIM_RNG_H

#include <stdint.h>

uint64_t rng_next(uint64_t *state);
double rng_uniform(uint64_t *state);      /* [0, 1), 53 bits */
double rng_uniform_open(uint64_t *state); /* (0, 1), 53 bits: safe under log */

#endif
