/*
 * accel/cull.c - quick tests that a ray surely gets nothing from an object's
 * hits function, asked before it outside ray -l.  They are computed in
 * plain double arithmetic (SSE2 on x86-64, where the makefile says so),
 * which is some three times faster than the x87 arithmetic rounded at
 * every store that the hits functions keep, and they answer only with a
 * margin above the rounding of both.  Two questions (docs/rules.md, "State
 * the images depend on"):
 *
 * - misses: hits would return -1 before it stores anything, so skipping
 *   it changes nothing.  Asked of every object.
 * - rejects: hits would return -1, or a distance greater than limit,
 *   though it may store a hit point first.  An object that is not the nearest of
 *   a scan is read later only if it is live (the hit point of a ray being
 *   traced, a base), so this is asked only of objects that are not.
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
/* An absolute floor of every margin, above the errors of an underflow. */
#define CULL_TINY	1e-300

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

/*
 * The margin of the plane tests, in units of DBL_EPSILON times the sum of
 * the magnitudes of a dot product's terms (or of a sum's): each of the x87
 * value (its products and sums in 64 bits, rounded to a double at the
 * store) and the one computed here lies within 2.5 of those units of the
 * exact value; 16 leaves room.
 */
#define PLANE_MARGIN	(16 * DBL_EPSILON)

/* The dot product a.b, and the sum of its terms' magnitudes in *mag. */
static inline double
dot_mag(const vec_t *a, const vec_t *b, double *mag)
{
	*mag = fabs(a->x * b->x) + fabs(a->y * b->y) + fabs(a->z * b->z);
	return a->x * b->x + a->y * b->y + a->z * b->z;
}

/*
 * What plane_distance computes, as intervals: the numerator N.P - N.base
 * and the denominator N.dir of t, each with the bound of its error.
 */
struct plane_span {
	double num, nerr, nd, derr;
};

/* Fill s for the ray from base along dir and the plane p. */
static inline void
plane_span(const plane_t *p, const vec_t *base, const vec_t *dir,
    struct plane_span *s)
{
	double bmag, dmag, nb = dot_mag(&p->normal, base, &bmag);

	s->nd = dot_mag(&p->normal, dir, &dmag);
	s->num = p->ndotp - nb;
	s->nerr = PLANE_MARGIN * (bmag + fabs(p->ndotp)) + CULL_TINY;
	s->derr = PLANE_MARGIN * dmag + CULL_TINY;
}

/*
 * Does plane_distance surely find the plane behind the base (N.P - N.base
 * and N.dir of opposite signs)?  Then plane_hits stores nothing.
 */
static inline int
span_behind(const struct plane_span *s)
{
	return (s->num > s->nerr && s->nd < -s->derr) ||
	    (s->num < -s->nerr && s->nd > s->derr);
}

/*
 * Are both signs sure, and the errors at most half the values?  Then the
 * plane is met in front of the base (span_behind being false), at a t
 * that span_t bounds.
 */
static inline int
span_sure(const struct plane_span *s)
{
	return fabs(s->num) > 2 * s->nerr && fabs(s->nd) > 2 * s->derr &&
	    (s->num > 0) == (s->nd > 0);
}

/*
 * For a sure span: the t that plane_distance computes lies within *dt of
 * *t.  With num and nd off by at most nerr and derr, t is off by at most
 * (nerr + t derr) / (|nd| - derr) <= 2 (nerr + t derr) / |nd|; the x87
 * divides in 64 bits and rounds to a double, and 4 eps covers that and
 * the roundings here.
 */
static inline void
span_t(const struct plane_span *s, double *t, double *dt)
{
	double inv = 1 / fabs(s->nd);

	*t = fabs(s->num) * inv;
	*dt = 2 * (s->nerr + *t * s->derr) * inv + 4 * DBL_EPSILON * *t;
}

/*
 * Does the ray surely meet the plane of p behind its base, or not at all?
 * Then plane_hits returns -1 before it stores anything.
 */
int
plane_misses(const plane_t *p, const vec_t *base, const vec_t *dir)
{
	struct plane_span s;

	plane_span(p, base, dir, &s);
	return span_behind(&s);
}

/* The misses test of a planar object (its data begins with a plane_t). */
int
planar_misses(const vec_t *base, const vec_t *dir, const object_t *obj)
{
	return plane_misses(obj->priv, base, dir);
}

/*
 * Coordinate i of the hit point H = dir t + base that plane_hits stores,
 * for a t within dt of t, and in *err its error bound: the spread of t,
 * and the two roundings of the coordinate.
 */
static inline double
span_coord(const vec_t *base, const vec_t *dir, int i, double t, double dt,
    double *err)
{
	double b = vec_axis(base, i), d = vec_axis(dir, i), td = t * d;

	*err = fabs(d) * dt + PLANE_MARGIN * (fabs(td) + fabs(b) + fabs(d) *
	    dt) + CULL_TINY;
	return td + b;
}

/*
 * Does the hit point surely fall outside the rectangle of the frame f, as
 * frame_inside tells it: r = rot (H - point), 0 <= r.x <= w and
 * 0 <= r.y <= h?  t is within dt of the distance plane_hits computes.
 */
static int
span_outside(const frame_t *f, const vec_t *base, const vec_t *dir,
    double t, double dt)
{
	const vec_t *pt = &f->plane.point;
	vec_t d, err;
	double *dv = &d.x, *ev = &err.x;
	int i;

	for (i = 0; i < 3; i++) {
		double h = span_coord(base, dir, i, t, dt, &ev[i]);
		double p = vec_axis(pt, i);

		dv[i] = h - p;
		ev[i] += PLANE_MARGIN * (fabs(h) + fabs(p) + ev[i]);
	}
	for (i = 0; i < 2; i++) {
		const vec_t *row = &f->row[i];
		double mag, r = dot_mag(row, &d, &mag);
		double e = fabs(row->x) * err.x + fabs(row->y) * err.y +
		    fabs(row->z) * err.z + PLANE_MARGIN * mag + CULL_TINY;

		if (r + e < 0 || r - e > f->dims[i])
			return 1;
	}
	return 0;
}

/*
 * Does plane_hits surely return -1, or a distance greater than limit, for
 * the plane p: behind, beyond limit, or a hit point past PLANE_Z_TOL?  Or,
 * when f is not NULL, is the hit point surely outside its rectangle?  The
 * cheap questions first: the hierarchy asks this of every unbounded plane
 * for every ray.
 */
static int
plane_rejects(const plane_t *p, const frame_t *f, const vec_t *base,
    const vec_t *dir, double limit)
{
	struct plane_span s;
	double t, dt, err;

	plane_span(p, base, dir, &s);
	if (span_behind(&s))
		return 1;
	if (!span_sure(&s))
		return 0;
	/* (|num| - nerr) / (|nd| + derr) > limit, without the division. */
	if (fabs(s.num) - s.nerr > limit * (fabs(s.nd) + s.derr) *
	    (1 + 4 * DBL_EPSILON))
		return 1;
	/*
	 * Going down from at most PLANE_Z_TOL, the hit point's z stays there
	 * (H.z = round(round(t dir.z) + base.z), with t dir.z <= 0).
	 */
	if (f == NULL && !(dir->z > 0 || base->z > PLANE_Z_TOL))
		return 0;
	span_t(&s, &t, &dt);
	if (span_coord(base, dir, 2, t, dt, &err) - err > PLANE_Z_TOL)
		return 1;
	return f && span_outside(f, base, dir, t, dt);
}

/* The rejects test of a plane, a tiled plane or a triangle (its plane). */
int
planar_rejects(const vec_t *base, const vec_t *dir, const object_t *obj,
    double limit)
{
	return plane_rejects(obj->priv, NULL, base, dir, limit);
}

/* The rejects test of an fplane or a texplane: the plane and the rectangle. */
int
fplane_rejects(const vec_t *base, const vec_t *dir, const object_t *obj,
    double limit)
{
	const frame_t *f = obj->priv;

	return plane_rejects(&f->plane, f, base, dir, limit);
}
