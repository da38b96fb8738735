/*
 * sphere.c - spheres: the lab 4 hits function.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/* The normal at the sphere's hit point, unit(hitloc - center) (object_normal). */
static void
sphere_normal(object_t *obj)
{
	sphere_t *sp = obj->priv;

	vec_diff(&sp->center, &obj->hitloc, &obj->normal);
	vec_unit(&obj->normal, &obj->normal);
}

/*
 * The knife edges of a sphere test (explain/knife.c): the bounds of the
 * errors of vp = center - base, a, b, c and disc, from the ray's, and the
 * tests of disc > 0 and of the hit's z; then the hit's own bounds.
 */
static void
sphere_knife(knife_t *k, const object_t *obj, const vec_t *vp, double a,
    double b, double c, double disc, double t, const vec_t *h)
{
	const sphere_t *sp = obj->priv;
	double E = DBL_EPSILON, v = sqrt(vec_dot(vp, vp)), r = sp->radius;
	double evp = k->eb + E * v, ea = 2 * k->ed + 3 * E;
	double eb = 2 * (evp + v * k->ed) + 3 * E * fabs(b);
	double ec = 2 * v * evp + 3 * E * (v * v + r * r);
	double ed = 2 * fabs(b) * eb + 4 * (fabs(c) * ea + fabs(a) * ec) +
	    3 * E * (b * b + 4 * fabs(a * c));
	double sq, esq, et, eh;

	knife_edge(k, "a sphere's silhouette (disc = 0)", disc, ed);
	if (!(disc > 0))
		return;
	sq = sqrt(disc);
	esq = ed / (sq + sqrt(fmax(disc - ed, 0))) + E * sq;
	et = (eb + esq) / (2 * fabs(a)) + fabs(t) * ea / fabs(a) +
	    2 * E * fabs(t);
	eh = knife_point(k, h, t, et);
	knife_edge(k, "a sphere's hit at z = 0", h->z, eh);
	knife_hit(k, obj, et, eh, (eh + 2 * E * r) / r + 4 * E);
}

/*
 * The distance from base along the unit vector dir to where the ray enters
 * the sphere, or -1: a miss, a tangent, or an entry point at z > 0.  The
 * hit point and normal are stored whenever the ray meets the sphere, even
 * when the z test then rejects it (docs/rules.md, "State the images
 * depend on");
 * the normal is left due, made when it is read (object_normal).
 */
double
sphere_hits(vec_t *base, vec_t *dir, object_t *obj)
{
	sphere_t *sp = obj->priv;
	vec_t vp, h;
	double a, b, c, disc, t;

	vec_diff(&sp->center, base, &vp);
	c = vec_dot(&vp, &vp) - (ext_t)sp->radius * sp->radius;
	a = vec_dot(dir, dir);
	b = 2 * (ext_t)vec_dot(&vp, dir);
	disc = (ext_t)b * b - 4 * (ext_t)a * c;
	if (!(disc > 0)) {
		if (knife_on)
			sphere_knife(knife_here(), obj, &vp, a, b, c, disc, 0,
			    NULL);
		return -1;
	}
	t = ((ext_t)-b - vec_sqrt(disc)) / (2 * (ext_t)a);
	vec_scale(t, dir, &h);
	vec_sum(&h, base, &h);
	obj->hitloc = h;
	obj->normal_due = 1;
	if (knife_on)
		sphere_knife(knife_here(), obj, &vp, a, b, c, disc, t, &h);
	if (h.z > 0)
		return -1;
	return t;
}

/* Print the sphere in the log's layout. */
static void
sphere_dump(FILE *out, object_t *obj)
{
	sphere_t *sp = obj->priv;

	object_dump_head(out, obj);
	dump_vec(out, "center", &sp->center);
	dump_line(out, "radius", 1, &sp->radius, NULL, "\n\n");
}

/*
 * The sphere's box.  sphere_hits rounds |vp|^2 - r^2, so disc > 0 admits
 * rays that pass up to sqrt(r^2 + 6 eps (reach^2 + r^2)) from the center
 * (the errors of b^2, 4ac and their difference); 16 eps is safe.
 */
static void
sphere_bounds(object_t *obj, double reach, box_t *box)
{
	sphere_t *sp = obj->priv;
	double r2 = (ext_t)sp->radius * sp->radius;
	double r = sqrt(r2 + 16 * DBL_EPSILON * ((ext_t)reach * reach + r2));
	vec_t d;

	vec_set(&d, r, r, r);
	vec_diff(&d, &sp->center, &box->lo);
	vec_sum(&sp->center, &d, &box->hi);
	box_grow(box, box_slack(reach, box));
	box->ball = (ext_t)r + box_slack(reach, box);
}

static const object_kind_t sphere_kind = {
	.id = KIND_SPHERE,
	.type = "sphere",
	.hits = sphere_hits,
	.dumper = sphere_dump,
	.cost = 1,
	.bounds = sphere_bounds,
	.misses = sphere_misses,
	.normal = sphere_normal,
	.pooled = 1,
};

/* Make a sphere entity. */
static int
sphere_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	sphere_t *sp = object_priv(m, sizeof(*sp));

	if (sp) {
		sp->center = a->v[A_CENTER];
		sp->radius = a->v[A_RADIUS].x;
	}
	return object_add(m, name, &sphere_kind, a, sp, s);
}

const entity_t sphere_entity = {
	.keyword = "sphere",
	.allowed = ATTR(A_MATERIAL) | ATTR(A_CENTER) | ATTR(A_RADIUS),
	.required = ATTR(A_MATERIAL) | ATTR(A_CENTER) | ATTR(A_RADIUS),
	.make = sphere_make,
};
