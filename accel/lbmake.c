/*
 * accel/lbmake.c - making the light buffers (accel/lightbuf.c says what
 * they are): each object's rectangle on the faces of the cube about the
 * point, the grids laid over them, and the cells' lists, sorted by how near
 * each object comes to the point; the objects' extents on the threads.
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

/*
 * An object while the buffer is made: the faces it is on, and where its
 * rectangles on them begin in the maker's pool of rectangles, one for each
 * of those faces in the faces' order (most objects are on one or two of
 * the six).  Small, for a million of them are made and read again for
 * each buffer.
 */
struct lb_obj {
	float near;
	int32_t first;		/* its first rectangle in the pool */
	unsigned char on;	/* bit f: it is on face f */
	unsigned char coarse;	/* bit f: listed in face f's coarse grid */
	signed char always;
};

/*
 * A rectangle of an object on a face, u lo, u hi, v lo, v hi, in floats
 * rounded outwards (a rectangle may only grow: a cell may list an object
 * it need not).
 */
typedef float lb_rect_t[4];

/* Is o on face f? */
static int
on_face(const struct lb_obj *o, int f)
{
	return (o->on >> f) & 1;
}

/* The rectangle of o on face f, which it is on, in the pool rects. */
static const float *
face_of(const struct lb_obj *o, const lb_rect_t *rects, int f)
{
	int k, before = 0;

	for (k = 0; k < f; k++)
		before += on_face(o, k);
	return rects[o->first + before];
}

/* The float nearest below v, and 0 below 0. */
static float
float_below(double v)
{
	float f = (float)v;

	if (!(v > 0))
		return 0;
	if ((double)f > v)
		f = nextafterf(f, 0);
	return f;
}

/*
 * The slopes w_b / w_a of the two tangents from the origin to the circle
 * of radius r about (qa, qb), for qa > r and qb >= 0: the roots of
 * (qa^2 - r^2) m^2 - 2 qa qb m + qb^2 - r^2, (qa qb +- r sqrt(D)) /
 * (qa^2 - r^2) with D = qa^2 + qb^2 - r^2.  The larger is computed as it
 * stands, whose terms do not cancel, and the smaller as (qb^2 - r^2) /
 * (qa qb + r sqrt(D)), their product being (qb^2 - r^2) / (qa^2 - r^2);
 * each difference of squares is a product of a difference and a sum.  So
 * both are within a few eps of the exact ones, with no trigonometry.
 */
static void
tangent_slopes(double qa, double qb, double r, double *lo, double *hi)
{
	double s = qa * qb + r * sqrt((qa - r) * (qa + r) + qb * qb);

	if (!(s > 0)) {
		*lo = *hi = 0;	/* a point on the axis */
		return;
	}
	*hi = s / ((qa - r) * (qa + r));
	*lo = (qb - r) * (qb + r) / s;
}

/*
 * The range of w_b / w_a over the points w of the disc of radius r about
 * (qa, qb): between the tangents from the origin.  0 when the disc reaches
 * the line w_a = 0, where every value is possible.
 */
static int
tangent_range(double qa, double qb, double r, double *lo, double *hi)
{
	double l, h;

	if (!(qa > r))
		return 0;
	if (qb >= 0) {
		tangent_slopes(qa, qb, r, lo, hi);
	} else {
		tangent_slopes(qa, -qb, r, &l, &h);
		*lo = -h;
		*hi = -l;
	}
	*lo -= LB_MARGIN * (1 + fabs(*lo));
	*hi += LB_MARGIN * (1 + fabs(*hi));
	return 1;
}

/*
 * Where on face f the ball of radius r about q (from the light) may be
 * seen: rect gets u lo, u hi, v lo, v hi.  0 when nowhere.
 */
static int
face_rect(int f, const vec_t *q, double r, double rect[4])
{
	int a = f / 2, b = (a + 1) % 3, c = (a + 2) % 3, i;
	double s = f % 2 ? -1 : 1, qa = s * vec_axis(q, a);

	if (!(qa + r > 0))
		return 0;	/* all of it behind the face */
	for (i = 0; i < 2; i++) {
		double *lo = &rect[2 * i], *hi = &rect[2 * i + 1];

		if (!tangent_range(qa, vec_axis(q, i ? c : b), r, lo, hi)) {
			*lo = -HUGE_VAL;
			*hi = HUGE_VAL;
		}
		/* fmax and fmin without their calls: a NaN gives the bound too. */
		if (!(*lo > -1 - LB_MARGIN))
			*lo = -1 - LB_MARGIN;
		if (!(*hi < 1 + LB_MARGIN))
			*hi = 1 + LB_MARGIN;
		if (!(*lo <= *hi))
			return 0;
	}
	return 1;
}

/*
 * The key of the lists' order: no hit point of the object lies nearer to
 * at than it.  For an object with a ball in the hierarchy (ball, or NULL)
 * it is the ball's distance, which bvh.c's ball_beyond can tell again:
 * once a ball lies beyond a ray's reach, the objects after it do too.
 * Else dist - r, of the ball object_extent makes.
 */
static float
lightbuf_key(const float *ball, const vec_t *at, double dist, double r)
{
	if (ball) {
		double vx = ball[0] - at->x, vy = ball[1] - at->y;
		double vz = ball[2] - at->z;

		dist = sqrt(vx * vx + vy * vy + vz * vz);
		r = ball[3];
	}
	return float_below((dist - r) * (1 - 1e-9));
}

/*
 * The ball that holds every hit point of an object for a base within
 * reach, widened by how far a computed ray strays from the exact one (the
 * rounding of its direction and hit point, which the slack of box_slack
 * covers with room): its centre and radius, the same from every point.
 */
struct lb_ball {
	vec_t c;
	double r;		/* < 0: the object has no box */
};

/* The ball of obj for a base within reach (struct lb_ball). */
static void
object_ball(const object_t *obj, double reach, struct lb_ball *b)
{
	box_t box;
	vec_t q;

	if (obj->kind->bounds == NULL) {
		b->r = -1;
		return;
	}
	obj->kind->bounds((object_t *)obj, reach, &box);
	vec_sum(&box.lo, &box.hi, &b->c);
	vec_scale(0.5, &b->c, &b->c);
	vec_diff(&box.lo, &box.hi, &q);
	b->r = box.ball > 0 ? box.ball : 0.5 * vec_len(&q);
	b->r = b->r * (1 + 1e-9) + 4 * box_slack(reach, &box);
}

/*
 * object_ball's ball, or one that holds it, from the object's ball in the
 * hierarchy (bvh.c's ball_of, radius > 0), without the object's bounds:
 * that ball holds the one about the box's centre (its radius covers the
 * rounding of its centre to floats), and so does this, widened as
 * object_ball widens, by the slack of a box twice the ball's size (it
 * holds the object's box, and its slack is no smaller).
 */
static void
item_ball(const float *ball, double reach, struct lb_ball *b)
{
	box_t box;
	vec_t d;
	double r = ball[3];

	vec_set(&b->c, ball[0], ball[1], ball[2]);
	vec_set(&d, 2 * r, 2 * r, 2 * r);
	vec_diff(&d, &b->c, &box.lo);
	vec_sum(&b->c, &d, &box.hi);
	b->r = r * (1 + 1e-9) + 4 * box_slack(reach, &box);
}

/*
 * The object of ball bl (object_ball) as seen from at; its ball in the
 * hierarchy is ball, or NULL.  Fills o, and its rectangles at pool[*used]
 * on, *used moving on (room for six); 0 when the object has no box.
 */
static int
object_extent(const struct lb_ball *bl, const float *ball, const vec_t *at,
    struct lb_obj *o, lb_rect_t *pool, int32_t *used)
{
	vec_t q;
	double r = bl->r, dist;
	int f, i;

	memset(o, 0, sizeof(*o));
	if (r < 0)
		return 0;
	vec_diff(at, &bl->c, &q);
	dist = vec_len(&q);
	o->near = lightbuf_key(ball, at, dist, r);
	if (!(dist > 2 * r)) {
		o->always = 1;	/* the light is in it, or near */
		return 1;
	}
	o->first = *used;
	for (f = 0; f < 6; f++) {
		double rect[4];

		if (!face_rect(f, &q, r, rect))
			continue;
		o->on |= (unsigned char)(1 << f);
		for (i = 0; i < 4; i++)
			pool[*used][i] = box_float_out(rect[i], i % 2);
		++*used;
	}
	return 1;
}

/* Cells per unit for n cells over [lo, hi]; 0 when it is a point (one cell). */
static double
grid_scale(int n, double lo, double hi)
{
	return hi > lo ? n / (hi - lo) : 0;
}

/* The cells of o's rectangle on face fc: first and last in u and v. */
static void
rect_cells(const struct lb_grid *fc, const float rect[4], int cells[4])
{
	cells[0] = cell_of(rect[0], fc->lo[0], fc->scale[0], fc->n[0]);
	cells[1] = cell_of(rect[1], fc->lo[0], fc->scale[0], fc->n[0]);
	cells[2] = cell_of(rect[2], fc->lo[1], fc->scale[1], fc->n[1]);
	cells[3] = cell_of(rect[3], fc->lo[1], fc->scale[1], fc->n[1]);
}

/* How many cells of fc the rectangle covers. */
static long
rect_count(const struct lb_grid *fc, const float rect[4])
{
	int c[4];

	rect_cells(fc, rect, c);
	return (long)(c[1] - c[0] + 1) * (c[3] - c[2] + 1);
}

/*
 * Lay the grid of face f over the rectangles of the objects on it, about
 * LB_CELLS cells per object, in the rectangle's proportions.  0 when no
 * object is on the face.
 */
static int
face_grid(struct lb_grid *fc, int f, const struct lb_obj *o,
    const lb_rect_t *rects, int nobj)
{
	int i, k, count = 0;
	double cells, w, h;

	fc->lo[0] = fc->lo[1] = HUGE_VAL;
	fc->hi[0] = fc->hi[1] = -HUGE_VAL;
	for (i = 0; i < nobj; i++) {
		const float *rect;

		if (o[i].always || !on_face(&o[i], f))
			continue;
		count++;
		rect = face_of(&o[i], rects, f);
		for (k = 0; k < 2; k++) {
			fc->lo[k] = fmin(fc->lo[k], rect[2 * k]);
			fc->hi[k] = fmax(fc->hi[k], rect[2 * k + 1]);
		}
	}
	if (count == 0)
		return 0;
	cells = LB_CELLS * count;
	w = fc->hi[0] - fc->lo[0];
	h = fc->hi[1] - fc->lo[1];
	fc->n[0] = (int)fmin(LB_SIDE, fmax(1, ceil(sqrt(cells * w /
	    fmax(h, DBL_MIN)))));
	fc->n[1] = (int)fmin(LB_SIDE, fmax(1, ceil(cells / fc->n[0])));
	for (k = 0; k < 2; k++)
		fc->scale[k] = grid_scale(fc->n[k], fc->lo[k], fc->hi[k]);
	return 1;
}

/*
 * Count the entries of each cell in count[cell + 1] (put == NULL), or put
 * them at put[cell], which moves on.  The objects come in file order, or
 * in the order of order[] when it is not NULL, each listed on all its
 * faces at once: in the order of the keys, the lists come out sorted.
 * While counting, -1 as soon as there are more than most entries: the
 * buffer is given up then, not after the count.
 */
static int
fill_cells(struct lightbuf_type *lb, const struct lb_obj *o,
    const lb_rect_t *rects, const int32_t *order, int nobj, int32_t *count,
    int32_t *put, long long most)
{
	int f, i, k, u, v, c[4], at;
	long long total = 0;

	for (i = 0; i < nobj; i++) {
		const struct lb_obj *ob;

		k = order ? order[i] : i;
		ob = &o[k];

		if (ob->always)
			continue;
		for (f = 0, at = ob->first; f < 6; f++) {
			const struct lb_grid *fc;
			const float *rect;

			if (!on_face(ob, f))
				continue;
			rect = rects[at++];
			fc = &lb->grid[f][(ob->coarse >> f) & 1];
			if (fc->first < 0)
				continue;
			rect_cells(fc, rect, c);
			if (put == NULL) {
				total += (long long)(c[1] - c[0] + 1) *
				    (c[3] - c[2] + 1);
				if (total > most)
					return -1;
			}
			for (v = c[2]; v <= c[3]; v++)
				for (u = c[0]; u <= c[1]; u++) {
					int cell = fc->first + v * fc->n[0] + u;

					if (put == NULL)
						count[cell + 1]++;
					else
						lb->entries[put[cell]++] = k;
				}
		}
	}
	return 0;
}

/*
 * The objects 0 .. nobj-1 in the order of their keys (the bits of their
 * distances, key[]), equal keys in file order: nearest first, as the walks
 * of the lists need.  A radix sort, a byte of the key at a time from the
 * lowest, each pass stable.  NULL when out of memory.
 */
static int32_t *
key_order(const uint32_t *key, int nobj)
{
	int32_t *a = malloc((size_t)nobj * sizeof(int32_t) + 1);
	int32_t *b = malloc((size_t)nobj * sizeof(int32_t) + 1), *t;
	size_t count[256], sum, n;
	int pass, i, c;

	if (a == NULL || b == NULL) {
		free(a);
		free(b);
		return NULL;
	}
	for (i = 0; i < nobj; i++)
		a[i] = i;
	for (pass = 0; pass < 4; pass++) {
		int shift = 8 * pass;

		memset(count, 0, sizeof(count));
		for (i = 0; i < nobj; i++)
			count[(key[a[i]] >> shift) & 255]++;
		for (c = 0, sum = 0; c < 256; c++) {
			n = count[c];
			count[c] = sum;
			sum += n;
		}
		for (i = 0; i < nobj; i++)
			b[count[(key[a[i]] >> shift) & 255]++] = a[i];
		t = a;
		a = b;
		b = t;
	}
	free(b);
	return a;
}

/*
 * The coarse grid of a face over the fine one's rectangle: LB_COARSE
 * times fewer cells along each side.
 */
static void
coarse_grid(struct lb_grid *coarse, const struct lb_grid *fine)
{
	int k;

	*coarse = *fine;
	for (k = 0; k < 2; k++) {
		coarse->n[k] = (fine->n[k] + LB_COARSE - 1) / LB_COARSE;
		coarse->scale[k] = grid_scale(coarse->n[k], coarse->lo[k],
		    coarse->hi[k]);
	}
}

/*
 * Put each object of face f on the finest grid where it covers at most
 * LB_WIDE cells, or on the list of every direction.
 */
static void
choose_levels(struct lb_grid *g, int f, struct lb_obj *o,
    const lb_rect_t *rects, int nobj)
{
	int i, lev;

	for (i = 0; i < nobj; i++) {
		const float *rect;

		if (o[i].always || !on_face(&o[i], f))
			continue;
		rect = face_of(&o[i], rects, f);
		for (lev = 0; lev < LB_LEVELS; lev++)
			if (rect_count(&g[lev], rect) <= LB_WIDE)
				break;
		if (lev == 1)
			o[i].coarse |= (unsigned char)(1 << f);
		if (lev == LB_LEVELS)
			o[i].always = 1;
	}
}

/*
 * Make the grids, count and fill their lists (each sorted by key[]: they
 * are filled in its order), and the list of every direction; -1 when out
 * of memory, when the lists would be too long, or when the buffer would
 * hold more than left bytes (no buffer, then: this is known before the
 * lists are filled).
 */
static int
make_lists(struct lightbuf_type *lb, struct lb_obj *o, const lb_rect_t *rects,
    const uint32_t *key, int nobj, size_t left)
{
	int32_t *put, *order;
	size_t c, fixed;
	long long most;
	int f, i;

	for (f = 0; f < 6; f++) {
		struct lb_grid *g = lb->grid[f];
		int lev;

		g[0].first = g[1].first = -1;
		if (!face_grid(&g[0], f, o, rects, nobj))
			continue;
		coarse_grid(&g[1], &g[0]);
		choose_levels(g, f, o, rects, nobj);
		for (lev = 0; lev < LB_LEVELS; lev++) {
			g[lev].first = (int)lb->ncells;
			lb->ncells += (size_t)g[lev].n[0] * g[lev].n[1];
		}
	}
	lb->start = calloc(lb->ncells + 1, sizeof(int32_t));
	lb->always = malloc((size_t)nobj * sizeof(int32_t) + 1);
	order = key_order(key, nobj);
	if (lb->start == NULL || lb->always == NULL || order == NULL) {
		free(order);
		return -1;
	}
	for (i = 0; i < nobj; i++)
		if (o[order[i]].always)
			lb->always[lb->nalways++] = order[i];
	/*
	 * The most entries the lists may have: LB_ENTRIES per object, and
	 * what fits in left beside the cells and the list of every direction.
	 */
	fixed = sizeof(*lb) + (lb->ncells + 1 + (size_t)lb->nalways) *
	    sizeof(int32_t);
	if (fixed > left) {
		free(order);
		return -1;
	}
	most = (long long)((left - fixed) / sizeof(int32_t));
	if (most > (long long)LB_ENTRIES * nobj + 1024)
		most = (long long)LB_ENTRIES * nobj + 1024;
	if (fill_cells(lb, o, rects, NULL, nobj, lb->start, NULL, most) < 0) {
		free(order);
		return -1;
	}
	for (c = 0; c < lb->ncells; c++)
		lb->start[c + 1] += lb->start[c];
	put = NULL;
	if (lightbuf_bytes(lb) <= left) {
		lb->entries = malloc((size_t)lb->start[lb->ncells] *
		    sizeof(int32_t) + 1);
		put = malloc(lb->ncells * sizeof(int32_t) + 1);
	}
	if (lb->entries == NULL || put == NULL) {
		free(put);
		free(order);
		return -1;
	}
	memcpy(put, lb->start, lb->ncells * sizeof(int32_t));
	fill_cells(lb, o, rects, order, nobj, NULL, put, 0);
	free(put);
	free(order);
	return 0;
}

/* The most parts of the objects whose extents threads make at once. */
#define LB_SHARES	8

/* Rectangles of objects (struct lb_obj): room for n, used of them. */
struct lb_pool {
	lb_rect_t *rects;
	size_t n;
	int32_t used;
};

/*
 * A maker of light buffers: the objects, their balls in the hierarchy and
 * the reach their boxes were made for, and what making a buffer needs for
 * a while, per object (its extent from the point, and the objects sorted
 * by it): 16 and 4 bytes of key, and 16 for each face it is on, some 40
 * bytes in all.  Each object's own ball is made again for every point,
 * from its ball in the hierarchy where it has one (item_ball, cheaper than
 * its bounds): kept, it would cost 32 bytes an object at the peak of the
 * load.  The buffers of a scene share one maker, so that its scratch is
 * allocated once: each new page is a trip through the hypervisor on a
 * virtual machine.  The threads that make the extents of a part of the
 * objects each put their rectangles in a pool of the part's; the first
 * pool then takes them all, in the objects' order.
 */
struct lightbuf_maker {
	const object_t *objv;
	int nobj;
	const float (*balls)[4];	/* per object: its ball, r <= 0: none */
	double reach;
	struct lb_obj *o;
	uint32_t *key;		/* the bits of each o[i].near */
	struct lb_pool pool[LB_SHARES];	/* per part: its rectangles */
};

/*
 * A maker of buffers over the objects objv[0 .. nobj), whose balls in the
 * hierarchy are balls[i] (a radius balls[i][3] <= 0: none; the array must
 * outlive the maker; in the objects' order, so that it is read in turn)
 * and whose boxes are made for reach (accel/bvh.c gives both); NULL when
 * out of memory.
 */
struct lightbuf_maker *
lightbuf_maker_new(const object_t *objv, int nobj, const float (*balls)[4],
    double reach)
{
	struct lightbuf_maker *mk = calloc(1, sizeof(*mk));
	size_t n = (size_t)nobj + 1;

	if (mk == NULL)
		return NULL;
	mk->objv = objv;
	mk->nobj = nobj;
	mk->balls = balls;
	mk->reach = reach;
	mk->o = malloc(n * sizeof(*mk->o));
	mk->key = malloc(n * sizeof(*mk->key));
	if (mk->o && mk->key)
		return mk;
	lightbuf_maker_free(mk);
	return NULL;
}

/* Free a maker (not the buffers it made); NULL is fine. */
void
lightbuf_maker_free(struct lightbuf_maker *mk)
{
	int k;

	if (mk == NULL)
		return;
	free(mk->o);
	free(mk->key);
	for (k = 0; k < LB_SHARES; k++)
		free(mk->pool[k].rects);
	free(mk);
}

/*
 * Does the ball item_ball makes of each object hold the one object_ball
 * makes?  0 when it does for all.  (For the unit tests, from bvh_check.)
 */
int
lightbuf_maker_check(const struct lightbuf_maker *mk)
{
	struct lb_ball a, b;
	vec_t d;
	int i;

	for (i = 0; i < mk->nobj; i++) {
		if (!(mk->balls[i][3] > 0))
			continue;
		object_ball(&mk->objv[i], mk->reach, &a);
		item_ball(mk->balls[i], mk->reach, &b);
		vec_diff(&a.c, &b.c, &d);
		if (!(vec_len(&d) + a.r <= b.r))
			return -1;
	}
	return 0;
}

/* The bits of a float >= 0, which are in the order of the values. */
static uint32_t
float_bits(float f)
{
	uint32_t u;

	memcpy(&u, &f, sizeof(u));
	return u;
}

/*
 * Room for at least least rectangles in the pool p: twice as much as it
 * has, or least, whichever is more; -1 when out of memory or past what the
 * pool's int32_t places can tell (the objects are then on six faces each).
 */
static int
pool_grow(struct lb_pool *p, size_t least)
{
	size_t n = 2 * p->n > least ? 2 * p->n : least;
	lb_rect_t *bigger;

	if (n > (size_t)INT32_MAX)
		n = (size_t)INT32_MAX;
	if (n < least || n > SIZE_MAX / sizeof(lb_rect_t))
		return -1;
	bigger = realloc(p->rects, n * sizeof(lb_rect_t));
	if (bigger == NULL)
		return -1;
	p->rects = bigger;
	p->n = n;
	return 0;
}

/* The first object of part k of n parts of the maker's objects. */
static int
share_first(const struct lightbuf_maker *mk, int k, int n)
{
	return (int)((long long)mk->nobj * k / n);
}

/*
 * The extents from at of the objects of part k of n, their rectangles in
 * the part's pool, numbered from 0; -1 when out of memory.
 */
static int
share_extents(struct lightbuf_maker *mk, const vec_t *at, int k, int n)
{
	struct lb_pool *p = &mk->pool[k];
	int i, last = share_first(mk, k + 1, n);

	p->used = 0;
	for (i = share_first(mk, k, n); i < last; i++) {
		struct lb_ball bl;
		const float *ball;

		if ((size_t)p->used + 6 > p->n && pool_grow(p, (size_t)(last -
		    i) + (size_t)p->used + 6) < 0)
			return -1;
		ball = mk->balls[i][3] > 0 ? mk->balls[i] : NULL;
		if (ball)
			item_ball(ball, mk->reach, &bl);
		else
			object_ball(&mk->objv[i], mk->reach, &bl);
		object_extent(&bl, ball, at, &mk->o[i], p->rects, &p->used);
		mk->key[i] = float_bits(mk->o[i].near);
	}
	return 0;
}

/* The extents of the parts of the objects, made by the threads of a crew. */
struct extents_job {
	struct lightbuf_maker *mk;
	const vec_t *at;
	int n;			/* the parts */
	int failed;		/* one of them ran out of memory */
	pthread_mutex_t lock;	/* guards next and failed */
	int next;		/* the part to make next */
};

/* Make the extents of the parts that are left, one at a time (a crew job). */
static void
extents_job(void *arg, int k)
{
	struct extents_job *j = arg;
	int part, rc;

	(void)k;
	for (;;) {
		pthread_mutex_lock(&j->lock);
		part = j->next++;
		pthread_mutex_unlock(&j->lock);
		if (part >= j->n)
			return;
		rc = share_extents(j->mk, j->at, part, j->n);
		pthread_mutex_lock(&j->lock);
		j->failed |= rc < 0;
		pthread_mutex_unlock(&j->lock);
	}
}

/*
 * Put the rectangles of the parts 1 .. n-1 after the first's, in its pool,
 * and their objects' places with them; -1 when out of memory.
 */
static int
join_pools(struct lightbuf_maker *mk, int n)
{
	struct lb_pool *p0 = &mk->pool[0];
	size_t total = 0;
	int k, i;

	for (k = 0; k < n; k++)
		total += (size_t)mk->pool[k].used;
	if (total > (size_t)INT32_MAX - 6 ||
	    (total > p0->n && pool_grow(p0, total) < 0))
		return -1;
	for (k = 1; k < n; k++) {
		struct lb_pool *p = &mk->pool[k];

		if (p->used > 0)
			memcpy(p0->rects + p0->used, p->rects,
			    (size_t)p->used * sizeof(lb_rect_t));
		for (i = share_first(mk, k, n); i < share_first(mk, k + 1, n);
		    i++)
			mk->o[i].first += p0->used;
		p0->used += p->used;
	}
	return 0;
}

/*
 * The extents from at of all the maker's objects, their rectangles in the
 * first pool, made by the threads of crew (NULL: this one alone) in parts
 * at once when there are many objects; -1 when out of memory.
 */
static int
all_extents(struct lightbuf_maker *mk, const vec_t *at, crew_t *crew)
{
	struct extents_job j;
	int n = crew_size(crew);

	if (n > LB_SHARES)
		n = LB_SHARES;
	if (n < 2 || mk->nobj < 4096)
		return share_extents(mk, at, 0, 1);
	memset(&j, 0, sizeof(j));
	j.mk = mk;
	j.at = at;
	j.n = n;
	if (pthread_mutex_init(&j.lock, NULL) != 0)
		return share_extents(mk, at, 0, 1);
	crew_run(crew, extents_job, &j);
	pthread_mutex_destroy(&j.lock);
	if (j.failed)
		return -1;
	return join_pools(mk, n);
}

/*
 * The buffer of a point "at" (a light or the viewpoint) over the maker's
 * objects, if it holds at most left bytes; else NULL (also when out of
 * memory or when its lists would be too long).  The threads of crew (NULL:
 * this one alone) make the objects' extents from at.
 */
struct lightbuf_type *
lightbuf_make(struct lightbuf_maker *mk, const vec_t *at, size_t left,
    crew_t *crew)
{
	struct lightbuf_type *lb = calloc(1, sizeof(*lb));

	if (lb == NULL)
		return NULL;
	lb->at = *at;
	if (all_extents(mk, at, crew) < 0) {
		lightbuf_free(lb);
		return NULL;
	}
	if (make_lists(lb, mk->o, (const lb_rect_t *)mk->pool[0].rects,
	    mk->key, mk->nobj, left) < 0) {
		lightbuf_free(lb);
		return NULL;
	}
	return lb;
}

