/*
 * random.c - glibc's random() sequence, reproduced on every libc.
 *
 * The anti-aliased reference images were jittered with glibc's random()
 * after the default seed 1: the TYPE_3 additive generator with
 * r[i] = r[i-3] + r[i-31] (mod 2^32), output r >> 1, seeded by the
 * Park-Miller step r[i] = 16807 r[i-1] mod (2^31 - 1) and 310 outputs
 * thrown away.  The state lives in a rng_t, so nothing is global.
 */
#include "ray.h"
#include "rayhdrs.h"

/* Seed the generator as glibc's srandom(seed) does. */
void
rng_seed(rng_t *g, unsigned int seed)
{
	int32_t word;
	int i;

	if (seed == 0)
		seed = 1;
	g->r[0] = seed;
	word = (int32_t)seed;
	for (i = 1; i < RNG_DEG; i++) {
		int32_t hi = word / 127773, lo = word % 127773;

		word = 16807 * lo - 2836 * hi;
		if (word < 0)
			word += 2147483647;
		g->r[i] = (uint32_t)word;
	}
	g->f = RNG_SEP;
	g->b = 0;
	for (i = 0; i < 10 * RNG_DEG; i++)
		rng_next(g);
}

/* The next value, in 0 .. 2^31 - 1, as glibc's random() returns it. */
long
rng_next(rng_t *g)
{
	uint32_t val;

	g->r[g->f] += g->r[g->b];
	val = g->r[g->f];
	g->f = (g->f + 1) % RNG_DEG;
	g->b = (g->b + 1) % RNG_DEG;
	return (long)(val >> 1);
}
