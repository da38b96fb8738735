/*
 * accel/box.c - axis-aligned boxes: the bounds of an object (each kind's
 * bounds function makes its box with these), of the hierarchy's nodes and
 * of the region it serves; and the slack by which a box is widened for the
 * rounding of the hits functions.  box_add and box_join, which the
 * hierarchy's build calls for every object at every level, are inline in
 * rayfuncs.h.
 */
#include <float.h>
#include <math.h>

#include "ray.h"
#include "rayhdrs.h"
#include "vector.h"

/* Make b empty: adding a point makes it that point. */
void
box_empty(box_t *b)
{
	vec_set(&b->lo, HUGE_VAL, HUGE_VAL, HUGE_VAL);
	vec_set(&b->hi, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
	b->ball = 0;
}

/* Widen b by "by" on every side. */
void
box_grow(box_t *b, double by)
{
	vec_t d;

	vec_set(&d, by, by, by);
	vec_diff(&d, &b->lo, &b->lo);
	vec_sum(&b->hi, &d, &b->hi);
}

/*
 * The largest magnitude of a coordinate of b, NaNs left out (0 when all
 * are).  As fmax would make it, which is a call of libm's at every use
 * (no -ffast-math): here m is never a NaN, and v > m is false for one.
 */
static double
box_magnitude(const box_t *b)
{
	const double v[6] = {fabs(b->lo.x), fabs(b->hi.x), fabs(b->lo.y),
	    fabs(b->hi.y), fabs(b->lo.z), fabs(b->hi.z)};
	double m = 0;
	int i;

	for (i = 0; i < 6; i++)
		if (v[i] > m)
			m = v[i];
	return m;
}

/*
 * How much the rounding of a hits function can move a hit point of a ray
 * whose base lies within reach of the box b: some ulps of the largest
 * coordinate involved, with room to spare.
 */
double
box_slack(double reach, const box_t *b)
{
	double s = 64 * DBL_EPSILON * (reach + box_magnitude(b)) + 1e-300;

	/* With a mask, room for the errors the knife edges carry (ray.h). */
	if (knife_on)
		s = fmax(s, KNIFE_SLACK * (reach + box_magnitude(b)));
	return s;
}

/* Half the surface area of b (the measure of the hierarchy's heuristic). */
double
box_area(const box_t *b)
{
	double dx = b->hi.x - b->lo.x, dy = b->hi.y - b->lo.y;
	double dz = b->hi.z - b->lo.z;

	if (!(dx >= 0 && dy >= 0 && dz >= 0))
		return 0;
	return dx * dy + dy * dz + dz * dx;
}

/*
 * The float just below (or, up != 0, above) the double v: a box's or a
 * rectangle's bound in floats that still holds it (the hierarchy's nodes,
 * the light buffers' faces).
 */
float
box_float_out(double v, int up)
{
	float f = (float)v;

	if (!up && (double)f > v)
		f = nextafterf(f, -HUGE_VALF);
	if (up && (double)f < v)
		f = nextafterf(f, HUGE_VALF);
	return f;
}
