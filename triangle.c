/*
 * triangle.c - triangles: the plane through vertex1 with the normal
 * unit((v2 - v1) x (v3 - v1)), and an inside test per edge.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

typedef struct triangle_type {
	plane_t plane;		/* first: plane_hits works on it */
	vec_t v[3];
} triangle_t;

/*
 * The knife edge of one edge test of a triangle: the sign of
 * ((b - a) x (H - a)) . N, within the bound of the hit point's error
 * (k->eh) and of the rounding of the products.
 */
static void
triangle_knife(knife_t *k, const triangle_t *tr, const vec_t *edge,
    const vec_t *toh, const vec_t *c, const vec_t *h, const vec_t *a)
{
	double E = DBL_EPSILON, le = sqrt(vec_dot(edge, edge));
	double lt = sqrt(vec_dot(toh, toh)), lc = sqrt(vec_dot(c, c));
	double e = le * (k->eh + 2 * E * (knife_mag(a) + knife_mag(h))) +
	    E * le * lt * 8 + 8 * E * lc;

	knife_edge(k, "a triangle's edge", vec_dot(c, &tr->plane.normal), e);
}

/*
 * The distance to the triangle, or -1.  The plane's hit point H is stored
 * first; H is inside when ((b - a) x (H - a)) . N >= 0 for every edge
 * (a, b) in (v1 v2), (v2 v3), (v3 v1).
 */
double
triangle_hits(vec_t *base, vec_t *dir, object_t *obj)
{
	triangle_t *tr = obj->priv;
	double t = plane_hits(base, dir, obj);
	vec_t edge, toh, c;
	int i;

	if (t < 0)
		return -1;
	for (i = 0; i < 3; i++) {
		vec_t *a = &tr->v[i], *b = &tr->v[(i + 1) % 3];

		vec_diff(a, b, &edge);
		vec_diff(a, &obj->hitloc, &toh);
		vec_cross(&edge, &toh, &c);
		if (knife_on)
			triangle_knife(knife_here(), tr, &edge, &toh, &c,
			    &obj->hitloc, a);
		if (vec_dot(&c, &tr->plane.normal) < 0)
			return -1;
	}
	return t;
}

/* Print a triangle. */
static void
triangle_dump(FILE *out, object_t *obj)
{
	triangle_t *tr = obj->priv;

	object_dump_head(out, obj);
	dump_vec(out, "vertex1", &tr->v[0]);
	dump_vec(out, "vertex2", &tr->v[1]);
	dump_vec(out, "vertex3", &tr->v[2]);
	dump_vec(out, "normal", &tr->plane.normal);
	fprintf(out, "\n");
}

/* The triangle's box: its vertices, and the slack of rounding. */
static void
triangle_bounds(object_t *obj, double reach, box_t *box)
{
	triangle_t *tr = obj->priv;
	int i;

	box_empty(box);
	for (i = 0; i < 3; i++)
		box_add(box, &tr->v[i]);
	box_grow(box, box_slack(reach, box));
}

static const object_kind_t triangle_kind = {
	.id = KIND_TRIANGLE,
	.type = "triangle",
	.hits = triangle_hits,
	.dumper = triangle_dump,
	.cost = 1,
	.bounds = triangle_bounds,
	.planar = 1,
	.misses = planar_misses,
	.rejects = planar_rejects,
	.view = plane_view,
};

/* Make a triangle entity; 'normal' and 'point' are accepted and ignored. */
static int
triangle_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	triangle_t *tr;
	vec_t e1, e2, n;

	vec_diff(&a->v[A_VERTEX1], &a->v[A_VERTEX2], &e1);
	vec_diff(&a->v[A_VERTEX1], &a->v[A_VERTEX3], &e2);
	vec_cross(&e1, &e2, &n);
	if (vec_len(&n) == 0)
		return scan_error(s, a->endline, "triangle '%s' has no area: "
		    "its vertices lie on one line", name);
	tr = malloc(sizeof(*tr));
	if (tr) {
		tr->v[0] = a->v[A_VERTEX1];
		tr->v[1] = a->v[A_VERTEX2];
		tr->v[2] = a->v[A_VERTEX3];
		plane_set(&tr->plane, &n, &tr->v[0]);
	}
	return object_add(m, name, &triangle_kind, a, tr, s);
}

const entity_t triangle_entity = {
	.keyword = "triangle",
	.allowed = ATTR(A_MATERIAL) | ATTR(A_VERTEX1) | ATTR(A_VERTEX2) |
	    ATTR(A_VERTEX3) | ATTR(A_NORMAL) | ATTR(A_POINT),
	.required = ATTR(A_MATERIAL) | ATTR(A_VERTEX1) | ATTR(A_VERTEX2) |
	    ATTR(A_VERTEX3),
	.make = triangle_make,
};
