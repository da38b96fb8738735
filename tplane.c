/*
 * tplane.c - tiled planes, a checkerboard of two materials.
 *
 * The C labs' form tiles world x and z: with dimension dx dz the tile of a
 * hit H is ix = (int)((H.x + 10000) / dx), iz = (int)((H.z + 10000) / dz),
 * and an even ix + iz shows material, an odd one altmaterial.  The later
 * form has xdir and dimensions w h and tiles the plane in its own axes:
 * with r = rot H (the point is not subtracted), relx = (int)(10000 + r.x / w)
 * and rely = (int)(10000 + r.y / h), an odd relx + rely shows material.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

typedef struct tplane_type {
	frame_t frame;		/* the plane, and the axes of the xdir form */
	material_t *alt;
	int xdir_form;		/* 1: xdir and dimensions; 0: dimension */
	double dim[2];		/* dx, dz of the C form */
} tplane_t;

/*
 * The knife edges of a tile: the truncations of the two tile coordinates
 * of the hit (a, b, of sizes dim; rotated when rot), within the bounds of
 * the hit point's error and of their own rounding.
 */
static void
tplane_knife(knife_t *k, const object_t *obj, double a, double b,
    const double *dim, int rot)
{
	double E = DBL_EPSILON, eh = k->obj[obj->index].h;
	double c[2] = {a, b};
	int i;

	if (rot)
		eh += 3 * E * knife_mag(&obj->hitloc);
	for (i = 0; i < 2; i++) {
		double x = rot ? TILE_OFFSET + c[i] / dim[i] :
		    (c[i] + TILE_OFFSET) / dim[i];

		knife_trunc(k, "a tile's edge", x, eh / dim[i] +
		    2 * E * (fabs(x) + TILE_OFFSET / dim[i]), -1e9, 1e9);
	}
}

/* The material of the tile the last hit point lies in. */
static material_t *
tplane_select(object_t *obj)
{
	tplane_t *tp = obj->priv;
	vec_t *h = &obj->hitloc, r;
	int i, j;

	if (!tp->xdir_form) {
		i = trunc_int(((ext_t)h->x + TILE_OFFSET) / tp->dim[0]);
		j = trunc_int(((ext_t)h->z + TILE_OFFSET) / tp->dim[1]);
		if (knife_on)
			tplane_knife(knife_here(), obj, h->x, h->z, tp->dim, 0);
		return (i + j) % 2 == 0 ? obj->mat : tp->alt;
	}
	frame_local(&tp->frame, h, &r);
	i = trunc_int(TILE_OFFSET + (ext_t)r.x / tp->frame.dims[0]);
	j = trunc_int(TILE_OFFSET + (ext_t)r.y / tp->frame.dims[1]);
	if (knife_on)
		tplane_knife(knife_here(), obj, r.x, r.y, tp->frame.dims, 1);
	return (i + j) % 2 != 0 ? obj->mat : tp->alt;
}

/* The ambient reflectivity of the tile hit. */
static void
tplane_getamb(object_t *obj, drgb_t *value)
{
	*value = tplane_select(obj)->ambient;
}

/* The diffuse reflectivity of the tile hit. */
static void
tplane_getdiff(object_t *obj, drgb_t *value)
{
	*value = tplane_select(obj)->diffuse;
}

/* Print the tiled plane in the log's layout. */
static void
tplane_dump(FILE *out, object_t *obj)
{
	tplane_t *tp = obj->priv;

	plane_dump_geometry(out, obj);
	if (tp->xdir_form) {
		frame_dump(out, &tp->frame, 0);
	} else {
		dump_pair(out, "dimension", tp->dim[0], tp->dim[1]);
		dump_head(out, "altmaterial", tp->alt->name);
	}
	fprintf(out, "\n");
}

static const object_kind_t tplane_kind = {
	.id = KIND_TPLANE,
	.type = "tplane",
	.hits = plane_hits,
	.dumper = tplane_dump,
	.getamb = tplane_getamb,
	.getdiff = tplane_getdiff,
	.cost = 1,
	.planar = 1,
	.misses = planar_misses,
	.rejects = planar_rejects,
	.view = plane_view,
	/* no bounds: unbounded, tested on the side of the hierarchy */
};

/* Make a tiled plane in either form. */
static int
tplane_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	tplane_t *tp;
	int xform = (a->seen & ATTR(A_XDIR)) != 0;

	if (xform && !(a->seen & ATTR(A_DIMENSIONS)))
		return scan_error(s, a->endline, "tiled_plane '%s' has 'xdir' "
		    "but no 'dimensions'", name);
	if (!xform && !(a->seen & ATTR(A_DIMENSION)))
		return scan_error(s, a->endline, "tiled_plane '%s' has no "
		    "'dimension' (or 'xdir' and 'dimensions')", name);
	if (a->seen & ATTR(A_DIMENSION) && a->seen & ATTR(A_DIMENSIONS))
		return scan_error(s, a->line[A_DIMENSIONS], "tiled_plane '%s' "
		    "has both 'dimension' and 'dimensions'", name);
	tp = calloc(1, sizeof(*tp));
	if (tp) {
		tp->alt = a->altmaterial;
		tp->xdir_form = xform;
		tp->dim[0] = a->v[A_DIMENSION].x;
		tp->dim[1] = a->v[A_DIMENSION].y;
		plane_init(&tp->frame.plane, a);
		if (xform && frame_init(&tp->frame, a, s) < 0) {
			free(tp);
			return -1;
		}
	}
	return object_add(m, name, &tplane_kind, a, tp, s);
}

const entity_t tplane_entity = {
	.keyword = "tiled_plane",
	.allowed = ATTR(A_MATERIAL) | ATTR(A_NORMAL) | ATTR(A_POINT) |
	    ATTR(A_DIMENSION) | ATTR(A_ALTMATERIAL) | ATTR(A_XDIR) |
	    ATTR(A_DIMENSIONS),
	.required = ATTR(A_MATERIAL) | ATTR(A_NORMAL) | ATTR(A_POINT) |
	    ATTR(A_ALTMATERIAL),
	.make = tplane_make,
};
