/*
 * random.c - glibc's random() sequence, reproduced on every libc.
 *
 * The anti-aliased reference images were jittered with glibc's random()
 * after the default seed 1: the TYPE_3 additive generator with
 * r[i] = r[i-3] + r[i-31] (mod 2^32), output r >> 1, seeded by the
 * Park-Miller step r[i] = 16807 r[i-1] mod (2^31 - 1) and 310 outputs
 * thrown away.  The state lives in a rng_t, so nothing is global.  A
 * generator can be advanced by any number of values at once (rng_skip).
 */
#include <string.h>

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

/* a * b mod x^31 - x^28 - 1, coefficients mod 2^32, into r (may be a or b). */
static void
poly_mulmod(const uint32_t *a, const uint32_t *b, uint32_t *r)
{
	uint32_t p[2 * RNG_DEG - 1];
	int i, j;

	memset(p, 0, sizeof(p));
	for (i = 0; i < RNG_DEG; i++)
		for (j = 0; j < RNG_DEG; j++)
			p[i + j] += a[i] * b[j];
	/* x^d = x^(d - 31) (x^28 + 1), from the top down. */
	for (i = 2 * RNG_DEG - 2; i >= RNG_DEG; i--) {
		p[i - RNG_SEP] += p[i];
		p[i - RNG_DEG] += p[i];
	}
	memcpy(r, p, RNG_DEG * sizeof(*r));
}

/*
 * Advance g by n values, as n calls of rng_next would, in some thousand
 * multiplications whatever n is.  The words t of the state follow
 * t[k] = t[k - 3] + t[k - 31] (mod 2^32): with x^n = sum c[j] x^j modulo
 * x^31 - x^28 - 1, t[k + n] = sum c[j] t[k + j] for every k.
 */
void
rng_skip(rng_t *g, unsigned long long n)
{
	uint32_t t[2 * RNG_DEG - 1], c[RNG_DEG], x[RNG_DEG], s;
	unsigned long long bit;
	rng_t ahead = *g;
	int i, j;

	if (n < 2 * RNG_DEG) {
		while (n-- > 0)
			rng_next(g);
		return;
	}
	/* t[0] is the oldest word, the next to be replaced. */
	for (i = 0; i < RNG_DEG; i++)
		t[i] = g->r[(g->f + i) % RNG_DEG];
	for (i = RNG_DEG; i < 2 * RNG_DEG - 1; i++) {
		rng_next(&ahead);
		t[i] = ahead.r[(ahead.f + RNG_DEG - 1) % RNG_DEG];
	}
	memset(c, 0, sizeof(c));
	c[0] = 1;
	memset(x, 0, sizeof(x));
	x[1] = 1;
	for (bit = n; bit != 0; bit >>= 1) {
		if (bit & 1)
			poly_mulmod(c, x, c);
		poly_mulmod(x, x, x);
	}
	/* The oldest word at the front tap, 28 newer at the back one. */
	for (i = 0; i < RNG_DEG; i++) {
		for (s = 0, j = 0; j < RNG_DEG; j++)
			s += c[j] * t[i + j];
		g->r[(i + RNG_SEP) % RNG_DEG] = s;
	}
	g->f = RNG_SEP;
	g->b = 0;
}
