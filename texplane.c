/*
 * texplane.c - textured finite planes: an fplane whose ambient and diffuse
 * reflectivities are multiplied by the texel under the hit point.
 */
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

typedef struct texplane_type {
	frame_t frame;		/* first: fplane_hits works on it */
	texture_t *tex;
	int mode;		/* 0: fit to the rectangle; 1: tile */
	camera_t *cam;		/* mode 1 tiles one texel per camera pixel */
} texplane_t;

/* The texel under the last hit point. */
static void
texplane_texel(object_t *obj, drgb_t *texel)
{
	texplane_t *tp = obj->priv;
	vec_t r;

	frame_coords(&tp->frame, &obj->hitloc, &r);
	if (knife_on) {
		knife_t *k = knife_here();
		vec_t d;

		vec_diff(&tp->frame.plane.point, &obj->hitloc, &d);
		k->eh = k->obj[obj->index].h;
		k->er = frame_knife_error(k, &tp->frame, &obj->hitloc, &d);
	}
	texture_texel(tp->tex, tp->mode, &tp->frame, tp->cam, &r, texel);
}

/* The ambient reflectivity times the texel. */
static void
texplane_getamb(object_t *obj, drgb_t *value)
{
	drgb_t texel;

	texplane_texel(obj, &texel);
	vec_mult(&obj->mat->ambient, &texel, value);
}

/* The diffuse reflectivity times the texel. */
static void
texplane_getdiff(object_t *obj, drgb_t *value)
{
	drgb_t texel;

	texplane_texel(obj, &texel);
	vec_mult(&obj->mat->diffuse, &texel, value);
}

/* Print a texplane in the log's layout. */
static void
texplane_dump(FILE *out, object_t *obj)
{
	texplane_t *tp = obj->priv;

	plane_dump_geometry(out, obj);
	frame_dump(out, &tp->frame, 1);
	fprintf(out, "%-12s %-16s\n", "texname", tp->tex->name);
	dump_line(out, "mode", 1, NULL, &tp->mode, "\n\n");
}

static const object_kind_t texplane_kind = {
	.id = KIND_TEXPLANE,
	.type = "texplane",
	.hits = fplane_hits,
	.dumper = texplane_dump,
	.getamb = texplane_getamb,
	.getdiff = texplane_getdiff,
	.cost = 1,
	.bounds = fplane_bounds,
	.planar = 1,
	.misses = planar_misses,
	.rejects = fplane_rejects,
	.view = plane_view,
};

/* Make a texplane entity. */
static int
texplane_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	texplane_t *tp = (texplane_t *)fplane_frame(a, sizeof(texplane_t), s);

	if (tp == NULL)
		return -1;
	tp->tex = a->texture;
	tp->mode = (int)a->v[A_MODE].x;
	tp->cam = m->cam;
	return object_add(m, name, &texplane_kind, a, tp, s);
}

const entity_t texplane_entity = {
	.keyword = "texplane",
	.allowed = ATTR(A_MATERIAL) | ATTR(A_NORMAL) | ATTR(A_POINT) |
	    ATTR(A_XDIR) | ATTR(A_DIMENSIONS) | ATTR(A_TEXNAME) |
	    ATTR(A_MODE),
	.required = ATTR(A_MATERIAL) | ATTR(A_NORMAL) | ATTR(A_POINT) |
	    ATTR(A_XDIR) | ATTR(A_DIMENSIONS) | ATTR(A_TEXNAME),
	.make = texplane_make,
};
