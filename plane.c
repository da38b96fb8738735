/*
 * plane.c - infinite planes.  Every plane-like kind (tiled_plane, fplane,
 * texplane, triangle) keeps a plane_t first in its private data, so that
 * plane_hits serves them all.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/*
 * The knife edges of plane_distance (explain/knife.c): the signs of
 * N.P - N.base and of N.dir, each within the bounds of their errors (the
 * unit normal's own rounding included); k->et gets the distance's bound.
 */
static void
plane_knife(knife_t *k, const plane_t *p, const vec_t *base, double ndotd,
    double ndotb, double t)
{
	double E = DBL_EPSILON, ep = 5 * E * knife_mag(&p->point);
	double eb = k->eb + 5 * E * knife_mag(base), ed = k->ed + 5 * E;

	knife_edge(k, "the side of a plane a ray starts on",
	    (ext_t)p->ndotp - ndotb, ep + eb);
	knife_edge(k, "a ray parallel to a plane", ndotd, ed);
	k->et = ndotd != 0 ? (ep + eb) / fabs(ndotd) + fabs(t) * ed /
	    fabs(ndotd) + 2 * E * fabs(t) : HUGE_VAL;
}

/*
 * The distance from base along dir to the plane p, or -1: parallel or
 * behind.  The signs of N.P - N.base (as exact as its terms: the
 * difference of two doubles is zero only when they are equal) and of
 * N.dir tell the second without the division.
 */
double
plane_distance(const plane_t *p, const vec_t *base, const vec_t *dir)
{
	double ndotd = vec_dot(&p->normal, dir), ndotb, t;

	if (base == p->view)
		ndotb = p->view_ndotb;	/* a camera ray: see plane_view */
	else
		ndotb = vec_dot(&p->normal, base);

	if (!(p->ndotp > ndotb && ndotd > 0) &&
	    !(p->ndotp < ndotb && ndotd < 0)) {
		if (knife_on)
			plane_knife(knife_here(), p, base, ndotd, ndotb, 0);
		return -1;
	}
	t = ((ext_t)p->ndotp - ndotb) / ndotd;
	if (knife_on)
		plane_knife(knife_here(), p, base, ndotd, ndotb, t);
	return t > 0 ? t : -1;
}

/*
 * The distance from base along the unit vector dir to the plane, or -1:
 * parallel, behind the base, or a hit point at z > PLANE_Z_TOL.  The hit
 * point and normal are stored whenever t > 0, before the z test.
 */
double
plane_hits(vec_t *base, vec_t *dir, object_t *obj)
{
	plane_t *p = obj->priv;
	double t = plane_distance(p, base, dir);
	vec_t h;

	if (t < 0)
		return -1;
	vec_scale(t, dir, &h);
	vec_sum(&h, base, &h);
	obj->hitloc = h;
	obj->normal = p->normal;
	if (knife_on) {
		knife_t *k = knife_here();
		double eh = knife_point(k, &h, t, k->et);

		knife_edge(k, "a plane's hit at the z tolerance",
		    h.z - EXT(PLANE_Z_TOL), eh);
		knife_hit(k, obj, k->et, eh, 4 * DBL_EPSILON);
	}
	if (h.z > EXT(PLANE_Z_TOL))
		return -1;
	return t;
}

/*
 * Set p to the plane through point with the given normal, made a unit
 * vector.  normal . point is kept: vec_dot returns a double, so the value
 * kept is the one plane_distance would compute at every call.
 */
void
plane_set(plane_t *p, const vec_t *normal, const vec_t *point)
{
	vec_unit(normal, &p->normal);
	p->point = *point;
	p->ndotp = vec_dot(&p->normal, &p->point);
	p->view = NULL;
}

/*
 * Keep normal . view for the rays from view, the camera's viewpoint, which
 * does not move: plane_distance takes it from here instead of computing
 * the same double again.  Serves every planar kind (obj->priv begins with
 * a plane_t).
 */
void
plane_view(object_t *obj, const vec_t *view)
{
	plane_t *p = obj->priv;

	p->view = view;
	p->view_ndotb = vec_dot(&p->normal, view);
}

/* Fill p from the attributes: the normal is made a unit vector. */
void
plane_init(plane_t *p, attrs_t *a)
{
	plane_set(p, &a->v[A_NORMAL], &a->v[A_POINT]);
}

/* Print the plane part of a plane-like object's dump. */
void
plane_dump_geometry(FILE *out, object_t *obj)
{
	plane_t *p = obj->priv;

	object_dump_head(out, obj);
	dump_vec(out, "normal", &p->normal);
	dump_vec(out, "point", &p->point);
}

/* Print a plane in the log's layout. */
static void
plane_dump(FILE *out, object_t *obj)
{
	plane_dump_geometry(out, obj);
	fprintf(out, "\n");
}

static const object_kind_t plane_kind = {
	.id = KIND_PLANE,
	.type = "plane",
	.hits = plane_hits,
	.dumper = plane_dump,
	.cost = 1,
	.planar = 1,
	.misses = planar_misses,
	.rejects = planar_rejects,
	.view = plane_view,
	/* no bounds: unbounded, tested on the side of the hierarchy */
};

/* Make a plane entity. */
static int
plane_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	plane_t *p = malloc(sizeof(*p));

	if (p)
		plane_init(p, a);
	return object_add(m, name, &plane_kind, a, p, s);
}

const entity_t plane_entity = {
	.keyword = "plane",
	.allowed = ATTR(A_MATERIAL) | ATTR(A_NORMAL) | ATTR(A_POINT),
	.required = ATTR(A_MATERIAL) | ATTR(A_NORMAL) | ATTR(A_POINT),
	.make = plane_make,
};
