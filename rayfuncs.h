/*
 * rayfuncs.h - small helpers shared by the modules: word comparison,
 * safe conversions, and growing boxes.
 */
#ifndef RAYFUNCS_H
#define RAYFUNCS_H

#include <math.h>
#include <stdio.h>
#include <string.h>
#include "ray.h"

/*
 * Are the words a and b the same?  The first letters tell most pairs
 * apart without a call (a scene of ten thousand spheres looks up 40 000
 * keywords and names).
 */
static inline int
same_word(const char *a, const char *b)
{
	return a[0] == b[0] && strcmp(a, b) == 0;
}

/* pi, which C99's math.h does not name. */
#define PI 3.14159265358979323846

/*
 * The (int) cast of the course's tile and texel arithmetic, made safe: C
 * truncates toward zero, and a value out of int range (or NaN) would be
 * undefined behaviour, so those give 0.  It takes an ext_t so that an
 * expression passed to it is truncated as computed: in the x87 arithmetic
 * that is extended precision, not rounded to a double first (docs/rules.md,
 * "Textures": 2.0 / 0.0125000000000000007 truncates to 159, not 160;
 * docs/arithmetic.md).
 */
static inline int
trunc_int(ext_t v)
{
	long n;

	if (!(v > -1e9 && v < 1e9))
		return 0;
	/*
	 * (int)v, without the two control-word loads that the x87 needs
	 * for a truncating conversion (they stall it): the nearest integer,
	 * moved one towards zero when it lies beyond v.  Exact.
	 */
	n = ext_lrint(v);
	if (v >= 0 && (ext_t)n > v)
		n--;
	else if (v < 0 && (ext_t)n < v)
		n++;
	return (int)n;
}

/* a mod n, in 0 .. n-1 also for a negative a. */
static inline int
pos_mod(int a, int n)
{
	int r = a % n;

	return r < 0 ? r + n : r;
}

/* The largest of a colour's three channels. */
static inline double
max3(const drgb_t *c)
{
	double m = c->x;

	if (c->y > m)
		m = c->y;
	if (c->z > m)
		m = c->z;
	return m;
}

/*
 * Grow the box b to hold the point p.  Inline: the hierarchy's build grows
 * boxes for every object at every level.  (A NaN coordinate of p is left
 * out: the comparisons are false for it.)
 */
static inline void
box_add(box_t *b, const vec_t *p)
{
	b->lo.x = p->x < b->lo.x ? p->x : b->lo.x;
	b->lo.y = p->y < b->lo.y ? p->y : b->lo.y;
	b->lo.z = p->z < b->lo.z ? p->z : b->lo.z;
	b->hi.x = p->x > b->hi.x ? p->x : b->hi.x;
	b->hi.y = p->y > b->hi.y ? p->y : b->hi.y;
	b->hi.z = p->z > b->hi.z ? p->z : b->hi.z;
}

/*
 * Grow the box a to hold the box b: the smaller of the low corners' and
 * the larger of the high corners' coordinates.  An empty b (box_empty)
 * leaves a as it is, as a join of no boxes must: the build joins its
 * bins, of which some hold nothing.
 */
static inline void
box_join(box_t *a, const box_t *b)
{
	a->lo.x = b->lo.x < a->lo.x ? b->lo.x : a->lo.x;
	a->lo.y = b->lo.y < a->lo.y ? b->lo.y : a->lo.y;
	a->lo.z = b->lo.z < a->lo.z ? b->lo.z : a->lo.z;
	a->hi.x = b->hi.x > a->hi.x ? b->hi.x : a->hi.x;
	a->hi.y = b->hi.y > a->hi.y ? b->hi.y : a->hi.y;
	a->hi.z = b->hi.z > a->hi.z ? b->hi.z : a->hi.z;
}

#endif /* RAYFUNCS_H */
