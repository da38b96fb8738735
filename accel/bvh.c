/*
 * accel/bvh.c - the acceleration of find_closest_object: a bounding-volume
 * hierarchy over the bounded objects (spheres, finite planes, texplanes,
 * triangles, surfaces of revolution), with the unbounded ones (planes,
 * tiled planes) tested on the side.  It finds what the course's linear
 * scan finds, and leaves every object that is read later in the state the
 * linear scan leaves it in (RULES.md, "Arithmetic the images depend on"):
 *
 * - The nearest object (smallest t > 0, ties to the earlier in the file)
 *   is found by testing every object whose box the ray meets; every object
 *   lies in exactly one leaf, so none is tested twice in a scan, and the
 *   nearest one's hit point is the one this scan made.
 * - The only other objects whose state is read later are the objects of
 *   the rays being traced (m->live): a secondary ray's base is such an
 *   object's hitloc, and it reads its point and normal again after the
 *   shadow rays and the first child ray.  Each scan tests them all, as
 *   the linear scan would.  The base of a scan is the hit point of the
 *   object it skips, so no test moves it.
 * - The work budget is charged per object of the scene, as the linear scan
 *   charges it, so the same rays are cut.
 *
 * Boxes are conservative: each kind's bounds function widens its box by
 * the rounding of its hits function for a base within "reach"; rays whose
 * base lies outside the region that reach covers go to the linear scan.
 * The boxes are stored as floats rounded outwards, 32 bytes a node.
 */
#include <assert.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/* Bins of the surface area heuristic. */
#define BVH_BINS	16
/* A leaf holds at most this many objects, unless they cannot be split. */
#define BVH_LEAF	4
/* Below this depth every split is at the median, which bounds the depth. */
#define BVH_DEEP	40
/* The traversal stack: BVH_DEEP + log2 of the largest scene, and more. */
#define BVH_STACK	128
/* Bases this far outside the scene (at least) still use the hierarchy. */
#define BVH_REACH_MIN	1e3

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

/* What a build works on: the objects' boxes and centres. */
struct build {
	box_t *boxes;
	vec_t *centre;
	int *items;
	bvh_node_t *nodes;
	int nnodes;
};

/*
 * A ray prepared for box and ball tests: base, inverse and direction,
 * |dir|^2, |dir| or a little more, and the rounding of a hit point from t
 * (ball_outside).
 */
struct bray {
	double o[3], inv[3], d[3], dd, len, omargin;
};

/* Make b empty: adding a point makes it that point. */
void
box_empty(box_t *b)
{
	vec_set(&b->lo, HUGE_VAL, HUGE_VAL, HUGE_VAL);
	vec_set(&b->hi, -HUGE_VAL, -HUGE_VAL, -HUGE_VAL);
	b->ball = 0;
}

/* The smaller of a and b. */
static double
min2(double a, double b)
{
	return b < a ? b : a;
}

/* The larger of a and b. */
static double
max2(double a, double b)
{
	return b > a ? b : a;
}

/* Grow b to hold the point p. */
void
box_add(box_t *b, const vec_t *p)
{
	b->lo.x = min2(b->lo.x, p->x);
	b->lo.y = min2(b->lo.y, p->y);
	b->lo.z = min2(b->lo.z, p->z);
	b->hi.x = max2(b->hi.x, p->x);
	b->hi.y = max2(b->hi.y, p->y);
	b->hi.z = max2(b->hi.z, p->z);
}

/* Widen b by "by" on every side. */
void
box_grow(box_t *b, double by)
{
	vec_t d;

	vec_set(&d, by, by, by);
	vec_diff(&d, &b->lo, &b->lo);
	vec_sum(&b->hi, &d, &b->hi);
}

/* Grow a to hold the box b. */
static void
box_join(box_t *a, const box_t *b)
{
	box_add(a, &b->lo);
	box_add(a, &b->hi);
}

/* The largest magnitude of a coordinate of b. */
static double
box_magnitude(const box_t *b)
{
	double m = 0;

	m = fmax(m, fmax(fabs(b->lo.x), fabs(b->hi.x)));
	m = fmax(m, fmax(fabs(b->lo.y), fabs(b->hi.y)));
	return fmax(m, fmax(fabs(b->lo.z), fabs(b->hi.z)));
}

/*
 * How much the rounding of a hits function can move a hit point of a ray
 * whose base lies within reach of the box b: some ulps of the largest
 * coordinate involved, with room to spare.
 */
double
bvh_slack(double reach, const box_t *b)
{
	return 64 * DBL_EPSILON * (reach + box_magnitude(b)) + 1e-300;
}

/* Half the surface area of b (the heuristic's measure). */
static double
box_area(const box_t *b)
{
	double dx = b->hi.x - b->lo.x, dy = b->hi.y - b->lo.y;
	double dz = b->hi.z - b->lo.z;

	if (!(dx >= 0 && dy >= 0 && dz >= 0))
		return 0;
	return dx * dy + dy * dz + dz * dx;
}

/* The float just below (or, up != 0, above) the double v. */
static float
round_out(double v, int up)
{
	float f = (float)v;

	if (!up && (double)f > v)
		f = nextafterf(f, -HUGE_VALF);
	if (up && (double)f < v)
		f = nextafterf(f, HUGE_VALF);
	return f;
}

/* Store the box b as child c of the node n, in floats that hold it. */
static void
node_set_box(bvh_node_t *n, int c, const box_t *b)
{
	n->lo[0][c] = round_out(b->lo.x, 0);
	n->lo[1][c] = round_out(b->lo.y, 0);
	n->lo[2][c] = round_out(b->lo.z, 0);
	n->hi[0][c] = round_out(b->hi.x, 1);
	n->hi[1][c] = round_out(b->hi.y, 1);
	n->hi[2][c] = round_out(b->hi.z, 1);
}

/* Round b outwards to floats, as the nodes store boxes. */
static void
round_box(box_t *b)
{
	bvh_node_t n;

	node_set_box(&n, 0, b);
	vec_set(&b->lo, n.lo[0][0], n.lo[1][0], n.lo[2][0]);
	vec_set(&b->hi, n.hi[0][0], n.hi[1][0], n.hi[2][0]);
}

/* Split items[first .. first+count) at the median along axis; 0 when out of memory. */
static int
split_median(struct build *b, int first, int count, int axis)
{
	keyed_t *k = malloc((size_t)count * sizeof(*k));
	int i;

	if (k == NULL)
		return 0;
	for (i = 0; i < count; i++) {
		k[i].item = b->items[first + i];
		k[i].key = vec_axis(&b->centre[k[i].item], axis);
	}
	qsort(k, (size_t)count, sizeof(*k), keyed_cmp);
	for (i = 0; i < count; i++)
		b->items[first + i] = k[i].item;
	free(k);
	return count / 2;
}

/* The bin of centre c along axis, for centres from lo spread over ext. */
static int
bin_of(double c, double lo, double ext)
{
	int i = (int)((c - lo) / ext * BVH_BINS);

	return i < 0 ? 0 : i >= BVH_BINS ? BVH_BINS - 1 : i;
}

/* The box of the centres of items[first .. first+count) and its longest axis. */
static int
centre_axis(struct build *b, int first, int count, box_t *cb)
{
	int i, axis = 0;

	box_empty(cb);
	for (i = 0; i < count; i++)
		box_add(cb, &b->centre[b->items[first + i]]);
	if (cb->hi.y - cb->lo.y > cb->hi.x - cb->lo.x)
		axis = 1;
	if (cb->hi.z - cb->lo.z > vec_axis(&cb->hi, axis) -
	    vec_axis(&cb->lo, axis))
		axis = 2;
	return axis;
}

/*
 * Choose where to split items[first .. first+count) by the binned surface
 * area heuristic along axis, the longest of their centres' box cb, and
 * partition them there.  Returns how many go to the first child: 0 for a
 * leaf, -1 to split at the median instead.
 */
static int
split_sah(struct build *b, int first, int count, const box_t *all,
    const box_t *cb, int axis)
{
	box_t bins[BVH_BINS], acc;
	int n[BVH_BINS], right_n[BVH_BINS], i, j, best = -1, left;
	double ext, lo, cost, bestcost, right_area[BVH_BINS];

	lo = vec_axis(&cb->lo, axis);
	ext = vec_axis(&cb->hi, axis) - lo;
	if (!(ext > 0))
		return 0;	/* every centre in one place: a leaf */
	for (i = 0; i < BVH_BINS; i++) {
		n[i] = 0;
		box_empty(&bins[i]);
	}
	for (i = 0; i < count; i++) {
		int it = b->items[first + i];

		j = bin_of(vec_axis(&b->centre[it], axis), lo, ext);
		n[j]++;
		box_join(&bins[j], &b->boxes[it]);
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
		return count <= BVH_LEAF ? 0 : -1;
	for (i = first, j = first + count - 1; i <= j;) {
		if (bin_of(vec_axis(&b->centre[b->items[i]], axis), lo, ext) <=
		    best) {
			i++;
		} else {
			int t = b->items[i];

			b->items[i] = b->items[j];
			b->items[j--] = t;
		}
	}
	left = i - first;
	return left > 0 && left < count ? left : -1;
}

/*
 * Build the subtree of items[first .. first+count) at depth: its box in
 * *all, and in *child and *n the reference a parent keeps (see bvh_node).
 * -1 when out of memory.
 */
static int
build_node(struct build *b, int first, int count, int depth, box_t *all,
    int32_t *child, int32_t *n)
{
	int me, left, axis, i, c;
	box_t cb, sub;

	box_empty(all);
	for (i = 0; i < count; i++)
		box_join(all, &b->boxes[b->items[first + i]]);
	*child = first;
	*n = count;
	if (count <= 1)
		return 0;
	axis = centre_axis(b, first, count, &cb);
	left = split_sah(b, first, count, all, &cb, axis);
	if (left > 0 && depth >= BVH_DEEP)
		left = -1;
	if (left < 0) {
		left = split_median(b, first, count, axis);
		if (left == 0)
			return -1;
	}
	if (left == 0)
		return 0;	/* a leaf */
	me = b->nnodes++;
	*child = me;
	*n = 0;
	for (c = 0; c < 2; c++) {
		if (build_node(b, c ? first + left : first, c ? count - left :
		    left, depth + 1, &sub, &b->nodes[me].child[c],
		    &b->nodes[me].count[c]) < 0)
			return -1;
		node_set_box(&b->nodes[me], c, &sub);
	}
	return 0;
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
		if (m->objv[i].bounds == NULL)
			continue;
		m->objv[i].bounds(&m->objv[i], 0, &b);
		box_join(region, &b);
	}
	vec_diff(&region->lo, &region->hi, &b.lo);
	size = vec_len(&b.lo);
	box_grow(region, fmax(BVH_REACH_MIN, 10 * size));
	vec_diff(&region->lo, &region->hi, &b.lo);
	return vec_len(&b.lo);
}

/*
 * The ball of each item as floats: the centre rounded, the radius rounded
 * up and widened by the centre's rounding; a radius of -1 when the object
 * has no ball.
 */
static void
set_balls(struct bvh_type *bvh, const box_t *boxes, const vec_t *centre)
{
	int k;

	for (k = 0; k < bvh->nitems; k++) {
		int i = bvh->items[k];
		const vec_t *c = &centre[i];
		double mag = fmax(fabs(c->x), fmax(fabs(c->y), fabs(c->z)));

		bvh->balls[k][0] = (float)c->x;
		bvh->balls[k][1] = (float)c->y;
		bvh->balls[k][2] = (float)c->z;
		bvh->balls[k][3] = boxes[i].ball > 0 ? round_out(boxes[i].ball +
		    2 * mag * FLT_EPSILON, 1) : -1;
	}
}

/* Build m->bvh over m->objv; -1 when out of memory. */
int
bvh_build(model_t *m)
{
	struct bvh_type *bvh = calloc(1, sizeof(*bvh));
	struct build b;
	double reach;
	int i, rc = -1;

	memset(&b, 0, sizeof(b));
	if (bvh == NULL)
		return -1;
	m->bvh = bvh;
	bvh->items = malloc((size_t)m->nobj * sizeof(int) + 1);
	bvh->side = malloc((size_t)m->nobj * sizeof(int) + 1);
	b.boxes = malloc((size_t)m->nobj * sizeof(box_t) + 1);
	b.centre = malloc((size_t)m->nobj * sizeof(vec_t) + 1);
	bvh->nodes = malloc((size_t)m->nobj * sizeof(bvh_node_t) + 1);
	bvh->balls = malloc((size_t)m->nobj * sizeof(*bvh->balls) + 1);
	bvh->slot = malloc((size_t)m->nobj * sizeof(int) + 1);
	if (!bvh->items || !bvh->side || !b.boxes || !b.centre || !bvh->nodes ||
	    !bvh->balls || !bvh->slot)
		goto done;
	reach = bvh_region(m, &bvh->region);
	bvh->reach = reach;
	for (i = 0; i < m->nobj; i++) {
		object_t *obj = &m->objv[i];

		if (obj->bounds == NULL) {
			bvh->side[bvh->nside++] = i;
			continue;
		}
		obj->bounds(obj, reach, &b.boxes[i]);
		vec_sum(&b.boxes[i].lo, &b.boxes[i].hi, &b.centre[i]);
		vec_scale(0.5, &b.centre[i], &b.centre[i]);
		bvh->items[bvh->nitems++] = i;
	}
	b.items = bvh->items;
	b.nodes = bvh->nodes;
	rc = 0;
	if (bvh->nitems > 0)
		rc = build_node(&b, 0, bvh->nitems, 0, &bvh->root_box,
		    &bvh->root, &bvh->root_count);
	bvh->nnodes = b.nnodes;
	round_box(&bvh->root_box);	/* so that it holds its children's */
	set_balls(bvh, b.boxes, b.centre);
	for (i = 0; i < m->nobj; i++)
		bvh->slot[i] = -1;
	for (i = 0; i < bvh->nitems; i++)
		bvh->slot[bvh->items[i]] = i;
done:
	free(b.boxes);
	free(b.centre);
	return rc;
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

/* Prepare the ray for ball tests. */
static void
bray_init(struct bray *r, const vec_t *base, const vec_t *dir)
{
	r->o[0] = base->x;
	r->o[1] = base->y;
	r->o[2] = base->z;
	r->d[0] = dir->x;
	r->d[1] = dir->y;
	r->d[2] = dir->z;
	r->dd = vec_dot(dir, dir);
	/*
	 * Every test reads len as a bound from above, and (dd + 1) / 2 >=
	 * sqrt(dd), the more tightly the nearer dd is to 1, as it is for the
	 * unit vectors that rays follow; 4 eps covers its three roundings.
	 */
	r->len = 0.5 * (r->dd + 1) * (1 + 4 * DBL_EPSILON);
	r->omargin = 8 * DBL_EPSILON * (fabs(r->o[0]) + fabs(r->o[1]) +
	    fabs(r->o[2])) * r->len;
}

/*
 * Prepare the ray for box tests too (only a walk needs them).  A direction
 * component of (nearly) zero gets an inverse of +-1e300, not an infinity:
 * 0 * inf would be a NaN.  The box then holds the ray's slab for all t it
 * can matter for, as every hit point lies inside a box by its slack: a ray
 * exactly on a face meets no hit point there.
 */
static void
bray_inverse(struct bray *r)
{
	int i;

	for (i = 0; i < 3; i++) {
		if (fabs(r->d[i]) > 1e-300)
			r->inv[i] = 1 / r->d[i];
		else
			r->inv[i] = signbit(r->d[i]) ? -1e300 : 1e300;
	}
}

/*
 * Does the ray's line surely miss the ball b (x, y, z, r)?  Its squared
 * distance to the centre times |d|^2, |v|^2 |d|^2 - (v.d)^2, is computed
 * with an error below 4 eps |v|^2 |d|^2, so 32 eps leaves room: a
 * sphere's hits function then finds disc <= 0 and returns before it
 * stores anything (sphere_bounds gives the ball).  (Multiplied by |d|^2
 * rather than divided by it: a division is slower than the rest.)
 */
static int
ball_misses(const float *b, const struct bray *r)
{
	double vx = b[0] - r->o[0], vy = b[1] - r->o[1], vz = b[2] - r->o[2];
	double vv = vx * vx + vy * vy + vz * vz;
	double vd = vx * r->d[0] + vy * r->d[1] + vz * r->d[2];
	double rr = (double)b[3] * b[3];

	return b[3] > 0 && vv * r->dd - vd * vd > (rr + 32 * DBL_EPSILON * vv) *
	    r->dd;
}

/*
 * Does the ray surely miss the ball b, or meet it only behind its base or
 * beyond limit?  A hit point in the ball has t |d|^2 within vd -+ r |d|
 * (v from the base to the centre); the rounding of vd is below a few eps
 * of |v| |d|, which is at most |vd| + r |d| for a line that meets the
 * ball, and that of the hit point (computed from t) below a few eps of
 * |base| |d|.  1e-9 of the first and 8 eps of the second leave room.
 */
static int
ball_outside(const float *b, const struct bray *r, double limit)
{
	double vx = b[0] - r->o[0], vy = b[1] - r->o[1], vz = b[2] - r->o[2];
	double vd = vx * r->d[0] + vy * r->d[1] + vz * r->d[2];
	double rd = b[3] * r->len, margin;

	if (ball_misses(b, r))
		return 1;
	if (!(b[3] > 0))
		return 0;
	margin = 1e-9 * (fabs(vd) + rd) + r->omargin;
	return vd + rd < -margin || vd - rd > limit * r->dd * (1 + 1e-9) +
	    margin;
}

/* Does the ray meet the box b between 0 and far?  *near gets where it enters. */
static int
box_hit(const box_t *b, const struct bray *r, double far, double *near)
{
	double lo[3] = {b->lo.x, b->lo.y, b->lo.z}, hi[3] = {b->hi.x, b->hi.y,
	    b->hi.z};
	double tmin = 0, tmax = far, a, c;
	int i;

	for (i = 0; i < 3; i++) {
		a = (lo[i] - r->o[i]) * r->inv[i];
		c = (hi[i] - r->o[i]) * r->inv[i];
		if (a > c) {
			double t = a;

			a = c;
			c = t;
		}
		tmin = a > tmin ? a : tmin;
		tmax = c < tmax ? c : tmax;
	}
	*near = tmin;
	return tmin <= tmax;
}

/*
 * Which children of n does the ray meet between 0 and far: bit 0 for
 * child 0, bit 1 for child 1; near[c] gets where it enters child c.  Both
 * boxes at once, in SSE2 where there is SSE2.
 */
static inline int
children_hit(const bvh_node_t *n, const struct bray *r, double far,
    double near[2])
{
#ifdef __SSE2__
	__m128d tmin = _mm_setzero_pd(), tmax = _mm_set1_pd(far), lo, hi, o, inv;
	int i;

	for (i = 0; i < 3; i++) {
		o = _mm_set1_pd(r->o[i]);
		inv = _mm_set1_pd(r->inv[i]);
		lo = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(
		    (const __m128i *)n->lo[i])));
		hi = _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(
		    (const __m128i *)n->hi[i])));
		lo = _mm_mul_pd(_mm_sub_pd(lo, o), inv);
		hi = _mm_mul_pd(_mm_sub_pd(hi, o), inv);
		tmin = _mm_max_pd(tmin, _mm_min_pd(lo, hi));
		tmax = _mm_min_pd(tmax, _mm_max_pd(lo, hi));
	}
	_mm_storeu_pd(near, tmin);
	return _mm_movemask_pd(_mm_cmple_pd(tmin, tmax));
#else
	box_t b;
	int c, mask = 0;

	for (c = 0; c < 2; c++) {
		vec_set(&b.lo, n->lo[0][c], n->lo[1][c], n->lo[2][c]);
		vec_set(&b.hi, n->hi[0][c], n->hi[1][c], n->hi[2][c]);
		if (box_hit(&b, r, far, &near[c]))
			mask |= 1 << c;
	}
	return mask;
#endif
}

/*
 * Does the ray from base along dir meet the box b between 0 and far, as
 * the traversal tests a child?  (For the unit tests.)
 */
int
bvh_box_test(const box_t *b, const vec_t *base, const vec_t *dir, double far)
{
	bvh_node_t n;
	struct bray r;
	double near[2];

	memset(&n, 0, sizeof(n));
	node_set_box(&n, 0, b);
	node_set_box(&n, 1, b);
	bray_init(&r, base, dir);
	bray_inverse(&r);
	return children_hit(&n, &r, far, near) == 3;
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

	if (depth >= BVH_STACK)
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
		if (obj->bounds == NULL)
			return -1;
		seen[bvh->items[k]]++;
		obj->bounds(obj, bvh->reach, &b);
		if (!box_holds(held, &b))
			return -1;
	}
	return 0;
}

/*
 * Check the hierarchy of m: every bounded object in exactly one leaf, each
 * leaf's box holding its objects' boxes, every unbounded object on the
 * side, and the depth within the traversal's stack.  0 when all is well.
 * (For the unit tests.)
 */
int
bvh_check(const model_t *m)
{
	const struct bvh_type *bvh = m->bvh;
	int *seen = calloc((size_t)m->nobj + 1, sizeof(int)), i, rc = 0;

	if (seen == NULL)
		return -1;
	if (bvh->nitems > 0 && check_subtree(m, &bvh->root_box, bvh->root,
	    bvh->root_count, 0, seen) < 0)
		rc = -1;
	for (i = 0; i < bvh->nside; i++)
		seen[bvh->side[i]] += 100;
	for (i = 0; i < m->nobj; i++)
		if (seen[i] != (m->objv[i].bounds ? 1 : 100))
			rc = -1;
	free(seen);
	return rc;
}

/* The nearest hit so far: the file-order tie rule of the linear scan. */
struct nearest {
	object_t *obj;
	double t;
};

/* Test obj and keep it when it is nearer, or as near and earlier in the file. */
static void
try_object(struct nearest *best, object_t *obj, vec_t *base, vec_t *dir)
{
	double t = obj->hits(base, dir, obj);

	if (t > 0 && (best->obj == NULL || t < best->t ||
	    (t == best->t && obj->index < best->obj->index))) {
		best->obj = obj;
		best->t = t;
	}
}

/*
 * Does the test of obj surely return before it stores anything?  So it
 * does for a sphere whose ball the ray's line misses (disc <= 0), and for
 * a planar object whose plane the ray meets behind its base (t < 0).  A
 * live object, whose state is read later, may go untested only then.
 */
static int
stores_nothing(const struct bvh_type *bvh, const object_t *obj,
    const struct bray *r, const vec_t *base, const vec_t *dir)
{
	int k = bvh->slot[obj->index];

	if (k >= 0 && ball_misses(bvh->balls[k], r))
		return 1;
	return obj->planar && plane_misses(obj->priv, base, dir);
}

/*
 * The ball of object i that holds its hits, as floats (x, y, z, r), or
 * NULL when it has none (lightbuf.c orders its lists by it).
 */
const float *
bvh_ball(const struct bvh_type *bvh, int i)
{
	int k = bvh->slot[i];

	return k >= 0 && bvh->balls[k][3] > 0 ? bvh->balls[k] : NULL;
}

/* stores_nothing, for the unit tests. */
int
bvh_stores_nothing(const model_t *m, const object_t *obj, const vec_t *base,
    const vec_t *dir)
{
	struct bray r;

	bray_init(&r, base, dir);
	return stores_nothing(m->bvh, obj, &r, base, dir);
}

/*
 * Begin a scan: charge the work of the linear scan, and test the live
 * objects (all of them, whatever the scan finds later, but those whose
 * test would store nothing), marking them.
 */
static void
scan_begin(model_t *m, const struct bray *r, vec_t *base, vec_t *dir,
    object_t *skip, struct nearest *best)
{
	int i;

	m->work_left -= m->scan_cost - (skip ? skip->cost : 0);
	if (++m->scan == 0) {
		memset(m->mark, 0, (size_t)m->nobj * sizeof(*m->mark));
		m->scan = 1;
	}
	for (i = 0; i < m->nlive; i++) {
		object_t *obj = m->live[i];

		if (obj == skip || m->mark[obj->index] == m->scan)
			continue;
		m->mark[obj->index] = m->scan;
		if (!stores_nothing(m->bvh, obj, r, base, dir))
			try_object(best, obj, base, dir);
	}
}

/*
 * Test the unbounded objects that are not live, but those whose plane the
 * ray surely meets behind its base or beyond far (they cannot be the
 * nearest, and their state is not read).  With any != 0 stop at the first
 * hit nearer than far.
 */
static void
scan_side(model_t *m, vec_t *base, vec_t *dir, object_t *skip,
    struct nearest *best, int any, double far)
{
	struct bvh_type *bvh = m->bvh;
	int i;

	for (i = 0; i < bvh->nside; i++) {
		object_t *obj = &m->objv[bvh->side[i]];
		double limit = best->obj && best->t < far ? best->t : far;

		if (obj == skip || m->mark[obj->index] == m->scan ||
		    (obj->rejects && obj->rejects(base, dir, obj, limit)))
			continue;
		try_object(best, obj, base, dir);
		if (any && best->obj && best->t < far)
			return;
	}
}

/*
 * Test object i, whose ball is ball, unless the ray surely misses the
 * ball or meets it only behind the base or beyond the nearest so far (or
 * far), or the object is planar and its plane is surely met there (the
 * live objects, whose state is read later, are tested before and marked).
 */
static void
scan_object(model_t *m, int i, const float *ball, const struct bray *r,
    vec_t *base, vec_t *dir, object_t *skip, struct nearest *best,
    double far)
{
	object_t *obj = &m->objv[i];
	double limit = best->obj && best->t < far ? best->t : far;

	/* The ball first: it lies with the caller's list, not the object. */
	if (ball_outside(ball, r, limit) || m->mark[i] == m->scan ||
	    obj == skip)
		return;
	if (obj->planar && obj->rejects(base, dir, obj, limit))
		return;
	try_object(best, obj, base, dir);
}

/* Test the objects of a leaf, for hits nearer than far. */
static void
scan_leaf(model_t *m, int first, int count, const struct bray *r,
    vec_t *base, vec_t *dir, object_t *skip, struct nearest *best,
    double far)
{
	int k;

	for (k = first; k < first + count; k++)
		scan_object(m, m->bvh->items[k], m->bvh->balls[k], r, base, dir,
		    skip, best, far);
}

/* Is the search over: with any != 0, something is nearer than far? */
static int
found(const struct nearest *best, int any, double far)
{
	return any && best->obj && best->t < far;
}

/*
 * Does the ball b lie farther than reach from the point "from", with
 * room: by a millionth, more than the rounding of the list's order
 * (lightbuf_key) and of the ray, so that every object after it in a list
 * lies farther too?  Not when it has no ball.
 */
static int
ball_beyond(const float *b, const vec_t *from, double reach)
{
	double vx = b[0] - from->x, vy = b[1] - from->y, vz = b[2] - from->z;
	double slack = 16 * DBL_EPSILON * (fabs(from->x) + fabs(from->y) +
	    fabs(from->z) + reach);
	double far = (reach + slack) * (1 + 1e-6) + b[3];

	return b[3] > 0 && vx * vx + vy * vy + vz * vz > far * far;
}

/*
 * Test the objects of a light buffer's list (lightbuf.c), for hits nearer
 * than far; with any != 0 stop at the first.  The list is sorted by how
 * near each object comes to the buffer's point "from": once a ball lies
 * farther from it than reach, so do the objects after it, and the scan
 * ends.  For a shadow ray that reach is its length (the objects between
 * its base and the light); for a camera ray, how far along it the nearest
 * hit so far lies.
 */
static void
scan_list(model_t *m, const int32_t *list, int n, const vec_t *from,
    const struct bray *r, vec_t *base, vec_t *dir, object_t *skip,
    struct nearest *best, int any, double far)
{
	const struct bvh_type *bvh = m->bvh;
	int k;

	for (k = 0; k < n; k++) {
		const float *ball = bvh->balls[bvh->slot[list[k]]];
		double reach = any ? far : best->obj ? best->t * r->len :
		    HUGE_VAL;

		if (ball_beyond(ball, from, reach))
			return;
		scan_object(m, list[k], ball, r, base, dir, skip, best, far);
		if (found(best, any, far))
			return;
	}
}

/* scan_list for each of a light buffer's lists, while the search goes on. */
static void
scan_lists(model_t *m, const lb_lists_t *lists, const vec_t *from,
    const struct bray *r, vec_t *base, vec_t *dir, object_t *skip,
    struct nearest *best, int any, double far)
{
	int k;

	for (k = 0; k <= LB_LEVELS && !found(best, any, far); k++)
		scan_list(m, lists->list[k], lists->n[k], from, r, base, dir,
		    skip, best, any, far);
}

/*
 * Walk the hierarchy, nearer child first, for hits nearer than far (and
 * than the best so far); with any != 0 stop at the first.  Leaves are
 * tested as they are met; inner nodes wait on a stack with their entry
 * distance, and are dropped when the best is nearer by then.
 */
static void
walk(model_t *m, struct bray *r, vec_t *base, vec_t *dir,
    object_t *skip, struct nearest *best, int any, double far)
{
	const struct bvh_type *bvh = m->bvh;
	struct { int32_t child, count; double near; } stack[BVH_STACK];
	double near[2], limit;
	int sp = 0, c, mask, first;
	int32_t node;

	if (bvh->nitems == 0)
		return;
	bray_inverse(r);
	if (!box_hit(&bvh->root_box, r, far, &near[0]))
		return;
	if (bvh->root_count > 0) {
		scan_leaf(m, bvh->root, bvh->root_count, r, base, dir, skip,
		    best, far);
		return;
	}
	node = bvh->root;
	for (;;) {
		const bvh_node_t *n = &bvh->nodes[node];

		limit = best->obj && best->t < far ? best->t : far;
		mask = children_hit(n, r, limit, near);
		first = mask == 3 ? near[1] < near[0] : mask >> 1;
		node = -1;
		for (c = 0; c < (mask == 3 ? 2 : mask != 0); c++) {
			int k = c ? !first : first;

			if (n->count[k] > 0 && node < 0) {
				scan_leaf(m, n->child[k], n->count[k], r, base,
				    dir, skip, best, far);
				if (found(best, any, far))
					return;
			} else if (node < 0) {
				node = n->child[k];
			} else {
				/* The build bounds the depth (BVH_DEEP). */
				assert(sp < BVH_STACK);
				stack[sp].child = n->child[k];
				stack[sp].count = n->count[k];
				stack[sp++].near = near[k];
			}
		}
		while (node < 0) {
			/* The nearest waiting child that can still hold a hit. */
			limit = best->obj && best->t < far ? best->t : far;
			while (sp > 0 && stack[sp - 1].near > limit)
				sp--;
			if (sp == 0)
				return;
			sp--;
			if (stack[sp].count == 0) {
				node = stack[sp].child;
			} else {
				scan_leaf(m, stack[sp].child, stack[sp].count, r,
				    base, dir, skip, best, far);
				if (found(best, any, far))
					return;
			}
		}
	}
}

/*
 * find_closest_object through the hierarchy: the object the linear scan
 * would find, with its distance in *dist, or NULL.  A camera ray tests the
 * bounded objects of the viewpoint's buffer for its direction; other rays
 * walk the hierarchy.
 */
object_t *
bvh_closest(model_t *m, vec_t *base, vec_t *dir, object_t *skip, double *dist)
{
	struct nearest best = {NULL, 0};
	lb_lists_t lists;
	struct bray r;

	bray_init(&r, base, dir);
	scan_begin(m, &r, base, dir, skip, &best);
	if (skip == NULL && m->viewbuf && lightbuf_ray_lists(m->viewbuf, base,
	    dir, &lists) == 0)
		scan_lists(m, &lists, base, &r, base, dir, NULL, &best, 0,
		    HUGE_VAL);
	else
		walk(m, &r, base, dir, skip, &best, 0, HUGE_VAL);
	scan_side(m, base, dir, skip, &best, 0, HUGE_VAL);
	*dist = best.t;
	return best.obj;
}

/*
 * Some object hit nearer than maxdist, or NULL: for a shadow ray in a
 * scene where nothing is transparent, any such occluder shadows the point,
 * so the search may stop at the first (the live objects are all tested).
 * With the light's buffer lb (or NULL) the bounded objects tested are
 * those of its lists for the base, else those the walk meets.
 */
object_t *
bvh_any(model_t *m, const struct lightbuf_type *lb, vec_t *base, vec_t *dir,
    object_t *skip, double maxdist, double *dist)
{
	struct nearest best = {NULL, 0};
	lb_lists_t lists;
	struct bray r;

	bray_init(&r, base, dir);
	scan_begin(m, &r, base, dir, skip, &best);
	if (!found(&best, 1, maxdist))
		scan_side(m, base, dir, skip, &best, 1, maxdist);
	if (!found(&best, 1, maxdist)) {
		if (lb && lightbuf_lists(lb, base, &lists) == 0)
			scan_lists(m, &lists, lightbuf_point(lb), &r, base, dir,
			    skip, &best, 1, maxdist);
		else
			walk(m, &r, base, dir, skip, &best, 1, maxdist);
	}
	*dist = best.t;
	return best.obj;
}
