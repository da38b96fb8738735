/*
 * accel/bvh.c - building the bounding-volume hierarchy over the bounded
 * objects (spheres, finite planes, texplanes, triangles, surfaces of
 * revolution) that accel/walk.c walks, and the light buffers of
 * accel/lightbuf.c within the memory budget the two share.  The unbounded
 * objects (planes, tiled planes) are kept on the side.
 *
 * Boxes are conservative: each kind's bounds function widens its box by
 * the rounding of its hits function for a base within "reach"; rays whose
 * base lies outside the region that reach covers go to the linear scan.
 * The boxes are stored as floats rounded outwards, 32 bytes a node.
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
#include "accel/bvh.h"

/* Bins of the surface area heuristic: at most 256, a byte holds a bin. */
#define BVH_BINS	16
/* A leaf holds at most this many objects, unless they cannot be split. */
#define BVH_LEAF	6
/* Bases this far outside the scene (at least) still use the hierarchy. */
#define BVH_REACH_MIN	1e3
/* Scenes of fewer bounded objects have no light buffers: walks are as quick. */
#define LB_MIN_OBJECTS	8
/* The hierarchy and the light buffers hold at most this, per object. */
#define LB_BUDGET	100
/*
 * Scenes of more bounded objects than this for each pixel of the picture
 * have no light buffers: a buffer's making costs time for every object,
 * and it saves time for every ray; past about 1.7 objects a pixel (the
 * generated spheres of tests/gen_spheres.py, 10 000 to a million at
 * 320x240, docs/bench.md) the making costs more than the rays save.
 */
#define LB_OBJECTS_PER_PIXEL	1.5

/*
 * An object's box as a build works on it: its bounds rounded outwards to
 * floats, as the nodes store them (a node's box, the join of its objects',
 * is then the same floats), 24 bytes an object at the peak of the load
 * where a box_t takes 56.
 */
struct fbox {
	float lo[3], hi[3];
};

/*
 * What a build works on: the items (object indices) with their boxes at
 * the same places, moved with them, so that each level of the build reads
 * them in turn, not scattered over a million objects.  A box's centre is
 * made from it where it is needed (centre_of): kept beside it, it would
 * cost 12 bytes an object more.  The bin each item fell in at the split
 * being made (split_sah) moves with it too, a byte, so that the partition
 * reads it rather than making the centre and its bin again.
 */
struct build {
	struct fbox *boxes;
	unsigned char *bin;
	int *items;
	bvh_node_t *nodes;
	int nnodes;
};

/* Store the box b as child c of the node n, in floats that hold it. */
void
bvh_node_box(bvh_node_t *n, int c, const box_t *b)
{
	n->lo[0][c] = box_float_out(b->lo.x, 0);
	n->lo[1][c] = box_float_out(b->lo.y, 0);
	n->lo[2][c] = box_float_out(b->lo.z, 0);
	n->hi[0][c] = box_float_out(b->hi.x, 1);
	n->hi[1][c] = box_float_out(b->hi.y, 1);
	n->hi[2][c] = box_float_out(b->hi.z, 1);
}

/* Round b outwards to floats, as the nodes store boxes. */
static void
round_box(box_t *b)
{
	bvh_node_t n;

	bvh_node_box(&n, 0, b);
	vec_set(&b->lo, n.lo[0][0], n.lo[1][0], n.lo[2][0]);
	vec_set(&b->hi, n.hi[0][0], n.hi[1][0], n.hi[2][0]);
}

/* The box b rounded outwards to floats, into *f. */
static void
fbox_of(const box_t *b, struct fbox *f)
{
	bvh_node_t n;
	int a;

	bvh_node_box(&n, 0, b);
	for (a = 0; a < 3; a++) {
		f->lo[a] = n.lo[a][0];
		f->hi[a] = n.hi[a][0];
	}
}

/* Join the float box f to the box b. */
static void
join_fbox(box_t *b, const struct fbox *f)
{
	box_t g;

	vec_set(&g.lo, f->lo[0], f->lo[1], f->lo[2]);
	vec_set(&g.hi, f->hi[0], f->hi[1], f->hi[2]);
	box_join(b, &g);
}

/* A median split of at most this many items works on the stack. */
#define MEDIAN_SMALL	32

/* An item of a median split: its centre's coordinate, its object, its place. */
struct median_item {
	double key;
	int obj, pos;
};

/*
 * The centre of item i's box, into *c, in plain double (SSE2, as accel/ is
 * built): not the reference arithmetic's ext_t, whose rounding to double
 * would cost stores at every level of the build.  The tree needs only
 * that every build make the same centres; the pictures do not depend on
 * it.
 */
static void
centre_of(const struct build *b, int i, vec_t *c)
{
	const struct fbox *box = &b->boxes[i];

	c->x = 0.5 * ((double)box->lo[0] + box->hi[0]);
	c->y = 0.5 * ((double)box->lo[1] + box->hi[1]);
	c->z = 0.5 * ((double)box->lo[2] + box->hi[2]);
}

/* The coordinate along axis of the centre of item i's box (centre_of's). */
static double
centre_at(const struct build *b, int i, int axis)
{
	const struct fbox *box = &b->boxes[i];

	return 0.5 * ((double)box->lo[axis] + box->hi[axis]);
}

/* Order median items by key, then by object (a total order: qsort is not stable). */
static int
median_cmp(const void *a, const void *b)
{
	const struct median_item *p = a, *q = b;

	if (p->key != q->key)
		return p->key < q->key ? -1 : 1;
	return p->obj - q->obj;
}

/*
 * Split items[first .. first+count) at the median along axis, their boxes
 * moving with them; 0 when out of memory.
 */
static int
split_median(struct build *b, int first, int count, int axis)
{
	struct median_item ks[MEDIAN_SMALL], *k = ks;
	struct fbox bs[MEDIAN_SMALL], *boxes = bs;
	int i, j, small = count <= MEDIAN_SMALL;

	if (!small) {
		k = malloc((size_t)count * sizeof(*k));
		boxes = malloc((size_t)count * sizeof(*boxes));
	}
	if (k == NULL || boxes == NULL) {
		free(k);
		free(boxes);
		return 0;
	}
	for (i = 0; i < count; i++) {
		k[i].obj = b->items[first + i];
		k[i].pos = first + i;
		k[i].key = centre_at(b, first + i, axis);
		boxes[i] = b->boxes[first + i];
	}
	if (small) {
		/* By insertion: median_cmp is a total order, as qsort's. */
		for (i = 1; i < count; i++) {
			struct median_item x = k[i];

			for (j = i; j > 0 && median_cmp(&k[j - 1], &x) > 0; j--)
				k[j] = k[j - 1];
			k[j] = x;
		}
	} else {
		qsort(k, (size_t)count, sizeof(*k), median_cmp);
	}
	for (i = 0; i < count; i++) {
		b->items[first + i] = k[i].obj;
		b->boxes[first + i] = boxes[k[i].pos - first];
	}
	if (!small) {
		free(k);
		free(boxes);
	}
	return count / 2;
}

/* Swap the items at places i and j, with their boxes and bins. */
static void
swap_items(struct build *b, int i, int j)
{
	int t = b->items[i];
	struct fbox bt = b->boxes[i];
	unsigned char bin = b->bin[i];

	b->items[i] = b->items[j];
	b->items[j] = t;
	b->boxes[i] = b->boxes[j];
	b->boxes[j] = bt;
	b->bin[i] = b->bin[j];
	b->bin[j] = bin;
}

/*
 * The bin of centre c along axis, for centres from lo on, scale bins a
 * unit (BVH_BINS over their spread: a multiplication, where a division
 * at every item of every level made the build wait).  Nothing is
 * converted out of range, and a NaN goes to bin 0 (the scanner's limits
 * keep the boxes finite: this is a guard, not a case).
 */
static int
bin_of(double c, double lo, double scale)
{
	double x = (c - lo) * scale;

	return x >= BVH_BINS ? BVH_BINS - 1 : x > 0 ? (int)x : 0;
}

/* The longest axis of the box cb. */
static int
longest_axis(const box_t *cb)
{
	int axis = 0;

	if (cb->hi.y - cb->lo.y > cb->hi.x - cb->lo.x)
		axis = 1;
	if (cb->hi.z - cb->lo.z > vec_axis(&cb->hi, axis) -
	    vec_axis(&cb->lo, axis))
		axis = 2;
	return axis;
}

/* The box of the centres of items[first .. first+count) and its longest axis. */
static int
centre_axis(struct build *b, int first, int count, box_t *cb)
{
	vec_t c;
	int i;

	box_empty(cb);
	for (i = 0; i < count; i++) {
		centre_of(b, first + i, &c);
		box_add(cb, &c);
	}
	return longest_axis(cb);
}

/*
 * The boxes that a split by bins hands down to its two children: the
 * boxes of their objects and of their centres, joins of the bins' (a box
 * is a min and a max of the same numbers in any order), so that a child
 * need not read its objects again for them.
 */
struct halves {
	box_t all[2], cb[2];
};

/*
 * Choose where to split items[first .. first+count) by the binned surface
 * area heuristic along axis, the longest of their centres' box cb, and
 * partition them there.  Returns how many go to the first child: 0 for a
 * leaf, -1 to split at the median instead; for a split, *h gets the boxes
 * of the two sides.
 */
static int
split_sah(struct build *b, int first, int count, const box_t *all,
    const box_t *cb, int axis, struct halves *h)
{
	box_t bins[BVH_BINS], cbins[BVH_BINS], acc;
	int n[BVH_BINS], right_n[BVH_BINS], i, j, best = -1, left;
	double ext, lo, scale, cost, bestcost, right_area[BVH_BINS];

	lo = vec_axis(&cb->lo, axis);
	ext = vec_axis(&cb->hi, axis) - lo;
	if (!(ext > 0))
		return 0;	/* every centre in one place: a leaf */
	scale = BVH_BINS / ext;
	for (i = 0; i < BVH_BINS; i++) {
		n[i] = 0;
		box_empty(&bins[i]);
		box_empty(&cbins[i]);
	}
	for (i = 0; i < count; i++) {
		int it = first + i;
		vec_t c;

		centre_of(b, it, &c);
		j = bin_of(vec_axis(&c, axis), lo, scale);
		b->bin[it] = (unsigned char)j;
		n[j]++;
		join_fbox(&bins[j], &b->boxes[it]);
		box_add(&cbins[j], &c);
	}
	box_empty(&acc);
	for (i = BVH_BINS - 1, j = 0; i > 0; i--) {
		box_join(&acc, &bins[i]);
		j += n[i];
		right_area[i] = box_area(&acc);
		right_n[i] = j;
	}
	box_empty(&acc);
	bestcost = count * box_area(all);
	for (i = 0, j = 0; i < BVH_BINS - 1; i++) {
		box_join(&acc, &bins[i]);
		j += n[i];
		if (j == 0 || right_n[i + 1] == 0)
			continue;
		cost = 0.5 * box_area(all) + j * box_area(&acc) +
		    right_n[i + 1] * right_area[i + 1];
		if (cost < bestcost) {
			bestcost = cost;
			best = i;
		}
	}
	if (best < 0)
		return -1;
	for (i = first, j = first + count - 1; i <= j;) {
		if (b->bin[i] <= best)
			i++;
		else
			swap_items(b, i, j--);
	}
	left = i - first;
	for (j = 0; j < 2; j++) {
		box_empty(&h->all[j]);
		box_empty(&h->cb[j]);
	}
	for (i = 0; i < BVH_BINS; i++) {
		box_join(&h->all[i > best], &bins[i]);
		box_join(&h->cb[i > best], &cbins[i]);
	}
	return left > 0 && left < count ? left : -1;
}

/*
 * Split the subtree of items[first .. first+count) at depth, as
 * build_node says: its box in *all, and in *child and *n the reference of
 * a leaf.  Returns how many items go to the first child (0: it is a leaf;
 * -1 when out of memory); for a split, *pass is h, which gets the boxes of
 * the two sides, or NULL when the children must find theirs.
 */
static int
split_node(struct build *b, int first, int count, int depth,
    const struct halves *given, box_t *all, int32_t *child, int32_t *n,
    struct halves *h, const struct halves **pass)
{
	int left, axis, i;
	box_t cb;

	if (given) {
		*all = given->all[0];
	} else {
		box_empty(all);
		for (i = 0; i < count; i++)
			join_fbox(all, &b->boxes[first + i]);
	}
	*child = first;
	*n = count;
	/*
	 * A few objects make a leaf: the heuristic, whose cost of a node is
	 * low, would split them down to one object a leaf, a node for every
	 * object, and the light buffers would lack the room (LB_BUDGET).
	 */
	if (count <= BVH_LEAF)
		return 0;
	if (given) {
		cb = given->cb[0];
		axis = longest_axis(&cb);
	} else {
		axis = centre_axis(b, first, count, &cb);
	}
	left = split_sah(b, first, count, all, &cb, axis, h);
	if (left > 0 && depth >= BVH_DEEP)
		left = -1;
	*pass = h;
	if (left < 0) {
		*pass = NULL;
		left = split_median(b, first, count, axis);
		if (left == 0)
			return -1;
	}
	return left;
}

/*
 * Build the subtree of items[first .. first+count) at depth: its box in
 * *all, and in *child and *n the reference a parent keeps (see bvh_node).
 * given, when not NULL, holds the boxes of its objects and of their
 * centres (given->all[0], given->cb[0]), as its parent's split found them.
 * The nodes are numbered depth first, the first child's subtree before the
 * second's.  -1 when out of memory.
 */
static int
build_node(struct build *b, int first, int count, int depth,
    const struct halves *given, box_t *all, int32_t *child, int32_t *n)
{
	int me, left, c;
	box_t sub;
	struct halves h, one;

	left = split_node(b, first, count, depth, given, all, child, n, &h,
	    &given);
	if (left <= 0)
		return left;	/* a leaf, or out of memory */
	me = b->nnodes++;
	*child = me;
	*n = 0;
	for (c = 0; c < 2; c++) {
		if (given) {
			one.all[0] = h.all[c];
			one.cb[0] = h.cb[c];
		}
		if (build_node(b, c ? first + left : first, c ? count - left :
		    left, depth + 1, given ? &one : NULL, &sub,
		    &b->nodes[me].child[c], &b->nodes[me].count[c]) < 0)
			return -1;
		bvh_node_box(&b->nodes[me], c, &sub);
	}
	return 0;
}

/* Below this many items the root's two subtrees are built on one thread. */
#define BVH_PARALLEL	65536

/*
 * The root's two subtrees, built by the threads of a crew (a crew job):
 * the first into the build's own nodes, the second into nodes of its
 * own, which build_root then puts after the first's.
 */
struct root_job {
	struct build *b;	/* the root's: the first subtree's nodes */
	struct build second;	/* the second subtree's, numbered from 0 */
	int first[2], count[2];
	const struct halves *given;	/* the root's split's boxes, or NULL */
	struct halves one[2];
	box_t sub[2];
	int32_t child[2], n[2];
	int rc[2];
	pthread_mutex_t lock;	/* guards next */
	int next;		/* the subtree to build next */
};

/* Build the subtrees of the root that are left, one at a time. */
static void
root_job(void *arg, int k)
{
	struct root_job *j = arg;
	int c;

	(void)k;
	for (;;) {
		pthread_mutex_lock(&j->lock);
		c = j->next++;
		pthread_mutex_unlock(&j->lock);
		if (c >= 2)
			return;
		j->rc[c] = build_node(c ? &j->second : j->b, j->first[c],
		    j->count[c], 1, j->given ? &j->one[c] : NULL, &j->sub[c],
		    &j->child[c], &j->n[c]);
	}
}

/*
 * Build the whole tree of b's count items, as build_node(b, 0, count, 0,
 * NULL, ...) does, with the root's two subtrees built by the threads of
 * crew at once, and the same nodes in the same places: the first
 * subtree's right after the root, the second's after them, its
 * references to its own nodes moved by as many.  -1 when out of memory.
 */
static int
build_root(struct build *b, int count, crew_t *crew, box_t *all,
    int32_t *child, int32_t *n)
{
	struct root_job j;
	struct halves h;
	int left, me, c, i, rc = 0;

	if (crew == NULL || count < BVH_PARALLEL)
		return build_node(b, 0, count, 0, NULL, all, child, n);
	memset(&j, 0, sizeof(j));
	left = split_node(b, 0, count, 0, NULL, all, child, n, &h, &j.given);
	if (left <= 0)
		return left;
	me = b->nnodes++;
	*child = me;
	*n = 0;
	j.b = b;
	j.second = *b;
	j.second.nnodes = 0;
	j.second.nodes = malloc((size_t)(count - left) * sizeof(bvh_node_t) +
	    1);
	if (j.second.nodes == NULL || pthread_mutex_init(&j.lock, NULL) != 0) {
		free(j.second.nodes);
		return -1;
	}
	for (c = 0; c < 2; c++) {
		j.first[c] = c ? left : 0;
		j.count[c] = c ? count - left : left;
		j.one[c].all[0] = h.all[c];
		j.one[c].cb[0] = h.cb[c];
	}
	crew_run(crew, root_job, &j);
	pthread_mutex_destroy(&j.lock);
	if (j.rc[0] < 0 || j.rc[1] < 0)
		rc = -1;
	for (i = 0; rc == 0 && i < j.second.nnodes; i++) {
		bvh_node_t *nd = &b->nodes[b->nnodes + i];

		*nd = j.second.nodes[i];
		for (c = 0; c < 2; c++)
			if (nd->count[c] == 0)
				nd->child[c] += b->nnodes;
	}
	if (rc == 0 && j.n[1] == 0)
		j.child[1] += b->nnodes;
	b->nnodes += j.second.nnodes;
	free(j.second.nodes);
	for (c = 0; rc == 0 && c < 2; c++) {
		b->nodes[me].child[c] = j.child[c];
		b->nodes[me].count[c] = j.n[c];
		bvh_node_box(&b->nodes[me], c, &j.sub[c]);
	}
	return rc;
}

/*
 * The region whose bases the hierarchy serves: the scene's bounded objects,
 * the viewpoint and the lights, widened by BVH_REACH_MIN or ten times its
 * size.  Returns the reach: how far a base in it can be from an object.
 */
static double
bvh_region(model_t *m, box_t *region)
{
	box_t b;
	link_t *l;
	double size;
	int i;

	box_empty(region);
	box_add(region, &m->cam->view_point);
	for (l = m->lights->head; l; l = l->next)
		box_add(region, &((light_t *)l->item)->location);
	for (i = 0; i < m->nobj; i++) {
		if (m->objv[i].kind->bounds == NULL)
			continue;
		m->objv[i].kind->bounds(&m->objv[i], 0, &b);
		box_join(region, &b);
	}
	vec_diff(&region->lo, &region->hi, &b.lo);
	size = vec_len(&b.lo);
	box_grow(region, fmax(BVH_REACH_MIN, 10 * size));
	vec_diff(&region->lo, &region->hi, &b.lo);
	return vec_len(&b.lo);
}

/*
 * The ball of an object whose bounds are box, as floats: the centre of
 * the box rounded, the radius rounded up and widened by the centre's
 * rounding; a radius of -1 when the object has no ball.
 */
static void
ball_of(const box_t *box, float ball[4])
{
	vec_t c;
	double mag;

	c.x = 0.5 * (box->lo.x + box->hi.x);
	c.y = 0.5 * (box->lo.y + box->hi.y);
	c.z = 0.5 * (box->lo.z + box->hi.z);
	mag = fmax(fabs(c.x), fmax(fabs(c.y), fabs(c.z)));
	ball[0] = (float)c.x;
	ball[1] = (float)c.y;
	ball[2] = (float)c.z;
	ball[3] = box->ball > 0 ? box_float_out(box->ball + 2 * mag *
	    FLT_EPSILON, 1) : -1;
}

/*
 * The ball of a bounded object as its item keeps it: ball_of its bounds
 * for the hierarchy's reach.
 */
static void
bvh_ball(const struct bvh_type *bvh, const object_t *obj, float ball[4])
{
	box_t box;

	obj->kind->bounds((object_t *)obj, bvh->reach, &box);	/* reads it */
	ball_of(&box, ball);
}

/*
 * Give each of the nobj objects its item (bvh->slot), by which the light
 * buffers' lists and the live objects find their balls; -1 when out of
 * memory.  Made after the build's boxes are given back, the slots do not
 * add to the load's peak.
 */
static int
make_slots(struct bvh_type *bvh, int nobj)
{
	int i;

	bvh->slot = malloc((size_t)nobj * sizeof(int) + 1);
	if (bvh->slot == NULL)
		return -1;
	for (i = 0; i < nobj; i++)
		bvh->slot[i] = -1;
	for (i = 0; i < bvh->nitems; i++)
		bvh->slot[bvh->items[i]] = i;
	return 0;
}

/*
 * Build the tree of m->bvh's items, whose boxes and balls it makes from
 * their bounds in one pass over the objects in file order: the balls by
 * object, then put in the items' order once the tree has made it and the
 * boxes are given back (made in that order, the objects' bounds would be
 * read scattered, a cache miss each).  -1 when out of memory.
 */
static int
build_items(model_t *m, crew_t *crew, struct bvh_type *bvh)
{
	struct build b;
	float (*by_object)[4];
	box_t box;
	int k, rc;

	memset(&b, 0, sizeof(b));
	b.boxes = malloc((size_t)bvh->nitems * sizeof(*b.boxes) + 1);
	b.bin = malloc((size_t)bvh->nitems + 1);
	by_object = malloc((size_t)m->nobj * sizeof(*by_object) + 1);
	if (b.boxes == NULL || b.bin == NULL || by_object == NULL) {
		free(b.boxes);
		free(b.bin);
		free(by_object);
		return -1;
	}
	for (k = 0; k < bvh->nitems; k++) {
		object_t *obj = &m->objv[bvh->items[k]];

		obj->kind->bounds(obj, bvh->reach, &box);
		fbox_of(&box, &b.boxes[k]);
		ball_of(&box, by_object[bvh->items[k]]);
	}
	b.items = bvh->items;
	b.nodes = bvh->nodes;
	rc = 0;
	if (bvh->nitems > 0)
		rc = build_root(&b, bvh->nitems, crew, &bvh->root_box,
		    &bvh->root, &bvh->root_count);
	bvh->nnodes = b.nnodes;
	free(b.boxes);
	free(b.bin);
	round_box(&bvh->root_box);	/* so that it holds its children's */
	bvh->balls = malloc((size_t)bvh->nitems * sizeof(*bvh->balls) + 1);
	if (rc == 0 && bvh->balls != NULL)
		for (k = 0; k < bvh->nitems; k++)
			memcpy(bvh->balls[k], by_object[bvh->items[k]],
			    sizeof(*bvh->balls));
	free(by_object);
	if (rc < 0 || bvh->balls == NULL)
		return -1;
	return make_slots(bvh, m->nobj);
}

/*
 * Build m->bvh over m->objv, with the threads of crew (NULL: this one
 * alone); -1 when out of memory.
 */
int
bvh_build(model_t *m, crew_t *crew)
{
	struct bvh_type *bvh = calloc(1, sizeof(*bvh));
	int i;

	if (bvh == NULL)
		return -1;
	m->bvh = bvh;
	bvh->items = malloc((size_t)m->nobj * sizeof(int) + 1);
	bvh->side = malloc((size_t)m->nobj * sizeof(int) + 1);
	bvh->nodes = malloc((size_t)m->nobj * sizeof(bvh_node_t) + 1);
	if (!bvh->items || !bvh->side || !bvh->nodes)
		return -1;
	bvh->reach = bvh_region(m, &bvh->region);
	for (i = 0; i < m->nobj; i++) {
		if (m->objv[i].kind->bounds == NULL)
			bvh->side[bvh->nside++] = i;
		else
			bvh->items[bvh->nitems++] = i;
	}
	return build_items(m, crew, bvh);
}

/* Free a hierarchy; NULL is fine. */
void
bvh_free(struct bvh_type *bvh)
{
	if (bvh == NULL)
		return;
	free(bvh->nodes);
	free(bvh->items);
	free(bvh->balls);
	free(bvh->slot);
	free(bvh->side);
	free(bvh);
}

/* The memory the hierarchy holds, in bytes. */
size_t
bvh_bytes(const struct bvh_type *bvh)
{
	return sizeof(*bvh) + (size_t)bvh->nnodes * sizeof(bvh_node_t) +
	    /* the items, the side and the slots */
	    2 * (size_t)(bvh->nitems + bvh->nside) * sizeof(int) +
	    (size_t)bvh->nitems * sizeof(*bvh->balls);
}

/*
 * The box of the bounded objects, whose culls the knife edges check rays
 * against (explain/knife.c); NULL when there are none.
 */
const box_t *
bvh_bounds(const struct bvh_type *bvh)
{
	return bvh->nitems > 0 ? &bvh->root_box : NULL;
}

/* The reach the boxes were made for (for the unit tests). */
double
bvh_reach(const struct bvh_type *bvh)
{
	return bvh->reach;
}

/* Is base inside the region the hierarchy serves? */
int
bvh_covers(const struct bvh_type *bvh, const vec_t *base)
{
	const box_t *r = &bvh->region;

	return base->x >= r->lo.x && base->x <= r->hi.x &&
	    base->y >= r->lo.y && base->y <= r->hi.y &&
	    base->z >= r->lo.z && base->z <= r->hi.z;
}

/*
 * Are the hierarchies a and b the same, node for node and item for item?
 * (For the unit tests: the threads' build against one thread's.)
 */
int
bvh_same(const struct bvh_type *a, const struct bvh_type *b)
{
	return a->nnodes == b->nnodes && a->nitems == b->nitems &&
	    a->nside == b->nside && a->root == b->root &&
	    a->root_count == b->root_count &&
	    memcmp(&a->root_box, &b->root_box, sizeof(box_t)) == 0 &&
	    memcmp(a->nodes, b->nodes, (size_t)a->nnodes *
	    sizeof(bvh_node_t)) == 0 &&
	    memcmp(a->items, b->items, (size_t)a->nitems * sizeof(int)) == 0 &&
	    memcmp(a->balls, b->balls, (size_t)a->nitems *
	    sizeof(*a->balls)) == 0;
}

/* Does the box a hold the box b? */
static int
box_holds(const box_t *a, const box_t *b)
{
	return a->lo.x <= b->lo.x && a->lo.y <= b->lo.y && a->lo.z <= b->lo.z &&
	    a->hi.x >= b->hi.x && a->hi.y >= b->hi.y && a->hi.z >= b->hi.z;
}

/*
 * Check the subtree behind the reference (child, count), which the box
 * held must hold: every box below inside the one above, and each item
 * counted in seen[].  -1 when something is wrong.
 */
static int
check_subtree(const model_t *m, const box_t *held, int32_t child,
    int32_t count, int depth, int *seen)
{
	const struct bvh_type *bvh = m->bvh;
	box_t b;
	int k;

	if (depth > BVH_DEPTH)
		return -1;
	if (count == 0) {
		const bvh_node_t *n;

		if (child < 0 || child >= bvh->nnodes)
			return -1;
		n = &bvh->nodes[child];
		for (k = 0; k < 2; k++) {
			vec_set(&b.lo, n->lo[0][k], n->lo[1][k], n->lo[2][k]);
			vec_set(&b.hi, n->hi[0][k], n->hi[1][k], n->hi[2][k]);
			if (!box_holds(held, &b) || check_subtree(m, &b,
			    n->child[k], n->count[k], depth + 1, seen) < 0)
				return -1;
		}
		return 0;
	}
	for (k = child; k < child + count; k++) {
		object_t *obj;

		if (k < 0 || k >= bvh->nitems)
			return -1;
		obj = &m->objv[bvh->items[k]];
		if (obj->kind->bounds == NULL)
			return -1;
		seen[bvh->items[k]]++;
		obj->kind->bounds(obj, bvh->reach, &b);
		if (!box_holds(held, &b))
			return -1;
	}
	return 0;
}

/* A ball as the hierarchy keeps it: its centre, and its radius (or -1). */
typedef float ball_t[4];

static ball_t *object_balls(const model_t *m);

/* The depth of the subtree behind the reference (child, count): 0 a leaf. */
static int
subtree_depth(const struct bvh_type *bvh, int32_t child, int32_t count)
{
	const bvh_node_t *n;
	int a, b;

	if (count > 0)
		return 0;
	n = &bvh->nodes[child];
	a = subtree_depth(bvh, n->child[0], n->count[0]);
	b = subtree_depth(bvh, n->child[1], n->count[1]);
	return 1 + (a > b ? a : b);
}

/* The depth of m's hierarchy, its deepest leaf's.  (For the unit tests.) */
int
bvh_depth(const model_t *m)
{
	const struct bvh_type *bvh = m->bvh;

	return bvh->nitems == 0 ? 0 : subtree_depth(bvh, bvh->root,
	    bvh->root_count);
}

/*
 * The boxes of the root's two children into kids; 0 when the root is a
 * leaf.  (For the unit tests.)
 */
int
bvh_root_split(const model_t *m, box_t kids[2])
{
	const struct bvh_type *bvh = m->bvh;
	const bvh_node_t *n;
	int k;

	if (bvh->nitems == 0 || bvh->root_count > 0)
		return 0;
	n = &bvh->nodes[bvh->root];
	for (k = 0; k < 2; k++) {
		vec_set(&kids[k].lo, n->lo[0][k], n->lo[1][k], n->lo[2][k]);
		vec_set(&kids[k].hi, n->hi[0][k], n->hi[1][k], n->hi[2][k]);
		kids[k].ball = 0;
	}
	return 1;
}

/*
 * Do the balls the light buffers make from the hierarchy's hold those
 * they would make from the objects' bounds (lightbuf_maker_check)?  0 when
 * they do; -1 too when out of memory.
 */
static int
check_buffer_balls(const model_t *m)
{
	ball_t *balls = object_balls(m);
	struct lightbuf_maker *mk = NULL;
	int rc;

	if (balls)
		mk = lightbuf_maker_new(m->objv, m->nobj,
		    (const float (*)[4])balls, m->bvh->reach);
	rc = mk ? lightbuf_maker_check(mk) : -1;
	lightbuf_maker_free(mk);
	free(balls);
	return rc;
}

/*
 * Check the hierarchy of m: every bounded object in exactly one leaf, each
 * leaf's box holding its objects' boxes, each item's ball its object's
 * (bvh_ball) and the ball the light buffers make from it holding theirs
 * (lightbuf_maker_check), every unbounded object on the side, and the
 * depth within the traversal's stack.  0 when all is well.  (For the unit
 * tests.)
 */
int
bvh_check(const model_t *m)
{
	const struct bvh_type *bvh = m->bvh;
	int *seen = calloc((size_t)m->nobj + 1, sizeof(int)), i;
	int rc = check_buffer_balls(m);
	float ball[4];

	if (seen == NULL)
		return -1;
	for (i = 0; i < bvh->nitems; i++) {
		bvh_ball(bvh, &m->objv[bvh->items[i]], ball);
		if (memcmp(ball, bvh->balls[i], sizeof(ball)) != 0)
			rc = -1;
	}
	if (bvh->nitems > 0 && check_subtree(m, &bvh->root_box, bvh->root,
	    bvh->root_count, 0, seen) < 0)
		rc = -1;
	for (i = 0; i < bvh->nside; i++)
		seen[bvh->side[i]] += 100;
	for (i = 0; i < m->nobj; i++)
		if (seen[i] != (m->objv[i].kind->bounds ? 1 : 100))
			rc = -1;
	free(seen);
	return rc;
}

/*
 * The objects' balls in the hierarchy of m (m->bvh made), in the objects'
 * order (radius -1: none), for the makers of light buffers; free it after
 * them.  NULL when out of memory.
 */
static ball_t *
object_balls(const model_t *m)
{
	ball_t *balls = malloc(((size_t)m->nobj + 1) * sizeof(*balls));
	int i, k;

	if (balls == NULL)
		return NULL;
	for (i = 0; i < m->nobj; i++)
		balls[i][3] = -1;
	for (k = 0; k < m->bvh->nitems; k++)
		memcpy(balls[m->bvh->items[k]], m->bvh->balls[k], sizeof(*balls));
	return balls;
}

/*
 * The light buffer of the point at over the objects of m (m->bvh made),
 * if it holds at most left bytes; else NULL (also when out of memory);
 * made with the threads of crew (NULL: this one alone).
 */
struct lightbuf_type *
bvh_light_buffer(const model_t *m, const vec_t *at, size_t left,
    crew_t *crew)
{
	float (*balls)[4] = object_balls(m);
	struct lightbuf_maker *mk = NULL;
	struct lightbuf_type *lb = NULL;

	if (balls)
		mk = lightbuf_maker_new(m->objv, m->nobj,
		    (const float (*)[4])balls, m->bvh->reach);
	if (mk)
		lb = lightbuf_make(mk, at, left, crew);
	lightbuf_maker_free(mk);
	free(balls);
	return lb;
}

/* The buffer of the point at, if it fits in what is left, *left bytes. */
static struct lightbuf_type *
buffer_within(struct lightbuf_maker *mk, const vec_t *at, size_t *left,
    crew_t *crew)
{
	struct lightbuf_type *lb = lightbuf_make(mk, at, *left, crew);

	if (lb)
		*left -= lightbuf_bytes(lb);
	return lb;
}

/*
 * Give the viewpoint its buffer (m->viewbuf), for the camera's rays, and
 * then m's lights theirs (light_t.buf), where shadow rays may use them
 * (nothing in the scene is transparent), while the hierarchy and the
 * buffers hold at most LB_BUDGET bytes per object; only when there are
 * enough bounded objects, and not too many for the pixels (the rays they
 * would serve).  A ray without a buffer walks the hierarchy, so
 * a buffer that cannot be made is simply not made.  The buffers are made
 * in turn, each for the room the ones before it leave (one that does not
 * fit is given up as soon as its size is known), each with the threads of
 * crew (NULL: this one alone).
 */
void
bvh_buffers(model_t *m, crew_t *crew)
{
	size_t budget = (size_t)LB_BUDGET * (size_t)m->nobj, left;
	struct lightbuf_maker *mk = NULL;
	float (*balls)[4];
	double pixels;
	link_t *l;
	int i, n = 0;

	for (i = 0; i < m->nobj; i++)
		n += m->objv[i].kind->bounds != NULL;
	pixels = (double)m->cam->pixel_dim[0] * m->cam->pixel_dim[1];
	if (m->bvh == NULL || n < LB_MIN_OBJECTS ||
	    n > LB_OBJECTS_PER_PIXEL * pixels || bvh_bytes(m->bvh) >= budget)
		return;
	left = budget - bvh_bytes(m->bvh);
	balls = object_balls(m);
	if (balls)
		mk = lightbuf_maker_new(m->objv, m->nobj,
		    (const float (*)[4])balls, m->bvh->reach);
	if (mk == NULL) {
		free(balls);
		return;
	}
	m->viewbuf = buffer_within(mk, &m->cam->view_point, &left, crew);
	for (l = m->lights->head; l && !m->has_transparent; l = l->next) {
		light_t *lt = l->item;

		lt->buf = buffer_within(mk, &lt->location, &left, crew);
	}
	lightbuf_maker_free(mk);
	free(balls);
}
