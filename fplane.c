/*
 * fplane.c - finite planes: a rectangle of w by h in the plane, from the
 * point along the projected xdir and across it.
 */
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/*
 * The distance to the rectangle, or -1.  The plane's hit point is stored
 * first (plane_hits), then r = rot (H - point) must lie in 0..w by 0..h.
 */
double
fplane_hits(vec_t *base, vec_t *dir, object_t *obj)
{
	double t = plane_hits(base, dir, obj);
	vec_t r;

	if (t < 0)
		return -1;
	if (!frame_inside(obj->priv, &obj->hitloc, &r))
		return -1;
	return t;
}

/*
 * The box of a finite plane or texplane: its four corners, point + u w
 * row0 + v h row1, and the slack of the rounding of H and of r.
 */
void
fplane_bounds(object_t *obj, double reach, box_t *box)
{
	frame_t *f = obj->priv;
	vec_t c, s;
	int u, v;

	box_empty(box);
	for (u = 0; u < 2; u++) {
		for (v = 0; v < 2; v++) {
			vec_scale((ext_t)u * f->dims[0], &f->row[0], &c);
			vec_scale((ext_t)v * f->dims[1], &f->row[1], &s);
			vec_sum(&c, &s, &c);
			vec_sum(&c, &f->plane.point, &c);
			box_add(box, &c);
		}
	}
	box_grow(box, box_slack(reach, box));
}

/* Print a finite plane in the log's layout. */
static void
fplane_dump(FILE *out, object_t *obj)
{
	plane_dump_geometry(out, obj);
	frame_dump(out, obj->priv, 1);
	fprintf(out, "\n");
}

/* Make the frame of a finite plane or texplane from the attributes; NULL on an error. */
frame_t *
fplane_frame(attrs_t *a, size_t size, scan_t *s)
{
	frame_t *f = calloc(1, size);

	if (f == NULL) {
		scan_error(s, a->endline, "out of memory");
		return NULL;
	}
	plane_init(&f->plane, a);
	if (frame_init(f, a, s) < 0) {
		free(f);
		return NULL;
	}
	return f;
}

static const object_kind_t fplane_kind = {
	.id = KIND_FPLANE,
	.type = "fplane",
	.hits = fplane_hits,
	.dumper = fplane_dump,
	.cost = 1,
	.bounds = fplane_bounds,
	.planar = 1,
	.misses = planar_misses,
	.rejects = fplane_rejects,
	.view = plane_view,
};

/* Make a finite plane entity. */
static int
fplane_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	frame_t *f = fplane_frame(a, sizeof(frame_t), s);

	if (f == NULL)
		return -1;
	return object_add(m, name, &fplane_kind, a, f, s);
}

const entity_t fplane_entity = {
	.keyword = "fplane",
	.allowed = ATTR(A_MATERIAL) | ATTR(A_NORMAL) | ATTR(A_POINT) |
	    ATTR(A_XDIR) | ATTR(A_DIMENSIONS),
	.required = ATTR(A_MATERIAL) | ATTR(A_NORMAL) | ATTR(A_POINT) |
	    ATTR(A_XDIR) | ATTR(A_DIMENSIONS),
	.make = fplane_make,
};
