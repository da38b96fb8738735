/*
 * accel/lightbuf.h - the light buffers' own types, shared by
 * accel/lightbuf.c, which looks a direction up in a buffer, and
 * accel/lbmake.c, which makes the buffers.  Nothing outside accel/ sees
 * them.
 */
#ifndef ACCEL_LIGHTBUF_H
#define ACCEL_LIGHTBUF_H

#include <stdint.h>
#include <stddef.h>

#include "ray.h"

/* Face coordinates are widened by this: the lookup rounds by a few eps. */
#define LB_MARGIN	1e-7
/* The cells of a face's grid, per object on it (more cost memory, not time). */
#define LB_CELLS	0.5
/* The most cells a side of a face's grid has. */
#define LB_SIDE		2048
/*
 * An object over more cells than this goes on a coarser grid of the face,
 * LB_COARSE times coarser along each side; over more of those too, it is
 * tested by every ray.
 */
#define LB_WIDE		64
#define LB_COARSE	8
/* A point whose lists would hold more entries per object has no buffer. */
#define LB_ENTRIES	32

/* A grid of cells over [lo, hi] in u and v, on a face of the cube. */
struct lb_grid {
	double lo[2], hi[2], scale[2];
	int n[2];
	int first;		/* its first cell; -1 when no object is on it */
};

struct lightbuf_type {
	vec_t at;		/* the point: a light's location, or the viewpoint */
	struct lb_grid grid[6][LB_LEVELS];	/* per face, fine and coarse */
	int32_t *start;		/* per cell, where its list begins; one more */
	int32_t *entries;	/* the cells' lists of objects, cell after cell */
	int32_t *always;	/* the objects of every direction */
	int nalways;
	size_t ncells;
};

/* The cell of coordinate u on a grid side from lo, of scale cells a unit, n. */
static inline int
cell_of(double u, double lo, double scale, int n)
{
	double x = (u - lo) * scale;

	if (!(x >= 0))
		return 0;
	if (x >= n)
		return n - 1;
	return (int)x;
}

#endif /* ACCEL_LIGHTBUF_H */
