/*
 * accel/walk.c - the acceleration of find_closest_object: a walk of the
 * bounding-volume hierarchy of accel/bvh.c, or of a light buffer's lists,
 * with the unbounded objects (planes, tiled planes) tested on the side.
 * It finds what the course's linear scan finds, and leaves every object
 * that is read later in the state the linear scan leaves it in (docs/rules.md,
 * "State the images depend on"):
 *
 * - The nearest object (smallest t > 0, ties to the earlier in the file)
 *   is found by testing every object whose box the ray meets; every object
 *   lies in exactly one leaf, so none is tested twice in a scan, and the
 *   nearest one's hit point is the one this scan made.
 * - The only other objects whose state is read later are the objects of
 *   the rays being traced (m->st.live): a secondary ray's base is such an
 *   object's hitloc, and it reads its point and normal again after the
 *   shadow rays and the first child ray.  Each scan tests them all, as
 *   the linear scan would.  The base of a scan is the hit point of the
 *   object it skips, so no test moves it.
 * - The work budget is charged per object of the scene, as the linear scan
 *   charges it, so the same rays are cut.
 */
#include <assert.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "tracer.h"
#include "vector.h"
#include "accel/bvh.h"

/*
 * A ray prepared for box and ball tests: base, inverse and direction,
 * |dir|^2, |dir| or a little more, and the rounding of a hit point from t
 * (ball_outside).
 */
struct bray {
	double o[3], inv[3], d[3], dd, len, omargin;
};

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
	/*
	 * |dir|^2 in plain double, as all of accel/ computes: the tests below
	 * allow for its rounding (below 1.5 eps), not only the x87's.
	 */
	r->dd = dir->x * dir->x + dir->y * dir->y + dir->z * dir->z;
	/*
	 * Every test reads len as a bound from above, and (dd + 1) / 2 >=
	 * sqrt(dd), the more tightly the nearer dd is to 1, as it is for the
	 * unit vectors that rays follow; 4 eps covers dd's rounding and the
	 * sum's and the product's here (eps / 2 each).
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
 * with an error below 10 eps |v|^2 |d|^2 (in halves of eps: 9 for
 * |v|^2 |d|^2, v's rounding twice, the sums and the products; 9 for
 * (v.d)^2; 1 for the difference), so 32 eps leaves room: a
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
	bvh_node_box(&n, 0, b);
	bvh_node_box(&n, 1, b);
	bray_init(&r, base, dir);
	bray_inverse(&r);
	return children_hit(&n, &r, far, near) == 3;
}

/* The nearest hit so far: the file-order tie rule of the linear scan. */
struct nearest {
	object_t *obj;
	double t;
};

/* Test obj and keep it when it is nearer, or as near and earlier in the file. */
static void
try_object(model_t *m, struct nearest *best, object_t *obj, vec_t *base,
    vec_t *dir)
{
	double t = obj->hits(base, dir, obj);

	if (knife_on)
		knife_nearer(m->st.knife, obj, t, best->obj, best->t);

	if (t > 0 && (best->obj == NULL || t < best->t ||
	    (t == best->t && obj->index < best->obj->index))) {
		best->obj = obj;
		best->t = t;
	}
}

/* The distance a hit must be nearer than: the best so far's, or far. */
static double
walk_limit(const struct nearest *best, double far)
{
	return best->obj && best->t < far ? best->t : far;
}

/* Is the search over: with any != 0, something is nearer than far? */
static int
found(const struct nearest *best, int any, double far)
{
	return any && best->obj && best->t < far;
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
	/* The knife edges need the decisions of every plane (cull.c's margin is the rounding's). */
	return obj->kind->planar && !knife_on && plane_misses(obj->priv, base, dir);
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

/* Is the live object st->live[i] one of the live objects before it? */
static int
live_before(const trace_state_t *st, int i)
{
	int j;

	for (j = 0; j < i; j++)
		if (st->live[j] == st->live[i])
			return 1;
	return 0;
}

/*
 * Begin a scan: charge the work of the linear scan, and test the live
 * objects (all of them, whatever the scan finds later, but those whose
 * test would store nothing), each once.  The rest of the scan passes them
 * by: they are the objects whose count of live rays is not 0.
 */
static void
scan_begin(model_t *m, const struct bray *r, vec_t *base, vec_t *dir,
    object_t *skip, struct nearest *best)
{
	int i;

	m->st.work_left -= m->scan_cost - (skip ? skip->kind->cost : 0);
	for (i = 0; i < m->st.nlive; i++) {
		object_t *obj = m->st.live[i];

		if (obj == skip || live_before(&m->st, i))
			continue;
		if (!stores_nothing(m->bvh, obj, r, base, dir))
			try_object(m, best, obj, base, dir);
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
		object_t *obj = tracer_object(m, bvh->side[i]);
		double limit = walk_limit(best, far);

		if (obj == skip || obj->live ||
		    (obj->kind->rejects && !knife_on &&
		    obj->kind->rejects(base, dir, obj, limit)))
			continue;
		try_object(m, best, obj, base, dir);
		if (found(best, any, far))
			return;
	}
}

/*
 * Test object i, whose ball is ball, unless the ray surely misses the
 * ball or meets it only behind the base or beyond the nearest so far (or
 * far), or the object is planar and its plane is surely met there (the
 * live objects, whose state is read later, are tested before).
 */
static void
scan_object(model_t *m, int i, const float *ball, const struct bray *r,
    vec_t *base, vec_t *dir, object_t *skip, struct nearest *best,
    double far)
{
	const object_t *shared = &m->objv[i];
	double limit = walk_limit(best, far);

	/*
	 * The ball first: it lies with the caller's list, not the object.  The
	 * cull reads what the threads share; the test is of the tracer's own.
	 */
	if (ball_outside(ball, r, limit) || tracer_live(m, i) ||
	    (skip && skip->index == i))
		return;
	if (shared->kind->planar && !knife_on &&
	    shared->kind->rejects(base, dir, shared, limit))
		return;
	try_object(m, best, tracer_object(m, i), base, dir);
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

/* A child that a walk may visit, node or leaf, and where the ray enters it. */
struct slot {
	int32_t child, count;	/* as in bvh_node_t */
	double near;
};

/*
 * Put in s, from s[ns] on, the children of n that the ray meets among
 * those whose bits are set in which; return the new count.
 */
static inline int
slots_of(const bvh_node_t *n, const struct bray *r, double limit, int which,
    struct slot *s, int ns)
{
	double near[2];
	int c, mask = children_hit(n, r, limit, near) & which;

	for (c = 0; c < 2; c++)
		if ((mask >> c) & 1) {
			s[ns].child = n->child[c];
			s[ns].count = n->count[c];
			s[ns++].near = near[c];
		}
	return ns;
}

/*
 * The next level but one below the node n, as a step of the walk sees it,
 * into s: the leaves among n's children, by n's boxes, and the children
 * of its inner children, by theirs; only those the ray meets, farthest
 * first.  Their four box tests do not wait on each other.
 */
static int
step_slots(const struct bvh_type *bvh, const bvh_node_t *n,
    const struct bray *r, double limit, struct slot s[4])
{
	int leaves = (n->count[0] > 0) | (n->count[1] > 0) << 1, ns = 0, c, k;
	struct slot t;

	if (leaves)
		ns = slots_of(n, r, limit, leaves, s, 0);
	for (c = 0; c < 2; c++)
		if (!((leaves >> c) & 1))
			ns = slots_of(&bvh->nodes[n->child[c]], r, limit, 3, s,
			    ns);
	for (c = 1; c < ns; c++)
		for (k = c; k > 0 && s[k - 1].near < s[k].near; k--) {
			t = s[k];
			s[k] = s[k - 1];
			s[k - 1] = t;
		}
	return ns;
}

/*
 * Walk the hierarchy two levels a step, nearest child first, for hits
 * nearer than far (and than the best so far); with any != 0 stop at the
 * first.  A leaf is tested when it is reached; the farther children of a
 * step wait on a stack with their entry distance, and are dropped when
 * the best is nearer by then.
 */
static void
walk(model_t *m, struct bray *r, vec_t *base, vec_t *dir,
    object_t *skip, struct nearest *best, int any, double far)
{
	const struct bvh_type *bvh = m->bvh;
	struct slot stack[BVH_STACK], s[4];
	double near, limit = walk_limit(best, far);
	int sp = 0, ns, c;
	int32_t node, count;

	if (bvh->nitems == 0)
		return;
	bray_inverse(r);
	if (!box_hit(&bvh->root_box, r, far, &near))
		return;
	node = bvh->root;
	count = bvh->root_count;
	for (;;) {
		if (count > 0) {
			scan_leaf(m, node, count, r, base, dir, skip, best, far);
			if (found(best, any, far))
				return;
			limit = walk_limit(best, far);
		} else if ((ns = step_slots(bvh, &bvh->nodes[node], r, limit,
		    s)) > 0) {
			/* At most 3 a step of two levels: BVH_DEPTH. */
			assert(sp + ns - 1 <= BVH_STACK);
			for (c = 0; c < ns - 1; c++)
				stack[sp++] = s[c];
			node = s[ns - 1].child;
			count = s[ns - 1].count;
			continue;
		}
		/* The nearest waiting child that can still hold a hit. */
		while (sp > 0 && stack[sp - 1].near > limit)
			sp--;
		if (sp == 0)
			return;
		sp--;
		node = stack[sp].child;
		count = stack[sp].count;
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

