/*
 * frame.c - the axes of a plane: the rotation that takes world vectors
 * into plane coordinates, shared by fplane, tiled_plane (xdir form),
 * texplane and projector.
 *
 * The rows are row0 = unit(xdir - (xdir.N) N), row2 = N and
 * row1 = row2 x row0, so r = rot v has r.x along the projected xdir, r.y
 * across it in the plane, and r.z along the normal.
 */
#include <float.h>
#include <math.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

static void frame_knife(knife_t *k, const frame_t *f, const vec_t *h,
    const vec_t *d, double c, int i);

/* Fill f from the attributes (its plane must be set); -1 if xdir is along the normal. */
int
frame_init(frame_t *f, attrs_t *a, scan_t *s)
{
	vec_t *n = &f->plane.normal, proj;

	f->xdir = a->v[A_XDIR];
	vec_scale(vec_dot(&f->xdir, n), n, &proj);
	vec_diff(&proj, &f->xdir, &proj);
	if (vec_len(&proj) <= EXT(1e-9) * vec_len(&f->xdir))
		return scan_error(s, a->line[A_XDIR], "'xdir' must not be "
		    "parallel to 'normal'");
	vec_unit(&proj, &f->row[0]);
	vec_unit(n, &f->row[2]);
	vec_cross(&f->row[2], &f->row[0], &f->row[1]);
	f->dims[0] = a->v[A_DIMENSIONS].x;
	f->dims[1] = a->v[A_DIMENSIONS].y;
	return 0;
}

/* r = rot v: v in the plane's coordinates. */
void
frame_local(const frame_t *f, const vec_t *v, vec_t *r)
{
	vec_t t;

	t.x = vec_dot(&f->row[0], v);
	t.y = vec_dot(&f->row[1], v);
	t.z = vec_dot(&f->row[2], v);
	*r = t;
}

/* r = rot (h - point): the world point h in the plane's coordinates. */
void
frame_coords(const frame_t *f, const vec_t *h, vec_t *r)
{
	vec_t d;

	vec_diff(&f->plane.point, h, &d);
	frame_local(f, &d, r);
}

/*
 * Is the world point h inside the rectangle (0..w, 0..h from the point)?
 * r->x and r->y get h's plane coordinates as frame_coords computes them;
 * r->z, which no caller reads, is not computed, nor r->y when r->x is
 * already outside (a third of an fplane test's arithmetic).
 */
int
frame_inside(const frame_t *f, const vec_t *h, vec_t *r)
{
	vec_t d;

	vec_diff(&f->plane.point, h, &d);
	r->x = vec_dot(&f->row[0], &d);
	if (knife_on)
		frame_knife(knife_here(), f, h, &d, r->x, 0);
	if (!(r->x >= 0 && r->x <= f->dims[0]))
		return 0;
	r->y = vec_dot(&f->row[1], &d);
	if (knife_on)
		frame_knife(knife_here(), f, h, &d, r->y, 1);
	return r->y >= 0 && r->y <= f->dims[1];
}

/*
 * The bound of the error of a plane coordinate of the point h (whose own
 * bound is k->eh), d = h - point: the rounding of d, of the rows and of
 * the dot product.
 */
double
frame_knife_error(const knife_t *k, const frame_t *f, const vec_t *h,
    const vec_t *d)
{
	return k->eh + 2 * DBL_EPSILON * (knife_mag(h) +
	    knife_mag(&f->plane.point)) + 8 * DBL_EPSILON * knife_mag(d);
}

/* The knife edges of frame_inside's test of coordinate c (axis i). */
static void
frame_knife(knife_t *k, const frame_t *f, const vec_t *h, const vec_t *d,
    double c, int i)
{
	double e = frame_knife_error(k, f, h, d);

	knife_edge(k, "a rectangle's edge", c, e);
	knife_edge(k, "a rectangle's edge", c - f->dims[i], e +
	    DBL_EPSILON * f->dims[i]);
}

/* Print dimensions, xdir, projected and (when matrix) the rotation. */
void
frame_dump(FILE *out, const frame_t *f, int matrix)
{
	int i;

	dump_pair(out, "dimensions", f->dims[0], f->dims[1]);
	dump_xyz(out, "xdir", &f->xdir, "\n");
	dump_xyz(out, "projected", &f->row[0], "\n");
	if (!matrix)
		return;
	fprintf(out, "rotation matrix\n");
	for (i = 0; i < 3; i++)
		fprintf(out, "%12s%8.3f%8.3f%8.3f\n", "", f->row[i].x,
		    f->row[i].y, f->row[i].z);
}
