/*
 * spotlight.c - spotlights: point lights that shine only into a cone of
 * half-angle theta degrees around the direction towards point.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

typedef struct spotlight_type {
	vec_t direction;	/* unit, from the location towards the point */
	double theta;		/* half-angle, degrees */
	double costheta;
} spotlight_t;

/*
 * The knife edge of the cone test of the direction d (not yet a unit
 * vector) from the hit point, whose error is k->eh, to the light.
 */
static void
spotlight_knife(knife_t *k, const spotlight_t *sp, const vec_t *d)
{
	double l = sqrt(vec_dot(d, d));
	vec_t u;

	vec_unit(d, &u);
	knife_edge(k, "a spotlight's cone", vec_dot(&u, &sp->direction) -
	    sp->costheta, l > 0 ? k->eh / l + 8 * DBL_EPSILON : HUGE_VAL);
}

/* Is hit inside the cone?  unit(H - location) . direction > cos(theta), strictly. */
static int
spotlight_visible(light_t *lt, vec_t *hit, drgb_t *emiss)
{
	spotlight_t *sp = lt->priv;
	vec_t d;

	(void)emiss;
	vec_diff(&lt->location, hit, &d);
	if (knife_on)
		spotlight_knife(knife_here(), sp, &d);
	vec_unit(&d, &d);
	return vec_dot(&d, &sp->direction) > sp->costheta;
}

/* Print a spotlight in the log's layout. */
static void
spotlight_dump(FILE *out, light_t *lt)
{
	spotlight_t *sp = lt->priv;

	light_dump_head(out, lt);
	dump_vec(out, "direction", &sp->direction);
	dump_line(out, "halfwidth", 1, &sp->theta, NULL, "   \n\n");
}

/* Make a spotlight entity. */
static int
spotlight_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	spotlight_t *sp;
	light_t *lt;
	vec_t d;

	vec_diff(&a->v[A_LOCATION], &a->v[A_POINT], &d);
	if (vec_len(&d) == 0)
		return scan_error(s, a->line[A_POINT], "spotlight '%s' is aimed "
		    "at its own location", name);
	sp = malloc(sizeof(*sp));
	if (sp == NULL)
		return scan_error(s, a->endline, "out of memory");
	vec_unit(&d, &sp->direction);
	sp->theta = a->v[A_THETA].x;
	sp->costheta = cos((ext_t)sp->theta * EXT(PI) / 180);
	lt = light_add(m, name, a, sp, s);
	if (lt == NULL)
		return -1;
	lt->visible = spotlight_visible;
	lt->dumper = spotlight_dump;
	return 0;
}

const entity_t spotlight_entity = {
	.keyword = "spotlight",
	.allowed = ATTR(A_LOCATION) | ATTR(A_EMISSIVITY) | ATTR(A_THETA) |
	    ATTR(A_POINT),
	.required = ATTR(A_LOCATION) | ATTR(A_EMISSIVITY) | ATTR(A_THETA) |
	    ATTR(A_POINT),
	.make = spotlight_make,
};
