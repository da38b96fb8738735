/*
 * cull.c - quick tests that a ray surely misses an object, asked before
 * its hits function outside ray -l.  They are computed in plain double
 * arithmetic (SSE2 on x86-64, where the makefile says so), which is some
 * three times faster than the x87 arithmetic rounded at every store that
 * the hits functions keep, and they answer "misses" only with a margin
 * above the rounding of both: then the hits function would return -1
 * before it stores anything, so skipping it changes nothing (RULES.md).
 */
#include <float.h>
#include <math.h>

#include "ray.h"
#include "rayhdrs.h"
#include "vector.h"

/*
 * The margin of sphere_misses, in units of DBL_EPSILON times |d|^2 (|V|^2
 * + r^2), V from the base to the centre: sphere_hits' disc and the one
 * computed here each lie within about 52 of those units of the exact
 * b^2 - 4ac (the roundings of V, b, c, a, the products and the
 * difference, the double rounding of the x87 included); 256 leaves room.
 */
#define SPHERE_MARGIN	256
/* Below this scale the margin could underflow: no answer. */
#define SPHERE_TINY	1e-250

/*
 * Does the ray surely miss the sphere, sphere_hits finding disc <= 0?
 * The same discriminant, in double arithmetic; inputs too large or too
 * small for the margin to be computed (an infinity, a NaN, an underflow)
 * give no answer.
 */
int
sphere_misses(const vec_t *base, const vec_t *dir, const object_t *obj)
{
	const sphere_t *sp = obj->priv;
	double vx = sp->center.x - base->x, vy = sp->center.y - base->y;
	double vz = sp->center.z - base->z;
	double a = dir->x * dir->x + dir->y * dir->y + dir->z * dir->z;
	double vd = vx * dir->x + vy * dir->y + vz * dir->z;
	double vv = vx * vx + vy * vy + vz * vz, rr = sp->radius * sp->radius;
	double disc = 4 * vd * vd - 4 * a * (vv - rr), scale = a * (vv + rr);

	return scale > SPHERE_TINY && scale < HUGE_VAL &&
	    disc < -SPHERE_MARGIN * DBL_EPSILON * scale;
}
