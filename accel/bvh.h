/*
 * accel/bvh.h - the hierarchy's own types, shared by accel/bvh.c, which
 * builds it, and accel/walk.c, which finds the objects a ray meets with it.
 * Nothing outside accel/ sees them: the rest knows struct bvh_type by name.
 */
#ifndef ACCEL_BVH_H
#define ACCEL_BVH_H

#include <stdint.h>

#include "ray.h"

/* Below this depth every split is at the median, which bounds the depth. */
#define BVH_DEEP	40
/*
 * The traversal stack.  A walk's step goes down two levels and leaves at
 * most three children waiting, so the stack holds a tree BVH_DEPTH deep;
 * BVH_DEEP and a median split of the largest scene's objects is less.
 */
#define BVH_STACK	128
#define BVH_DEPTH	(2 * (BVH_STACK / 3))

/*
 * An inner node: the boxes of its two children, as floats rounded
 * outwards (axis by axis, child 0 then 1, so that both are tested at
 * once), and for each child either an inner node (count 0: child is its
 * index) or a leaf (items[child .. child + count)).  64 bytes.
 */
typedef struct bvh_node {
	float lo[3][2], hi[3][2];
	int32_t child[2];
	int32_t count[2];
} bvh_node_t;

struct bvh_type {
	bvh_node_t *nodes;	/* the inner nodes, the root first */
	int nnodes;
	int root, root_count;	/* the root, as a child reference (see bvh_node) */
	box_t root_box;
	int *items;		/* object indices, leaf by leaf */
	float (*balls)[4];	/* per item: a ball that holds its hits, or r < 0 */
	int *slot;		/* per object: its item, or -1 (on the side) */
	int nitems;
	int *side;		/* the unbounded objects, in file order */
	int nside;
	box_t region;		/* bases inside it are traced by the hierarchy */
	double reach;		/* the reach the boxes were made for */
};

/* Store the box b as child c of the node n, in floats that hold it. */
void bvh_node_box(bvh_node_t *n, int c, const box_t *b);

#endif /* ACCEL_BVH_H */
