/*
 * tests/unit_accel.c - unit tests of what accel/ and threads/ do: the
 * culls (a test skipped stores nothing, a rejection is right), the
 * viewpoint's constants, the crew, the hierarchy (its build, the box test,
 * conservative boxes) and the light buffers (every object a ray may hit is
 * listed for its direction); and build/tests/unit --bvh-bytes.  The checks
 * are counted by tests/unit.c.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"
#include "accel/bvh.h"
#include "tests/unit.h"

/* A number in lo .. hi from a small generator of the tests' own. */
static double
uniform(unsigned long *state, double lo, double hi)
{
	*state = *state * 6364136223846793005UL + 1442695040888963407UL;
	return lo + (hi - lo) * (double)((*state >> 11) & 0xFFFFFFFFFFFFUL) /
	    (double)0xFFFFFFFFFFFFUL;
}

/*
 * Does obj's test store something (or hit) although the hierarchy would
 * skip it as storing nothing?  *skipped counts the tests it would skip.
 */
static int
stored_anyway(model_t *m, object_t *obj, vec_t *base, vec_t *dir,
    int *skipped)
{
	vec_t mark = {12345, -6789, 4242};
	double t;

	if (!bvh_stores_nothing(m, obj, base, dir))
		return 0;
	(*skipped)++;
	obj->hitloc = mark;
	obj->normal = mark;
	obj->normal_due = 0;
	t = obj->hits(base, dir, obj);
	return t > 0 || memcmp(&obj->hitloc, &mark, sizeof(mark)) != 0 ||
	    memcmp(object_normal(obj), &mark, sizeof(mark)) != 0;
}

/* A random unit vector, and in *perp a unit vector across it. */
static void
random_axes(unsigned long *seed, vec_t *d, vec_t *perp)
{
	vec_t any;

	do
		vec_set(d, uniform(seed, -1, 1), uniform(seed, -1, 1),
		    uniform(seed, -1, 1));
	while (vec_len(d) < 0.1);
	vec_unit(d, d);
	vec_set(&any, d->y, d->z, -d->x);	/* not along d */
	vec_cross(d, &any, perp);
	vec_unit(perp, perp);
}

/*
 * The spheres' quick test (cull.c): whenever it says a ray misses,
 * sphere_hits returns -1 and stores nothing.  The rays graze the spheres,
 * passing within some ulps of their radius (where the two arithmetics
 * disagree on the rounding), and at a hundredth outside, which the test
 * must call misses for the spheres that are not tiny beside their
 * distance, or it would save nothing (for a tiny one the rounding of
 * |V|^2 - (V.d)^2 may exceed a hundredth of r^2, and no answer is right).
 */
void
test_cull(void)
{
	static const char *spheres[] = {
		"center 4 3 -5 radius 2", "center 1000 -2000 -3000 radius 0.001",
		"center 0.001 0.002 -0.003 radius 1e-5", "center 5 5 -5 radius 1e4",
	};
	vec_t mark = {12345, -6789, 4242}, d, perp, at, base;
	unsigned long seed = 777;
	char text[512], got[64];
	int k, i, claimed = 0, wrong = 0, clear = 0, clear_claimed = 0;

	for (k = 0; k < 4; k++) {
		model_t *m;
		object_t *obj;
		sphere_t *sp;

		snprintf(text, sizeof(text), CAM "material g { diffuse 1 1 1 } "
		    "sphere s { material g %s }", spheres[k]);
		m = load(text);
		obj = nth_object(m, 0);
		sp = obj->priv;
		for (i = 0; i < 20000; i++) {
			int far = i % 4 == 0, big = sp->radius >= 1;
			double s = far ? 1.01 : 1 + (double)(i % 129 - 64) *
			    DBL_EPSILON;
			double back = uniform(&seed, 1, 50) * (sp->radius + 1);

			random_axes(&seed, &d, &perp);
			vec_scale(sp->radius * s, &perp, &at);
			vec_sum(&sp->center, &at, &at);
			vec_scale(-back, &d, &base);
			vec_sum(&at, &base, &base);
			clear += far && big;
			if (!sphere_misses(&base, &d, obj))
				continue;
			claimed++;
			clear_claimed += far && big;
			obj->hitloc = mark;
			obj->normal_due = 0;
			if (obj->hits(&base, &d, obj) != -1 ||
			    memcmp(&obj->hitloc, &mark, sizeof(mark)) != 0)
				wrong++;
		}
		model_free(m);
	}
	snprintf(got, sizeof(got), "%d of %d", wrong, claimed);
	check(wrong == 0, "cull: sphere_misses only where sphere_hits stores "
	    "nothing", got, "0");
	snprintf(got, sizeof(got), "%d of %d", clear_claimed, clear);
	check(clear_claimed == clear, "cull: rays a hundredth outside a sphere "
	    "are misses", got, "all");
}

/* What test_plane_culls counts: claims, wrong claims, clear cases claimed. */
struct cull_count {
	int claimed, wrong, clear, clear_claimed;
};

/*
 * Ask the plane culls of cull.c about the ray from base along dir, with
 * limit; clear says the answer must be "rejects".  A claimed miss must
 * store nothing, a claimed reject must find no distance in (0, limit].
 */
static void
plane_cull_case(object_t *obj, vec_t *base, vec_t *dir, double limit,
    int clear, struct cull_count *c)
{
	vec_t mark = {12345, -6789, 4242};
	double t;

	c->clear += clear;
	if (obj->kind->misses(base, dir, obj)) {
		c->claimed++;
		obj->hitloc = mark;
		if (obj->hits(base, dir, obj) != -1 ||
		    memcmp(&obj->hitloc, &mark, sizeof(mark)) != 0)
			c->wrong++;
	}
	if (!obj->kind->rejects(base, dir, obj, limit))
		return;
	c->claimed++;
	c->clear_claimed += clear;
	t = obj->hits(base, dir, obj);
	if (t > 0 && t <= limit)
		c->wrong++;
}

/*
 * The planes' quick tests (cull.c) near every edge of their answers: hit
 * points within some ulps of z = PLANE_Z_TOL and of a rectangle's sides,
 * limits within some ulps of the distance, and bases almost on the plane
 * far from the origin, where N.base is the difference of large terms.
 * Every claim must hold, and the clear cases (a hundredth beyond an edge)
 * must be claimed.
 */
void
test_plane_culls(void)
{
	static const char *objs[] = {
		"plane p { material g normal 0.3 -0.7 0.2 point 1 2 -3 }",
		"plane p { material g normal 1 1 0 point 0 0 0 }",
		"fplane f { material g normal 0.2 0.5 1 point 1 -2 -4 "
		    "xdir 1 0 0 dimensions 4 3 }",
		"fplane f { material g normal -0.6 0.1 0.8 point 300 -200 -50 "
		    "xdir 0 1 1 dimensions 0.001 2000 }",
		"tiled_plane t { material g altmaterial g normal 0.1 1 0.3 "
		    "point 0 -1 0 dimension 1 1 }",
	};
	unsigned long seed = 4711;
	struct cull_count c = {0, 0, 0, 0};
	char text[512], got[64];
	int k, i;

	for (k = 0; k < 5; k++) {
		model_t *m;
		object_t *obj;
		const plane_t *p;
		vec_t n, e1, e2, h, d, base, perp;

		snprintf(text, sizeof(text), CAM "material g { diffuse 1 1 1 } "
		    "%s", objs[k]);
		m = load(text);
		obj = nth_object(m, 0);
		p = obj->priv;
		n = p->normal;
		random_axes(&seed, &e1, &e2);
		vec_cross(&n, &e1, &e1);
		vec_unit(&e1, &e1);
		vec_cross(&n, &e1, &e2);
		for (i = 0; i < 20000; i++) {
			int kind = i % 4, off = i % 129 - 64, clear = 0;
			double s = 1 + off * DBL_EPSILON, back, limit = HUGE_VAL;

			random_axes(&seed, &d, &perp);
			if (vec_dot(&d, &n) > 0)
				vec_scale(-1, &d, &d);
			if (i % 8 < 2)	/* away from the plane (never clear) */
				vec_scale(-1, &d, &d);
			back = uniform(&seed, 0.5, 50);
			if (kind == 0 && obj->kind->bounds) {
				/* At a side of the rectangle, or a hundredth out. */
				const frame_t *f = obj->priv;
				double w = f->dims[0], v = f->dims[1], u;

				clear = i % 16 == 4;
				u = clear ? -0.01 * w : i % 3 ? w * s : off *
				    DBL_EPSILON * w;
				vec_scale(u, &f->row[0], &h);
				vec_scale(uniform(&seed, 0, v), &f->row[1], &e1);
				vec_sum(&h, &e1, &h);
				vec_sum(&h, &p->point, &h);
			} else if (kind == 0 || kind == 1) {
				/* At z = PLANE_Z_TOL, or above it. */
				double z;

				clear = i % 16 == 4 || i % 16 == 5;
				z = clear ? 0.5 : PLANE_Z_TOL * s;
				vec_scale(uniform(&seed, -5, 5), &e1, &h);
				vec_sum(&h, &p->point, &h);
				h.y = (p->ndotp - n.x * h.x - n.z * z) / n.y;
				h.z = z;
			} else if (kind == 2) {
				/* A limit within some ulps of the distance. */
				vec_scale(uniform(&seed, -5, 5), &e1, &h);
				vec_sum(&h, &p->point, &h);
				h.z = -fabs(h.z) - 1;
				h.y = (p->ndotp - n.x * h.x - n.z * h.z) / n.y;
				limit = back * s;
				if (i % 16 == 6) {
					limit = back / 2;
					clear = 1;
				}
			} else {
				/* A base almost on the plane, far away. */
				vec_scale(uniform(&seed, -1, 1) * 1e6, &e1, &h);
				vec_sum(&h, &p->point, &h);
				back = off * 1e-12;
			}
			vec_scale(-back, &d, &base);
			vec_sum(&h, &base, &base);
			plane_cull_case(obj, &base, &d, limit, clear, &c);
		}
		model_free(m);
	}
	snprintf(got, sizeof(got), "%d of %d", c.wrong, c.claimed);
	check(c.wrong == 0, "cull: plane misses and rejects claim only what "
	    "the hits functions do", got, "0");
	snprintf(got, sizeof(got), "%d of %d", c.clear_claimed, c.clear);
	check(c.clear_claimed == c.clear, "cull: a hundredth past an edge is "
	    "rejected", got, "all");
}

/*
 * What the planar kinds keep for the camera's rays (plane_view), and the
 * spheres, which keep nothing: a ray from the viewpoint itself must give
 * the same distance and hit point, bit for bit, as one from a copy of it.
 */
void
test_view_constants(void)
{
	model_t *m = load("camera c { pixeldim 20 10 worlddim 8 6 viewpoint "
	    "4.1 3.3 5.7 } material g { diffuse 1 1 1 } "
	    "sphere s { material g center 4 3 -5 radius 2 } "
	    "sphere s2 { material g center 1.3 -0.2 -3.1 radius 0.7 } "
	    "plane p { material g normal 0.3 -0.7 0.2 point 1 2 -3 } "
	    "fplane f { material g normal 0.2 0.5 1 point 1 -2 -4 "
	    "xdir 1 0 0 dimensions 4 3 } "
	    "triangle t { material g vertex1 0 0 -2 vertex2 5 0 -3 "
	    "vertex3 2 4 -2.5 }");
	unsigned long seed = 99;
	vec_t copy = m->cam->view_point, d, perp, h0;
	int i, k, differ = 0, hits = 0;
	char got[64];

	for (i = 0; i < 2000; i++) {
		/* Towards a point among the objects. */
		vec_set(&perp, uniform(&seed, 0, 6), uniform(&seed, -1, 5),
		    uniform(&seed, -6, -2));
		vec_diff(&copy, &perp, &d);
		vec_unit(&d, &d);
		for (k = 0; k < m->nobj; k++) {
			object_t *obj = &m->objv[k];
			double t0 = obj->hits(&copy, &d, obj), t1;

			h0 = obj->hitloc;
			t1 = obj->hits(&m->cam->view_point, &d, obj);
			hits += t1 > 0;
			if (memcmp(&t0, &t1, sizeof(t0)) != 0 ||
			    memcmp(&h0, &obj->hitloc, sizeof(h0)) != 0)
				differ++;
		}
	}
	snprintf(got, sizeof(got), "%d of %d tests (%d hits)", differ,
	    2000 * m->nobj, hits);
	check(differ == 0 && hits > 1000, "the viewpoint's constants give "
	    "the bits of the full test", got, "0 differ, over 1000 hits");
	model_free(m);
}

/* A crew job for test_crew: count the calls of each thread number. */
static void
count_job(void *arg, int k)
{
	int *calls = arg;

	calls[k]++;	/* each thread writes its own element */
}

/*
 * The crew (crew.c): every thread of a render runs the job once, with its
 * own number; no crew, or one thread, is the caller alone.
 */
void
test_crew(void)
{
	int calls[4] = {0, 0, 0, 0}, k, ok = 1;
	crew_t *c = crew_start(3, 1);
	char got[64];

	crew_run(c, count_job, calls);
	for (k = 0; k < 4; k++)
		ok &= calls[k] == (k < 3);
	snprintf(got, sizeof(got), "%d %d %d %d (size %d)", calls[0],
	    calls[1], calls[2], calls[3], crew_size(c));
	check(ok && crew_size(c) == 3, "crew: three threads run the job once "
	    "each", got, "1 1 1 0 (size 3)");
	crew_stop(c);
	calls[0] = 0;
	c = crew_start(1, 1);
	crew_run(c, count_job, calls);
	check(c == NULL && calls[0] == 1 && crew_size(c) == 1, "crew: one "
	    "thread is the caller alone", c ? "a crew" : "none", "none");
	crew_stop(c);
}

/* What test_bvh counts of its rays. */
struct probe {
	int hits, missed, stored, culled;
};

/*
 * Try the ray from base along dir on obj, whose box is b: a hit must meet
 * the box, and a test skipped as storing nothing must store nothing.
 */
static void
probe_ray(model_t *m, object_t *obj, const box_t *b, vec_t *base, vec_t *dir,
    struct probe *p)
{
	if (stored_anyway(m, obj, base, dir, &p->culled))
		p->stored++;
	if (obj->hits(base, dir, obj) > 0) {
		p->hits++;
		if (!bvh_box_test(b, base, dir, HUGE_VAL))
			p->missed++;
	}
}

/*
 * A load for ray -l (model_load_file with linear) builds neither the
 * hierarchy nor the light buffers, which the linear scan never reads.
 */
static void
test_linear_load(void)
{
	const char *dirs[] = {"scenes", NULL};
	char err[ERR_LEN];
	model_t *lin = model_load_file("scenes/showcase.txt", "showcase",
	    dirs, SCENE_MIB, 1, NULL, err);
	model_t *all = model_load_file("scenes/showcase.txt", "showcase",
	    dirs, SCENE_MIB, 0, NULL, err);

	check(lin != NULL && all != NULL, "showcase loads both ways", err, "");
	if (lin == NULL || all == NULL) {
		model_free(lin);
		model_free(all);
		return;
	}
	check(lin->linear && lin->bvh == NULL && lin->viewbuf == NULL,
	    "a load for ray -l builds no hierarchy nor buffer", "built",
	    "none");
	check(!all->linear && all->bvh != NULL,
	    "a load for the hierarchy builds it", "none", "built");
	check(lin->nobj == all->nobj && lin->scan_cost == all->scan_cost,
	    "the linear load has the same objects", "other", "same");
	model_free(lin);
	model_free(all);
}

/*
 * The build's boxes: a join with an empty box leaves a box as it is, and
 * the surface area heuristic splits where bins between lie empty.  Eleven
 * spheres, four about x = 0 and seven about x = 100: the centres' 16 bins
 * along x hold them in the first and the last, and the split between the
 * two groups costs the least.  (A join that made the empty bins' boxes
 * infinite priced every split at infinity, and the build split at the
 * median, five and six, a box spanning both groups.)  The sphere at the
 * origin, where floats round least, tests the light buffers' balls.
 */
static void
test_bvh_split(void)
{
	box_t a = {{0, 1, 2}, {3, 4, 5}, 0}, e, kids[2];
	char text[4096];
	size_t len;
	model_t *m;
	int i, ok;

	box_empty(&e);
	box_join(&a, &e);
	check(a.lo.x == 0 && a.lo.y == 1 && a.lo.z == 2 && a.hi.x == 3 &&
	    a.hi.y == 4 && a.hi.z == 5, "box_join: an empty box leaves the "
	    "box as it is", "grown", "as it is");
	box_join(&e, &a);
	check(e.lo.x == 0 && e.lo.z == 2 && e.hi.x == 3 && e.hi.z == 5,
	    "box_join: into an empty box, the box", "other", "the box");
	len = (size_t)snprintf(text, sizeof(text), "camera c { pixeldim 4 4 "
	    "worlddim 8 6 viewpoint 4 3 5 } material d { ambient 1 1 1 } ");
	for (i = 0; i < 10; i++)
		len += (size_t)snprintf(text + len, sizeof(text) - len,
		    "sphere s%d { material d center %d %d -%d radius 0.1 } ", i,
		    i < 3 ? i : 100 + i, i % 4, 5 + i % 3);
	/* One at the origin, where a float's rounding is smallest. */
	snprintf(text + len, sizeof(text) - len, "sphere o { material d "
	    "center 0 0 0 radius 0.5 }");
	m = load(text);
	check(m && bvh_check(m) == 0, "bvh: the groups' hierarchy is sound, "
	    "the light buffers' balls too", "broken", "sound");
	ok = m && bvh_root_split(m, kids);
	check(ok && (kids[0].hi.x < 50) != (kids[1].hi.x < 50) &&
	    (kids[0].lo.x > 50) != (kids[1].lo.x > 50), "bvh: the heuristic "
	    "splits two groups apart across empty bins", "at the median",
	    "apart");
	model_free(m);
}

/*
 * A lopsided hierarchy: spheres a geometric row apart, so that each split
 * of the heuristic peels off the farthest few as a leaf beside a node, the
 * step of the walk that mixes a leaf's box with a node's children's.  The
 * walk finds what the linear scan finds there.  (Deeper than BVH_DEEP the
 * row does not go: below 1e-8 its centres are one float apart.)
 */
static void
test_bvh_lopsided(void)
{
	static char text[65536];
	size_t len;
	unsigned long seed = 777;
	vec_t base, dir, aim;
	double x, t1 = 0, t2 = 0;
	object_t *a, *b;
	model_t *m;
	int i, depth, same = 0, hits = 0;

	len = (size_t)snprintf(text, sizeof(text), "camera c { pixeldim 4 4 "
	    "worlddim 8 6 viewpoint 4 3 5 } material d { ambient 1 1 1 } ");
	for (i = 0, x = 1e5; i < 250; i++, x *= 0.5)
		len += (size_t)snprintf(text + len, sizeof(text) - len,
		    "sphere s%d { material d center %.6g 0 -1 radius 2e-6 } ",
		    i, x);
	m = load(text);
	depth = m ? bvh_depth(m) : 0;
	check(depth >= 10 && depth <= BVH_DEPTH, "bvh: a geometric row makes "
	    "a lopsided tree (a balanced one is 6 deep)", depth < 10 ?
	    "shallower" : "deeper than the stack holds", "10 or more");
	check(m && bvh_check(m) == 0, "bvh: the lopsided hierarchy is sound",
	    "broken", "sound");
	for (i = 0; m && i < 600; i++) {
		x = 1e5 * pow(0.5, (double)(i % 250));
		vec_set(&aim, x + uniform(&seed, -2e-6, 2e-6), uniform(&seed,
		    -2e-6, 2e-6), -1);
		vec_set(&base, i % 2 ? -10 : 2e5, uniform(&seed, -1, 1), 5);
		vec_diff(&base, &aim, &dir);
		vec_unit(&dir, &dir);
		a = bvh_closest(m, &base, &dir, NULL, &t1);
		m->linear = 1;	/* the course's scan, raytrace.c's */
		b = find_closest_object(m, &base, &dir, NULL, &t2);
		m->linear = 0;
		same += a == b && (a == NULL || t1 == t2);
		hits += b != NULL;
	}
	check(same == 600 && hits >= 100, "bvh: on the lopsided tree the walk finds the "
	    "linear scan's nearest", hits < 100 ? "too few hits" : "another",
	    "the same");
	model_free(m);
}

/*
 * The hierarchy: its build (every bounded object in exactly one leaf,
 * every box inside the one above it, the planes on the side), the box test
 * at edges and with zero direction components, and the boxes conservative:
 * whenever a hits function returns a hit, the ray meets the object's box.
 */
void
test_bvh(void)
{
	box_t b = {{0, 0, 0}, {1, 1, 1}, 0};
	vec_t base, dir, aim, to, centre[300];
	double radius[300];
	unsigned long seed = 12345;
	model_t *m;
	char text[65536];
	size_t len;
	struct probe p = {0, 0, 0, 0};
	int i, k;

	/* A million objects hold one object_t each, and a helper's copies. */
	check(sizeof(void *) != 8 || sizeof(object_t) <= 128, "object_t is at "
	    "most 128 bytes with 8-byte pointers", "more", "at most 128");
	test_linear_load();
	vec_set(&base, -1, 0.5, 0.5);
	vec_set(&dir, 1, 0, 0);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: along x, two "
	    "components zero", "miss", "hit");
	check(!bvh_box_test(&b, &base, &dir, 0.5), "box: beyond far",
	    "hit", "miss");
	vec_set(&dir, -0.0, -0.0, -1);
	vec_set(&base, 0.5, 0.5, 3);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: along -z, -0 "
	    "components", "miss", "hit");
	vec_set(&base, 1.5, 0.5, 3);
	check(!bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: parallel, "
	    "outside", "hit", "miss");
	vec_set(&base, 0.5, 0.5, -3);
	check(!bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: behind the "
	    "base", "hit", "miss");
	vec_set(&base, 0.25, 0.75, 0.5);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: base inside",
	    "miss", "hit");
	vec_set(&base, -1, -1, -1);
	vec_set(&dir, 1, 1, 1);
	vec_unit(&dir, &dir);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: through a corner",
	    "miss", "hit");
	vec_set(&base, -1, 0, 2);
	vec_set(&dir, 1, 0, -1);
	vec_unit(&dir, &dir);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: through an edge",
	    "miss", "hit");

	/*
	 * A scene of every bounded kind, ties and nests among the spheres,
	 * with pixels enough for its light buffers (LB_OBJECTS_PER_PIXEL).
	 */
	len = (size_t)snprintf(text, sizeof(text), "camera c { pixeldim 40 20 "
	    "worlddim 8 6 viewpoint 4 3 5 } material d { ambient 1 "
	    "1 1 } plane p { material d normal 0 1 0 point 0 0 0 } "
	    "fplane f { material d normal 0 0.3 1 point 1 1 -6 xdir 1 0 0 "
	    "dimensions 2 1.5 } triangle t { material d vertex1 0 0 -5 "
	    "vertex2 3 0 -6 vertex3 1 3 -7 } revsurf r { material d surfer 2 "
	    "base 6 0 -5 direction 0 1 0.2 height 3 } revsurf c { material d "
	    "surfer 1 base 2 0 -9 direction 0 1 0 height 6 } ");
	for (i = 0; i < 300; i++) {
		vec_set(&centre[i], floor(uniform(&seed, 0, 8) * 1000) / 1000,
		    floor(uniform(&seed, -1, 6) * 1000) / 1000,
		    floor(uniform(&seed, -10, -0.5) * 1000) / 1000);
		radius[i] = floor(uniform(&seed, 0.01, 1.2) * 1000) / 1000 + 0.001;
		len += (size_t)snprintf(text + len, sizeof(text) - len,
		    "sphere s%d { material d center %.3f %.3f %.3f radius "
		    "%.3f } ", i, centre[i].x, centre[i].y, centre[i].z,
		    radius[i]);
	}
	len += (size_t)snprintf(text + len, sizeof(text) - len, "sphere twin "
	    "{ material d center 4 3 -5 radius 1 } sphere twin2 { material d "
	    "center 4 3 -5 radius 1 } sphere big { material d center 4 3 -5 "
	    "radius 9 }");
	m = load(text);
	check(bvh_check(m) == 0, "bvh: each bounded object in one leaf, boxes "
	    "nested, planes on the side", "broken", "sound");
	/*
	 * Rays from random bases at random points of each object, and some
	 * aimed past a sphere's rim (grazing): a hit always meets the box.
	 */
	for (k = 0; k < m->nobj; k++) {
		object_t *obj = &m->objv[k];

		if (obj->kind->bounds == NULL)
			continue;
		obj->kind->bounds(obj, bvh_reach(m->bvh), &b);
		for (i = 0; i < 400; i++) {
			vec_set(&base, uniform(&seed, -3, 11), uniform(&seed,
			    -3, 9), uniform(&seed, -12, 6));
			vec_set(&aim, uniform(&seed, b.lo.x, b.hi.x),
			    uniform(&seed, b.lo.y, b.hi.y), uniform(&seed,
			    b.lo.z, b.hi.z));
			if (i % 4 == 0)
				aim.x = i % 8 ? b.hi.x : b.lo.x;
			vec_diff(&base, &aim, &to);
			vec_unit(&to, &dir);
			if (i % 2)
				dir.y = -dir.y;	/* rays that miss too */
			probe_ray(m, obj, &b, &base, &dir, &p);
		}
	}
	check(p.culled > 1000 && p.stored == 0, "bvh: a test skipped as "
	    "storing nothing stores nothing", p.stored ? "it stored" :
	    "too few skipped", "none stored");
	check(p.hits > 1000 && p.missed == 0, "bvh: every hit meets its "
	    "object's box", p.missed ? "a box missed" : "too few hits",
	    "none missed");
	/*
	 * Grazing rays, across each axis just inside the rim of each sphere
	 * (from the scene's own numbers, not its box): they meet the sphere
	 * where its box is tightest.
	 */
	memset(&p, 0, sizeof(p));
	for (k = 0; k < 300; k++) {
		object_t *obj = &m->objv[5 + k];
		double *a;

		obj->kind->bounds(obj, bvh_reach(m->bvh), &b);
		for (i = 0; i < 36; i++) {
			int axis = i % 3, across = (axis + 1 + i / 18) % 3;
			double s = (i / 3 % 2 ? -1 : 1) * (1 - pow(10, -(4 +
			    2 * (i / 6 % 3))));

			aim = centre[k];
			a = axis == 0 ? &aim.x : axis == 1 ? &aim.y : &aim.z;
			*a += s * radius[k];
			vec_set(&dir, across == 0, across == 1, across == 2);
			vec_scale(-30, &dir, &to);
			vec_sum(&aim, &to, &base);
			probe_ray(m, obj, &b, &base, &dir, &p);
		}
	}
	check(p.hits > 500 && p.missed == 0, "bvh: every grazing hit meets its "
	    "object's box", p.missed ? "a box missed" : "too few hits",
	    "none missed");
	check(p.stored == 0, "bvh: no grazing test skipped as storing nothing "
	    "stores", "it stored", "none stored");
	check(bvh_bytes(m->bvh) + lightbuf_bytes(m->viewbuf) <= 100 *
	    (size_t)m->nobj, "bvh: at most 100 bytes per object, the "
	    "viewpoint's buffer included", "more", "at most 100");
	model_free(m);
	test_bvh_split();
	test_bvh_lopsided();
}

/* Is object obj in the lists? */
static int
listed(const lb_lists_t *lists, int obj)
{
	int k, i;

	for (k = 0; k <= LB_LEVELS; k++)
		for (i = 0; i < lists->n[k]; i++)
			if (lists->list[k][i] == obj)
				return 1;
	return 0;
}

/* How many entries the lists hold. */
static int
lists_length(const lb_lists_t *lists)
{
	int k, n = 0;

	for (k = 0; k <= LB_LEVELS; k++)
		n += lists->n[k];
	return n;
}

/*
 * Does every bounded object that the shadow ray from p to the light at
 * "at" may hit appear in the lists of its buffer lb for p?  Counts the hits checked and the lists'
 * lengths; 1 when one is left out.
 */
static int
shadow_left_out(model_t *m, const struct lightbuf_type *lb, const vec_t *at,
    const vec_t *p, const object_t *self, int *checked, long *length)
{
	lb_lists_t lists;
	vec_t to, ldir, base;
	double dist;
	int k, out = 0;

	vec_diff(p, at, &to);
	dist = vec_len(&to);
	vec_scale(1 / dist, &to, &ldir);
	if (lightbuf_lists(lb, p, &lists) < 0)
		return 0;
	*length += lists_length(&lists);
	for (k = 0; k < m->nobj; k++) {
		object_t *obj = &m->objv[k];
		double t;

		if (obj == self || obj->kind->bounds == NULL)
			continue;
		base = *p;
		t = obj->hits(&base, &ldir, obj);
		if (t > 0 && t < dist) {
			(*checked)++;
			if (!listed(&lists, k))
				out = 1;
		}
	}
	return out;
}

/*
 * Does every bounded object that the camera ray along dir may hit appear
 * in the lists of the viewpoint's buffer lb for dir?
 */
static int
camera_left_out(model_t *m, const struct lightbuf_type *lb, const vec_t *dir,
    int *checked, long *length)
{
	lb_lists_t lists;
	vec_t base = m->cam->view_point;
	int k, out = 0;

	if (lightbuf_ray_lists(lb, &base, dir, &lists) < 0)
		return 0;
	*length += lists_length(&lists);
	for (k = 0; k < m->nobj; k++) {
		object_t *obj = &m->objv[k];
		double t;

		if (obj->kind->bounds == NULL)
			continue;
		base = m->cam->view_point;
		t = obj->hits(&base, (vec_t *)dir, obj);
		if (t > 0) {
			(*checked)++;
			if (!listed(&lists, k))
				out = 1;
		}
	}
	return out;
}

/*
 * Check buffers made for the scene text's viewpoint and lights, whatever
 * the budget of lightbuf_build: every object a shadow ray may hit is in
 * the lists of its point, and every object a camera ray may hit in the
 * viewpoint's lists; the lists are short.  The rays are aimed at random
 * points of the objects, grazing their rims, along an axis and along an
 * edge of the cube; the shadow rays start at the camera rays' hits, and
 * at points on the cube's edges from the light.
 */
static void
check_buffers(const char *text, const char *what)
{
	unsigned long seed = 11;
	model_t *m = load(text);
	struct lightbuf_type *view, *lb[4];
	light_t *lt[4];
	link_t *l;
	vec_t p, aim, to, dir, base;
	int i, k, j, out = 0, checked = 0, rays = 0, nl = 0, made;
	long length = 0;
	size_t bytes;
	char name[100];

	view = bvh_light_buffer(m, &m->cam->view_point, SIZE_MAX, NULL);
	made = view != NULL;
	for (l = m->lights->head; l && nl < 4; l = l->next, nl++) {
		lt[nl] = l->item;
		lb[nl] = bvh_light_buffer(m, &lt[nl]->location, SIZE_MAX, NULL);
		made += lb[nl] != NULL;
	}
	snprintf(name, sizeof(name), "lightbuf, %s: the buffers are made",
	    what);
	check(made == nl + 1, name, "not all", "all");
	bytes = bvh_bytes(m->bvh) + lightbuf_bytes(m->viewbuf);
	for (l = m->lights->head; l; l = l->next)
		bytes += lightbuf_bytes(((light_t *)l->item)->buf);
	snprintf(name, sizeof(name), "lightbuf, %s: the scene's hierarchy and "
	    "buffers hold at most 100 bytes per object", what);
	check(bytes <= 100 * (size_t)m->nobj, name, "more", "at most 100");
	for (i = 0; i < 6000 && made == nl + 1; i++) {
		object_t *obj = &m->objv[(size_t)i % (size_t)m->nobj];
		box_t b;
		int hit;

		obj->kind->bounds(obj, bvh_reach(m->bvh), &b);
		vec_set(&aim, uniform(&seed, b.lo.x, b.hi.x), uniform(&seed,
		    b.lo.y, b.hi.y), uniform(&seed, b.lo.z, b.hi.z));
		if (i % 3 == 0)
			aim.x = i % 2 ? b.hi.x : b.lo.x;	/* the rim */
		vec_diff(&m->cam->view_point, &aim, &to);
		vec_unit(&to, &dir);
		if (i % 10 == 1)
			vec_set(&dir, 0, 0, -1);	/* along an axis */
		if (i % 10 == 2)
			vec_set(&dir, sqrt(0.5), -0.0, -sqrt(0.5)); /* an edge */
		rays++;
		out += camera_left_out(m, view, &dir, &checked, &length);
		base = m->cam->view_point;
		hit = obj->hits(&base, &dir, obj) > 0;
		p = hit ? obj->hitloc : aim;
		for (j = 0; j < nl; j++) {
			const vec_t *at = &lt[j]->location;

			rays++;
			out += shadow_left_out(m, lb[j], at, &p, hit ? obj :
			    NULL, &checked, &length);
			k = i % 4;
			vec_set(&aim, at->x + (k & 1 ? 3 : -3), at->y + 0.5 * k,
			    at->z + (k & 2 ? 3 : -3));
			rays++;
			out += shadow_left_out(m, lb[j], at, &aim, NULL,
			    &checked, &length);
		}
	}
	snprintf(name, sizeof(name), "lightbuf, %s: every object a ray may "
	    "hit is in its lists", what);
	check(out == 0 && checked > 5000, name, out ? "one left out" :
	    "too few hits", "none left out");
	snprintf(name, sizeof(name), "lightbuf, %s: the lists are short", what);
	check(length < (long)rays * m->nobj / 4, name, "long", "under a "
	    "quarter of the objects");
	lightbuf_free(view);
	for (j = 0; j < nl; j++)
		lightbuf_free(lb[j]);
	model_free(m);
}

/*
 * The light buffers (lightbuf.c), of a scene of every bounded kind and
 * 200 spheres, with lights in a sphere, on the diagonal of one (it spans
 * two faces of the cube), among the objects and far away.
 */
/*
 * The lists of the buffers a and b for points p about the scene: the
 * same objects in the same order, for every direction tried.
 */
static int
same_lists(const struct lightbuf_type *a, const struct lightbuf_type *b,
    unsigned long *seed)
{
	lb_lists_t la, lb;
	vec_t p;
	int i, k;

	if (lightbuf_bytes(a) != lightbuf_bytes(b))
		return 0;
	for (i = 0; i < 3000; i++) {
		vec_set(&p, uniform(seed, -60, 60), uniform(seed, -60, 60),
		    uniform(seed, -60, 60));
		if (lightbuf_lists(a, &p, &la) != lightbuf_lists(b, &p, &lb))
			return 0;
		for (k = 0; k <= LB_LEVELS; k++)
			if (la.n[k] != lb.n[k] || (la.n[k] > 0 &&
			    memcmp(la.list[k], lb.list[k], (size_t)la.n[k] *
			    sizeof(int32_t)) != 0))
				return 0;
	}
	return 1;
}

/*
 * The threads build the hierarchy and the light buffers of a scene of
 * many spheres (more than the parallel builds' thresholds) exactly as one
 * thread does: the same nodes in the same places, the same lists.
 */
static void
test_threaded_builds(void)
{
	enum { N = 70000 };
	size_t cap = (size_t)N * 90 + 1000, len;
	char *text = malloc(cap);
	unsigned long seed = 5;
	struct bvh_type *one;
	struct lightbuf_type *a[2], *b[2];
	const vec_t *at[2];
	crew_t *crew;
	model_t *m;
	int i;

	if (text == NULL)
		return;
	len = (size_t)snprintf(text, cap, "%s material d { diffuse 1 1 1 } "
	    "light l { location 3 9 4 emissivity 1 1 1 } ", CAM);
	for (i = 0; i < N; i++)
		len += (size_t)snprintf(text + len, cap - len, "sphere s%d { "
		    "material d center %.4f %.4f %.4f radius %.4f } ", i,
		    uniform(&seed, -6, 14), uniform(&seed, -6, 12),
		    uniform(&seed, -40, -2), uniform(&seed, 0.005, 0.08));
	m = load(text);
	free(text);
	crew = crew_start(2, 0);
	check(crew != NULL, "a crew of two threads starts", "none", "two");
	one = m->bvh;
	m->bvh = NULL;
	check(bvh_build(m, crew) == 0 && bvh_same(one, m->bvh) &&
	    bvh_check(m) == 0, "the threads' hierarchy is one thread's",
	    "other", "same");
	bvh_free(one);
	at[0] = &m->cam->view_point;
	at[1] = &((light_t *)m->lights->head->item)->location;
	for (i = 0; i < 2; i++) {
		a[i] = bvh_light_buffer(m, at[i], SIZE_MAX, NULL);
		b[i] = bvh_light_buffer(m, at[i], SIZE_MAX, crew);
		check(a[i] && b[i] && same_lists(a[i], b[i], &seed),
		    i ? "the threads' light buffer of a light is one thread's" :
		    "the threads' buffer of the viewpoint is one thread's",
		    "other", "same");
		lightbuf_free(a[i]);
		lightbuf_free(b[i]);
	}
	crew_stop(crew);
	model_free(m);
}

/*
 * The light buffers are made only where they pay: for a scene of more
 * bounded objects than 1.5 a pixel, none; for the same objects seen at
 * more pixels, the viewpoint's and the light's.
 */
static void
test_buffers_pay(void)
{
	static char text[20000];
	const char *dims[2] = {"20 10", "21 10"};
	unsigned long seed = 5;
	size_t len;
	model_t *m;
	int i, k, made[2];

	for (k = 0; k < 2; k++) {
		seed = 5;
		len = (size_t)snprintf(text, sizeof(text), "camera c { pixeldim "
		    "%s worlddim 8 6 viewpoint 4 3 5 } material d { ambient 1 1 "
		    "1 } light l { location 2 9 -4 emissivity 1 1 1 } ", dims[k]);
		for (i = 0; i < 301; i++)
			len += (size_t)snprintf(text + len, sizeof(text) - len,
			    "sphere s%d { material d center %.3f %.3f %.3f radius "
			    "0.1 } ", i, uniform(&seed, 0, 8), uniform(&seed, -1,
			    6), uniform(&seed, -10, -0.5));
		m = load(text);
		made[k] = (m->viewbuf != NULL) +
		    (((light_t *)m->lights->head->item)->buf != NULL);
		model_free(m);
	}
	check(made[0] == 0 && made[1] == 2, "lightbuf: 301 spheres have "
	    "buffers at 210 pixels, none at 200", made[0] ? "some at 200" :
	    "none at 210", "so");
}

void
test_lightbuf(void)
{
	static char text[40000];
	unsigned long seed = 7;
	size_t len;
	int i;

	len = (size_t)snprintf(text, sizeof(text), "camera c { pixeldim 20 10 "
	    "worlddim 8 6 viewpoint 4 3 5 } material d { ambient 1 1 1 } "
	    "fplane f { material d normal 0 0.3 1 point 1 1 -6 xdir 1 0 0 "
	    "dimensions 2 1.5 } triangle t { material d vertex1 0 0 -5 "
	    "vertex2 3 0 -6 vertex3 1 3 -7 } revsurf r { material d surfer 2 "
	    "base 6 0 -5 direction 0 1 0.2 height 3 } sphere shell { material "
	    "d center 2 4 -4 radius 0.7 } sphere diag { material d center 6 2 "
	    "-6 radius 0.8 } sphere big { material d center 4 3 -30 radius 12 "
	    "} ");
	for (i = 0; i < 200; i++)
		len += (size_t)snprintf(text + len, sizeof(text) - len, "sphere "
		    "s%d { material d center %.3f %.3f %.3f radius %.3f } ", i,
		    uniform(&seed, 0, 8), uniform(&seed, -1, 6),
		    uniform(&seed, -10, -0.5), uniform(&seed, 0.01, 0.6));
	snprintf(text + len, sizeof(text) - len, "light in { location 2 4 -4 "
	    "emissivity 1 1 1 } light edge { location 9 2 -3 emissivity 1 1 1 "
	    "} light among { location 4 2.5 -5 emissivity 1 1 1 } light far { "
	    "location 100 80 60 emissivity 1 1 1 }");
	check_buffers(text, "four lights");
	test_buffers_pay();
	test_threaded_builds();
}

/*
 * tests/unit --bvh-bytes scene.txt: the hierarchy's memory per object of
 * the scene (make bench prints it).
 */
int
bvh_bytes_of(const char *path)
{
	char err[ERR_LEN], *text;
	const char *dirs[2] = {".", NULL};
	model_t *m;
	link_t *l;
	size_t len, buffers;

	if (model_read_file(path, &text, &len, err) < 0 ||
	    (m = model_load(path, dirs, text, len, err)) == NULL) {
		fprintf(stderr, "unit: %s\n", err);
		return 1;
	}
	printf("%d objects, %zu bytes of hierarchy, %.1f bytes per object",
	    m->nobj, bvh_bytes(m->bvh), (double)bvh_bytes(m->bvh) / m->nobj);
	buffers = lightbuf_bytes(m->viewbuf);
	for (l = m->lights->head; l; l = l->next)
		buffers += lightbuf_bytes(((light_t *)l->item)->buf);
	printf("; light buffers %zu bytes, %.1f per object\n", buffers,
	    (double)buffers / m->nobj);
	model_free(m);
	free(text);
	return 0;
}
