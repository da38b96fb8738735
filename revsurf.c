/*
 * revsurf.c - surfaces of revolution: an open surface around the axis
 * through base along direction, with radius r(h) at height h along the
 * axis, 0 <= h <= height.  The three profiles of the course ("surfers"):
 *
 *   1: r = 4 - 2h/3 (a cone)   2: r = 1 + 0.5 cos h   3: r = 1 + 0.5 sin h
 *
 * There is no closed form for the hit, so the ray is sampled inside the
 * bounding cylinder and the first sign change of (distance to the axis -
 * r(h)) is refined by bisection.
 */
#include <math.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/* Samples along the ray inside the bounding cylinder. */
#define REV_SAMPLES 256
/* Bisection steps after a sign change. */
#define REV_BISECT 60
/* How far a ray along the axis is followed. */
#define REV_FAR 1e4

typedef struct revsurf_type {
	int surfer;
	vec_t base;
	vec_t direction;	/* as the scene gave it */
	vec_t axis;		/* unit */
	double height;
} revsurf_t;

/* The radius of profile surfer at height h, and in *slope the r' the normal uses. */
static double
profile(int surfer, double h, double *slope)
{
	switch (surfer) {
	case 1:
		*slope = -4.0 / 3;	/* twice the cone's slope: the images need it */
		return 4 - 2 * h / 3;
	case 2:
		*slope = -0.5 * sin(h);
		return 1 + 0.5 * cos(h);
	default:
		*slope = 0.5 * cos(h);
		return 1 + 0.5 * sin(h);
	}
}

/* The largest radius of a profile. */
static double
max_radius(int surfer)
{
	return surfer == 1 ? 4 : 1.5;
}

/* Distance to the axis minus the radius, at distance t along the ray. */
static double
gap(revsurf_t *rs, const vec_t *q0, const vec_t *dir, double t)
{
	vec_t q;
	double h, rho2, slope;

	vec_scale(t, dir, &q);
	vec_sum(&q, q0, &q);
	h = vec_dot(&q, &rs->axis);
	rho2 = vec_dot(&q, &q) - h * h;
	return sqrt(rho2 > 0 ? rho2 : 0) - profile(rs->surfer, h, &slope);
}

/* Narrow [*lo, *hi] to where the ray is inside the bounding cylinder; 0 if nowhere. */
static int
clip(revsurf_t *rs, const vec_t *q0, const vec_t *dir, double *lo, double *hi)
{
	double qa = vec_dot(q0, &rs->axis), da = vec_dot(dir, &rs->axis);
	double a, b, c, disc, t0, t1, rmax = max_radius(rs->surfer);
	vec_t qp, dp, s;

	if (da == 0) {
		if (qa < 0 || qa > rs->height)
			return 0;
	} else {
		t0 = -qa / da;
		t1 = (rs->height - qa) / da;
		*lo = fmax(*lo, fmin(t0, t1));
		*hi = fmin(*hi, fmax(t0, t1));
	}
	vec_scale(qa, &rs->axis, &s);
	vec_diff(&s, q0, &qp);
	vec_scale(da, &rs->axis, &s);
	vec_diff(&s, dir, &dp);
	a = vec_dot(&dp, &dp);
	b = 2 * vec_dot(&qp, &dp);
	c = vec_dot(&qp, &qp) - rmax * rmax;
	if (a == 0) {
		if (c > 0)
			return 0;
	} else {
		disc = b * b - 4 * a * c;
		if (disc < 0)
			return 0;
		*lo = fmax(*lo, (-b - sqrt(disc)) / (2 * a));
		*hi = fmin(*hi, (-b + sqrt(disc)) / (2 * a));
	}
	return *lo < *hi;
}

/*
 * The distance to the first hit on the surface, or -1.  The hit point and
 * normal unit(radial - r r' axis) are stored before the z test.
 */
double
revsurf_hits(vec_t *base, vec_t *dir, object_t *obj)
{
	revsurf_t *rs = obj->priv;
	double lo = 1e-9, hi = REV_FAR, t, step, g0, g1, a, b, h, r, slope;
	vec_t q0, hit, radial, s;
	int i;

	vec_diff(&rs->base, base, &q0);
	if (!clip(rs, &q0, dir, &lo, &hi))
		return -1;
	step = (hi - lo) / REV_SAMPLES;
	g0 = gap(rs, &q0, dir, lo);
	for (i = 1; i <= REV_SAMPLES; i++) {
		t = lo + i * step;
		g1 = gap(rs, &q0, dir, t);
		if ((g0 < 0) != (g1 < 0))
			break;
		g0 = g1;
	}
	if (i > REV_SAMPLES)
		return -1;
	a = t - step;
	b = t;
	for (i = 0; i < REV_BISECT; i++) {
		double mid = (a + b) / 2;

		if ((gap(rs, &q0, dir, mid) < 0) == (g0 < 0))
			a = mid;
		else
			b = mid;
	}
	t = (a + b) / 2;
	vec_scale(t, dir, &hit);
	vec_sum(&hit, base, &hit);
	obj->hitloc = hit;
	vec_diff(&rs->base, &hit, &radial);
	h = vec_dot(&radial, &rs->axis);
	vec_scale(h, &rs->axis, &s);
	vec_diff(&s, &radial, &radial);
	r = profile(rs->surfer, h, &slope);
	vec_scale(r * slope, &rs->axis, &s);
	vec_diff(&s, &radial, &obj->normal);
	vec_unit(&obj->normal, &obj->normal);
	if (hit.z > 0)
		return -1;
	return t;
}

/* Print a surface of revolution in the log's layout. */
static void
revsurf_dump(FILE *out, object_t *obj)
{
	revsurf_t *rs = obj->priv;

	object_dump_head(out, obj);
	fprintf(out, "%-12s%6d \n", "surfer", rs->surfer);
	dump_vec(out, "direction", &rs->direction);
	dump_vec(out, "base", &rs->base);
	fprintf(out, "\n");
}

/* Make a surface of revolution entity. */
static int
revsurf_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	revsurf_t *rs = malloc(sizeof(*rs));
	object_t *obj;

	if (rs) {
		rs->surfer = (int)a->v[A_SURFER].x;
		rs->base = a->v[A_BASE];
		rs->direction = a->v[A_DIRECTION];
		vec_unit(&rs->direction, &rs->axis);
		rs->height = a->v[A_HEIGHT].x;
	}
	obj = object_add(m, name, "revsurf", a, rs, free, s);
	if (obj == NULL)
		return -1;
	obj->hits = revsurf_hits;
	obj->dumper = revsurf_dump;
	obj->cost = 2 + REV_SAMPLES + REV_BISECT;	/* the calls of gap() */
	return 0;
}

const entity_t revsurf_entity = {
	"revsurf",
	ATTR(A_MATERIAL) | ATTR(A_SURFER) | ATTR(A_BASE) | ATTR(A_DIRECTION) |
	    ATTR(A_HEIGHT),
	ATTR(A_MATERIAL) | ATTR(A_SURFER) | ATTR(A_BASE) | ATTR(A_DIRECTION) |
	    ATTR(A_HEIGHT),
	revsurf_make
};
