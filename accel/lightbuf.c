/*
 * accel/lightbuf.c - light buffers (Haines and Greenberg, "The Light Buffer: a
 * shadow-testing accelerator", 1986): for a point, the objects seen in each
 * direction from it.  Each light has one, and so has the viewpoint.  This
 * file looks a direction up; accel/lbmake.c makes the buffers.
 *
 * A shadow ray from p towards a light is stopped only by an object that
 * holds a point of the segment from p to the light (within the rounding of
 * the ray), and every point of that segment is seen from the light in p's
 * direction.  A camera ray's points are all seen from the viewpoint in the
 * ray's own direction.  So such a ray tests the objects listed for its
 * direction instead of walking the hierarchy (bvh_any and bvh_closest in
 * bvh.c), nearest to the point first, until they lie beyond its reach.
 *
 * The directions are the six faces of a cube about the point: a direction
 * d whose largest component in magnitude is on axis a, of sign s, lies on
 * face (a, s) at u = d_b / |d_a|, v = d_c / |d_a|, where b and c are the
 * other two axes.  Each face has a grid over the rectangle its objects
 * cover, and a coarser one for the objects too wide for it.  An object is
 * listed in every cell its ball may cover: the ball of its box (bvh.c),
 * widened by how far a computed ray may stray from the exact one.  Every
 * list is sorted by how near the ball comes to the point.  Everything is
 * conservative by a margin far above the rounding of the lookup: a cell
 * may list an object that no ray of it meets, but never leaves out one
 * that a ray of it may hit.
 *
 * The lights' buffers are made only where shadow rays may stop at the
 * first occluder (nothing in the scene is transparent); all of them only
 * when there are enough objects for the hierarchy to be the slower way,
 * and only while the hierarchy and the buffers fit the memory budget.
 */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"
#include "accel/lightbuf.h"

/* Free a light buffer; NULL is fine. */
void
lightbuf_free(struct lightbuf_type *lb)
{
	if (lb == NULL)
		return;
	free(lb->start);
	free(lb->entries);
	free(lb->always);
	free(lb);
}

/*
 * The bounded objects in the direction d from the buffer's point, in the
 * lists of *out: those of the fine and the coarse cell of the direction,
 * and those of every direction, each sorted by how near they come to the
 * point.  -1 when the direction cannot be told (zero, or not a number).
 */
static int
direction_lists(const struct lightbuf_type *lb, const double d[3],
    lb_lists_t *out)
{
	double ad[3], u, v;
	int a, b, c, k, lev;

	for (k = 0; k < 3; k++)
		ad[k] = fabs(d[k]);
	a = ad[0] >= ad[1] && ad[0] >= ad[2] ? 0 : ad[1] >= ad[2] ? 1 : 2;
	if (!(ad[a] > 0 && ad[a] < HUGE_VAL) || isnan(ad[0] + ad[1] + ad[2]))
		return -1;
	out->list[LB_LEVELS] = lb->always;
	out->n[LB_LEVELS] = lb->nalways;
	b = (a + 1) % 3;
	c = (a + 2) % 3;
	u = d[b] / ad[a];
	v = d[c] / ad[a];
	for (lev = 0; lev < LB_LEVELS; lev++) {
		const struct lb_grid *g = &lb->grid[2 * a + (d[a] < 0)][lev];
		int cell;

		out->list[lev] = lb->entries;
		out->n[lev] = 0;
		if (g->first < 0 || u < g->lo[0] || u > g->hi[0] ||
		    v < g->lo[1] || v > g->hi[1])
			continue;
		cell = g->first + cell_of(v, g->lo[1], g->scale[1], g->n[1]) *
		    g->n[0] + cell_of(u, g->lo[0], g->scale[0], g->n[0]);
		out->list[lev] = lb->entries + lb->start[cell];
		out->n[lev] = lb->start[cell + 1] - lb->start[cell];
	}
	return 0;
}

/*
 * The bounded objects a shadow ray from p to the light may meet (see
 * direction_lists): those seen in p's direction from the light.  -1 when
 * p is at the light, or not a number: walk the hierarchy then.
 */
int
lightbuf_lists(const struct lightbuf_type *lb, const vec_t *p,
    lb_lists_t *out)
{
	double d[3];

	d[0] = p->x - lb->at.x;
	d[1] = p->y - lb->at.y;
	d[2] = p->z - lb->at.z;
	return direction_lists(lb, d, out);
}

/*
 * The bounded objects the ray from base along dir may meet, when base is
 * the buffer's point (see direction_lists): those seen in direction dir.
 * -1 when base is elsewhere, or dir cannot be told.
 */
int
lightbuf_ray_lists(const struct lightbuf_type *lb, const vec_t *base,
    const vec_t *dir, lb_lists_t *out)
{
	double d[3];

	if (base->x != lb->at.x || base->y != lb->at.y || base->z != lb->at.z)
		return -1;
	d[0] = dir->x;
	d[1] = dir->y;
	d[2] = dir->z;
	return direction_lists(lb, d, out);
}

/* The point a buffer is made for. */
const vec_t *
lightbuf_point(const struct lightbuf_type *lb)
{
	return &lb->at;
}

/* The memory a light buffer holds, in bytes; 0 for NULL. */
size_t
lightbuf_bytes(const struct lightbuf_type *lb)
{
	if (lb == NULL)
		return 0;
	return sizeof(*lb) + (lb->ncells + 1) * sizeof(int32_t) +
	    ((size_t)lb->start[lb->ncells] + (size_t)lb->nalways) *
	    sizeof(int32_t);
}
