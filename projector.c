/*
 * projector.c - projectors: lights that shine a texture through a
 * rectangle of their own (a finite plane, with no z test), like a slide
 * projector.  A point is lit only when the ray from the light to it passes
 * through the rectangle, and then by the emissivity times the texel there.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

typedef struct projector_type {
	frame_t frame;
	texture_t *tex;
	int mode;
	camera_t *cam;
} projector_t;

/*
 * The knife state for the ray from the light along dir (to the hit point,
 * whose error is k->eh): the light's location is exact.  The state of the
 * shadow ray is kept in the caller (illuminate) and put back after.
 */
static void
projector_knife_ray(knife_t *k, const vec_t *dir)
{
	double l = sqrt(vec_dot(dir, dir));

	k->eb = 0;
	k->ed = l > 0 ? k->eh / l + 4 * DBL_EPSILON : HUGE_VAL;
}

/* Does the ray from the light to hit pass through the slide?  Scales *emiss by the texel. */
static int
projector_visible(light_t *lt, vec_t *hit, drgb_t *emiss)
{
	projector_t *pj = lt->priv;
	vec_t dir, at, r;
	drgb_t texel;
	double t;

	vec_diff(&lt->location, hit, &dir);
	if (knife_on)
		projector_knife_ray(knife_here(), &dir);
	vec_unit(&dir, &dir);
	t = plane_distance(&pj->frame.plane, &lt->location, &dir);
	if (t < 0)
		return 0;
	vec_scale(t, &dir, &at);
	vec_sum(&at, &lt->location, &at);
	if (knife_on) {
		knife_t *k = knife_here();

		k->eh = knife_point(k, &at, t, k->et);
	}
	if (!frame_inside(&pj->frame, &at, &r))
		return 0;
	if (knife_on) {
		knife_t *k = knife_here();
		vec_t d;

		vec_diff(&pj->frame.plane.point, &at, &d);
		k->er = frame_knife_error(k, &pj->frame, &at, &d);
	}
	texture_texel(pj->tex, pj->mode, &pj->frame, pj->cam, &r, &texel);
	vec_mult(emiss, &texel, emiss);
	return 1;
}

/* Print a projector in the log's layout. */
static void
projector_dump(FILE *out, light_t *lt)
{
	projector_t *pj = lt->priv;

	light_dump_head(out, lt);
	dump_head(out, "projector", "");
	dump_vec(out, "normal", &pj->frame.plane.normal);
	dump_vec(out, "point", &pj->frame.plane.point);
	frame_dump(out, &pj->frame, 1);
	fprintf(out, "%-12s %-16s\n", "texname", pj->tex->name);
	dump_line(out, "mode", 1, NULL, &pj->mode, "\n\n");
}

/* Make a projector entity. */
static int
projector_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	projector_t *pj = (projector_t *)fplane_frame(a, sizeof(*pj), s);
	light_t *lt;

	if (pj == NULL)
		return -1;
	pj->tex = a->texture;
	pj->mode = (int)a->v[A_MODE].x;
	pj->cam = m->cam;
	lt = light_add(m, name, a, pj, s);
	if (lt == NULL)
		return -1;
	lt->visible = projector_visible;
	lt->dumper = projector_dump;
	return 0;
}

const entity_t projector_entity = {
	.keyword = "projector",
	.allowed = ATTR(A_LOCATION) | ATTR(A_EMISSIVITY) | ATTR(A_POINT) |
	    ATTR(A_NORMAL) | ATTR(A_XDIR) | ATTR(A_DIMENSIONS) |
	    ATTR(A_TEXNAME) | ATTR(A_MODE),
	.required = ATTR(A_LOCATION) | ATTR(A_EMISSIVITY) | ATTR(A_POINT) |
	    ATTR(A_NORMAL) | ATTR(A_XDIR) | ATTR(A_DIMENSIONS) |
	    ATTR(A_TEXNAME),
	.make = projector_make,
};
