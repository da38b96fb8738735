/*
 * revsurf.c - surfaces of revolution: an open surface around the axis
 * through base along direction, with radius r(h) at height h along the
 * axis, 0 <= h <= height.  The three profiles of the course ("surfers"):
 *
 *   1: r = 4 - 2h/3 (a cone)   2: r = 1 + 0.5 cos h   3: r = 1 + 0.5 sin h
 *
 * There is no closed form for the hit.  The course's root finder (docs/rules.md,
 * "Surfaces of revolution", step by step) bisects between the ray's base and its closest
 * approach to the axis, to a bracket of REV_BRACKET: no further, since the
 * reference images show exactly that precision.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/* The bisection stops once the bracket is this narrow (the rule, not a tuning). */
#define REV_BRACKET 1e-4
/* The work of one test, in sphere tests: two gaps and some 17 halvings. */
#define REV_COST 24
/* Rays hit up to this far in front of the screen, as planes do. */
#define REV_Z_TOL PLANE_Z_TOL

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
		*slope = -4.0 / (ext_t)3;	/* twice the cone's slope: the images need it */
		return 4 - 2 * (ext_t)h / 3;
	case 2:
		*slope = -0.5 * (ext_t)sin(h);
		return 1 + 0.5 * (ext_t)cos(h);
	default:
		*slope = 0.5 * (ext_t)cos(h);
		return 1 + 0.5 * (ext_t)sin(h);
	}
}

/* The ray's start and direction, split along the axis and across it. */
struct revray {
	double qa, da;		/* q0 . a and D . a */
	vec_t qp, dp;		/* the parts across the axis */
};

/* Split v into its length along the unit axis a (returned) and the rest, *across. */
static double
split(const vec_t *v, const vec_t *a, vec_t *across)
{
	double along = vec_dot(v, a);
	vec_t s;

	vec_scale(along, a, &s);
	vec_diff(&s, v, across);
	return along;
}

/*
 * The distance to the axis minus the radius at distance t along the ray
 * (negative: inside the surface); the profile is used for every height.
 */
static double
gap(const revsurf_t *rs, const struct revray *q, double t)
{
	vec_t radial;
	double slope;

	vec_scale(t, &q->dp, &radial);
	vec_sum(&radial, &q->qp, &radial);
	return (ext_t)vec_len(&radial) - profile(rs->surfer,
	    q->qa + (ext_t)q->da * t, &slope);
}

/*
 * The bound of the error of gap(t) for the knife state's ray (base off by
 * k->eb, direction by k->ed): of the split of q0 and D, of the radial part
 * at t and of the height the profile is read at (whose slope is at most 1
 * in size: 4/3 is the cone's doubled slope, which the normal alone reads).
 */
static double
gap_knife_error(const knife_t *k, const struct revray *q, double t)
{
	double E = DBL_EPSILON, at = fabs(t);
	double eqp = 2 * k->eb + 8 * E * (knife_mag(&q->qp) + fabs(q->qa));
	double edp = 2 * k->ed + 8 * E;
	double eh = k->eb + at * k->ed + 4 * E * (fabs(q->qa) + at);

	return eqp + at * edp + 4 * E * (knife_mag(&q->qp) + at) +
	    (4.0 / 3) * eh + 8 * E * 4;
}

/* The knife edge of the sign of the gap g at t. */
static void
gap_knife(const struct revray *q, double t, double g)
{
	knife_t *k = knife_here();

	knife_edge(k, "a revsurf's surface (the sign of its gap)", g,
	    gap_knife_error(k, q, t));
}

/*
 * The knife edges of a revsurf's hit at t, height h: the height tests, the
 * distance and the z test; then the hit's own bounds.
 */
static void
revsurf_knife(const object_t *obj, const struct revray *q, double dd,
    double tc, double t, double h)
{
	const revsurf_t *rs = obj->priv;
	knife_t *k = knife_here();
	double E = DBL_EPSILON, ld = sqrt(dd), lq = sqrt(vec_dot(&q->qp, &q->qp));
	double eqp = 2 * k->eb + 8 * E * (knife_mag(&q->qp) + fabs(q->qa));
	double edp = 2 * k->ed + 8 * E;
	/* t is a dyadic fraction of tc: the bisection moves with it. */
	double etc = (eqp * ld + lq * edp) / dd + fabs(tc) * 2 * edp / ld +
	    4 * E * fabs(tc);
	double et = (tc != 0 ? fabs(t / tc) * etc : 0) + 2 * E * fabs(t);
	double eh = knife_point(k, &obj->hitloc, t, et), ea = eh + 4 * E * (knife_mag(&obj->hitloc) +
	    knife_mag(&rs->base));

	knife_edge(k, "a revsurf's height (0)", h, ea);
	knife_edge(k, "a revsurf's height (its top)", h - rs->height, ea +
	    E * rs->height);
	knife_edge(k, "a revsurf's hit at the ray's base", t, et);
	knife_edge(k, "a revsurf's hit at the z tolerance",
	    obj->hitloc.z - EXT(REV_Z_TOL), eh);
	knife_hit(k, obj, et, eh, 8 * (ea + E));
}

/* Do a and b have opposite signs? */
static int
opposite(double a, double b)
{
	return (a < 0 && b > 0) || (a > 0 && b < 0);
}

/* Store in obj the hit point at t along dir from base and its normal; return the height. */
static double
store_hit(object_t *obj, const vec_t *base, const vec_t *dir, double t)
{
	revsurf_t *rs = obj->priv;
	vec_t radial, s;
	double h, r, slope;

	vec_scale(t, dir, &obj->hitloc);
	vec_sum(&obj->hitloc, base, &obj->hitloc);
	vec_diff(&rs->base, &obj->hitloc, &radial);
	h = split(&radial, &rs->axis, &radial);
	r = profile(rs->surfer, h, &slope);
	vec_scale((ext_t)r * slope, &rs->axis, &s);
	vec_diff(&s, &radial, &obj->normal);
	vec_unit(&obj->normal, &obj->normal);
	return h;
}

/*
 * The distance to the hit, or -1 (docs/rules.md, "Surfaces of
 * revolution").  The ray hits only
 * when it is inside the surface at its closest approach t_c to the axis
 * and outside at its base; the root between is bisected.  The hit point
 * and normal are stored before any rejection: on height (which then makes
 * the normal NaN), then t <= 0, then z.
 */
double
revsurf_hits(vec_t *base, vec_t *dir, object_t *obj)
{
	revsurf_t *rs = obj->priv;
	struct revray q;
	vec_t q0;
	double dd, tc, a, b, mid, ga, gm, h, t;

	vec_diff(&rs->base, base, &q0);
	q.qa = split(&q0, &rs->axis, &q.qp);
	q.da = split(dir, &rs->axis, &q.dp);
	dd = vec_dot(&q.dp, &q.dp);
	if (dd == 0)
		return -1;	/* along the axis */
	tc = -(ext_t)vec_dot(&q.qp, &q.dp) / dd;
	ga = gap(rs, &q, 0);
	gm = gap(rs, &q, tc);
	if (knife_on) {
		gap_knife(&q, 0, ga);
		gap_knife(&q, tc, gm);
	}
	if (!opposite(ga, gm))
		return -1;
	a = 0;
	b = tc;
	while ((ext_t)b - a > EXT(REV_BRACKET)) {
		mid = ((ext_t)a + b) / 2;
		/*
		 * Far along a ray almost parallel to the axis, a and b can be
		 * neighbouring doubles more than REV_BRACKET apart: mid is one
		 * of them, and the bracket would never shrink.  The step that
		 * follows would either end the loop with t = mid, which the
		 * break gives too, or change nothing for ever.
		 */
		if (mid <= a || mid >= b)
			break;
		gm = gap(rs, &q, mid);
		if (knife_on)
			gap_knife(&q, mid, gm);
		if (opposite(ga, gm)) {
			b = mid;
		} else {
			a = mid;
			ga = gm;
		}
	}
	t = ((ext_t)a + b) / 2;
	h = store_hit(obj, base, dir, t);
	if (knife_on)
		revsurf_knife(obj, &q, dd, tc, t, h);
	if (h < 0 || h > rs->height) {
		/*
		 * A height rejection leaves the point and an unusable normal
		 * (docs/rules.md, "A revsurf's height rejection"): a mirror
		 * ray that later leaves this object from that state has a NaN
		 * direction and finds nothing, as the instructor's images
		 * show; a transmission ray reads only the point.  NAN, not
		 * 0.0 / 0.0: the sanitizer build traps a division by zero.
		 */
		vec_set(&obj->normal, NAN, NAN, NAN);
		return -1;
	}
	if (t <= 0 || obj->hitloc.z > EXT(REV_Z_TOL))
		return -1;
	return t;
}

/*
 * The largest radius a root can have: the profile's largest value for
 * heights within REV_BRACKET of 0 .. height.
 */
static double
max_radius(const revsurf_t *rs)
{
	if (rs->surfer == 1)
		return 4 + 2 * EXT(REV_BRACKET) / 3;
	return 1.5;
}

/*
 * The box of a surface of revolution.  A hit lies within REV_BRACKET of a
 * root of gap (the bracket holds one), whose height is within REV_BRACKET
 * of 0 .. height and whose distance to the axis is the radius there: so
 * the box of the axis segment, widened by the largest radius.
 */
static void
revsurf_bounds(object_t *obj, double reach, box_t *box)
{
	revsurf_t *rs = obj->priv;
	double r = max_radius(rs) + 2 * EXT(REV_BRACKET);
	vec_t end, d;

	vec_set(&d, r, r, r);
	vec_scale(-REV_BRACKET, &rs->axis, &end);
	vec_sum(&end, &rs->base, &end);
	box_empty(box);
	box_add(box, &end);
	vec_scale(rs->height + EXT(REV_BRACKET), &rs->axis, &end);
	vec_sum(&end, &rs->base, &end);
	box_add(box, &end);
	vec_diff(&d, &box->lo, &box->lo);
	vec_sum(&box->hi, &d, &box->hi);
	box_grow(box, box_slack(reach, box));
}

/* Print a surface of revolution in the log's layout. */
static void
revsurf_dump(FILE *out, object_t *obj)
{
	revsurf_t *rs = obj->priv;

	object_dump_head(out, obj);
	dump_line(out, "surfer", 1, NULL, &rs->surfer, " \n");
	dump_vec(out, "direction", &rs->direction);
	dump_vec(out, "base", &rs->base);
	fprintf(out, "\n");
}

static const object_kind_t revsurf_kind = {
	.id = KIND_REVSURF,
	.type = "revsurf",
	.hits = revsurf_hits,
	.dumper = revsurf_dump,
	.cost = REV_COST,	/* about the calls of gap() in one test */
	.bounds = revsurf_bounds,
};

/* Make a surface of revolution entity. */
static int
revsurf_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	revsurf_t *rs = malloc(sizeof(*rs));

	if (rs) {
		rs->surfer = (int)a->v[A_SURFER].x;
		rs->base = a->v[A_BASE];
		rs->direction = a->v[A_DIRECTION];
		vec_unit(&rs->direction, &rs->axis);
		rs->height = a->v[A_HEIGHT].x;
	}
	return object_add(m, name, &revsurf_kind, a, rs, s);
}

const entity_t revsurf_entity = {
	.keyword = "revsurf",
	.allowed = ATTR(A_MATERIAL) | ATTR(A_SURFER) | ATTR(A_BASE) |
	    ATTR(A_DIRECTION) | ATTR(A_HEIGHT),
	.required = ATTR(A_MATERIAL) | ATTR(A_SURFER) | ATTR(A_BASE) |
	    ATTR(A_DIRECTION) | ATTR(A_HEIGHT),
	.make = revsurf_make,
};
