/*
 * vector.h - the vector functions, static inline.
 *
 * The course's argument order: inputs first, the output last.
 * vec_diff(a, b, c) is c = b - a; vec_scale(s, v, w) takes the scalar first.
 * Every output may alias an input.  The arithmetic is written out in the
 * order the reference images depend on (docs/rules.md, "State the images depend on"): do not "simplify" it.
 * Each expression is evaluated in ext_t and rounded to a double where it is
 * stored or returned, as the reference machine's x87 did (ray.h,
 * docs/arithmetic.md).
 */
#ifndef VECTOR_H
#define VECTOR_H

#include <math.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif
#include "ray.h"

/*
 * The square root of x, as the C library's sqrt gives it: x is rounded to
 * a double, and IEEE 754 rounds the root correctly, so SSE2's sqrtsd gives
 * the same bits.  Built with -mfpmath=387, gcc calls the library for
 * every sqrt (fsqrt would round twice); sqrtsd spares the call.
 */
static inline double
vec_sqrt(double x)
{
#ifdef __SSE2__
	return _mm_cvtsd_f64(_mm_sqrt_sd(_mm_setzero_pd(), _mm_set_sd(x)));
#else
	return sqrt(x);
#endif
}

/* Coordinate axis (0, 1, 2) of v. */
static inline double
vec_axis(const vec_t *v, int axis)
{
	return axis == 0 ? v->x : axis == 1 ? v->y : v->z;
}

/* The dot product, summed left to right. */
static inline double
vec_dot(const vec_t *a, const vec_t *b)
{
	return (ext_t)a->x * b->x + (ext_t)a->y * b->y + (ext_t)a->z * b->z;
}

/* The length of v. */
static inline double
vec_len(const vec_t *v)
{
	return vec_sqrt(vec_dot(v, v));
}

/* w = s v */
static inline void
vec_scale(double s, const vec_t *v, vec_t *w)
{
	w->x = (ext_t)s * v->x;
	w->y = (ext_t)s * v->y;
	w->z = (ext_t)s * v->z;
}

/* c = b - a */
static inline void
vec_diff(const vec_t *a, const vec_t *b, vec_t *c)
{
	c->x = (ext_t)b->x - a->x;
	c->y = (ext_t)b->y - a->y;
	c->z = (ext_t)b->z - a->z;
}

/* c = a + b */
static inline void
vec_sum(const vec_t *a, const vec_t *b, vec_t *c)
{
	c->x = (ext_t)a->x + b->x;
	c->y = (ext_t)a->y + b->y;
	c->z = (ext_t)a->z + b->z;
}

/* c = a * b componentwise (a colour times a reflectivity). */
static inline void
vec_mult(const vec_t *a, const vec_t *b, vec_t *c)
{
	c->x = (ext_t)a->x * b->x;
	c->y = (ext_t)a->y * b->y;
	c->z = (ext_t)a->z * b->z;
}

/* u = v / |v|, by multiplying with 1 / |v|; a zero vector stays zero. */
static inline void
vec_unit(const vec_t *v, vec_t *u)
{
	double len = vec_len(v);

	if (len == 0) {
		*u = *v;
		return;
	}
	vec_scale(1 / (ext_t)len, v, u);
}

/* to = from */
static inline void
vec_copy(const vec_t *from, vec_t *to)
{
	*to = *from;
}

/* c = a x b */
static inline void
vec_cross(const vec_t *a, const vec_t *b, vec_t *c)
{
	vec_t r;

	r.x = (ext_t)a->y * b->z - (ext_t)a->z * b->y;
	r.y = (ext_t)a->z * b->x - (ext_t)a->x * b->z;
	r.z = (ext_t)a->x * b->y - (ext_t)a->y * b->x;
	*c = r;
}

/* v = the direction w reflected about the unit normal n: u = -w; v = (u.n)(2n) - u. */
static inline void
vec_reflect(const vec_t *n, const vec_t *w, vec_t *v)
{
	vec_t u, n2;

	vec_scale(-1, w, &u);
	vec_scale(2, n, &n2);
	vec_scale(vec_dot(&u, n), &n2, &n2);
	vec_diff(&u, &n2, v);
}

/* Set v to (x, y, z). */
static inline void
vec_set(vec_t *v, double x, double y, double z)
{
	v->x = x;
	v->y = y;
	v->z = z;
}

#endif /* VECTOR_H */
