/*
 * raytrace.c - following a ray through the scene (docs/rules.md,
 * "Tracing a ray").
 */
#include <float.h>
#include <math.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "tracer.h"
#include "vector.h"

/*
 * May the test of object i be skipped, for a ray whose nearest hit so far
 * lies at limit?  Outside ray -l, when the quick test of cull.c says that
 * it would store nothing, or, for an object whose state is not read later
 * (not live: see bvh.c), that it would find no hit up to limit (which
 * includes the first).  The tests read what the threads share.
 */
static int
skippable(const model_t *m, int i, const vec_t *base, const vec_t *dir,
    double limit)
{
	const object_t *obj = &m->objv[i];
	const object_kind_t *k = obj->kind;

	if (m->linear || knife_on)
		return 0;	/* the knife edges need every test's decisions */
	if (!tracer_live(m, i) && k->rejects)
		return k->rejects(base, dir, obj, limit);
	return k->misses && k->misses(base, dir, obj);
}

/*
 * The object nearest to base along dir, skipping last_hit, with its
 * distance in *dist; NULL when nothing is hit.  Objects are tried in file
 * order and a later one must be strictly nearer to win.  The tests are
 * charged to m->st.work_left.  This linear scan is the course's, and the
 * executable specification (ray -l); the hierarchy of bvh.c finds the
 * same object and leaves the same state where it is read (see there).
 */
object_t *
find_closest_object(model_t *m, vec_t *base, vec_t *dir, object_t *last_hit,
    double *dist)
{
	return find_nearer_object(m, base, dir, last_hit, HUGE_VAL, dist);
}

/*
 * find_closest_object for a ray that only needs to know of hits nearer
 * than far (a shadow ray): when the nearest lies farther, another object
 * farther than far, or NULL, may be found in its place.
 */
object_t *
find_nearer_object(model_t *m, vec_t *base, vec_t *dir, object_t *last_hit,
    double far, double *dist)
{
	object_t *closest = NULL;
	double mindist = 0;
	int i;

	if (!m->linear && m->nobj > LINEAR_OBJECTS && bvh_covers(m->bvh, base))
		return bvh_closest(m, base, dir, last_hit, dist);
	for (i = 0; i < m->nobj; i++) {
		object_t *obj;
		double t;

		if (last_hit && last_hit->index == i)
			continue;
		m->st.work_left -= m->objv[i].kind->cost;
		if (skippable(m, i, base, dir, closest ? mindist : far))
			continue;
		obj = tracer_object(m, i);
		t = obj->hits(base, dir, obj);
		if (knife_on)
			knife_nearer(m->st.knife, obj, t, closest, mindist);
		if (t > 0 && (closest == NULL || t < mindist)) {
			closest = obj;
			mindist = t;
		}
	}
	*dist = mindist;
	return closest;
}

static void trace_hit(model_t *m, vec_t *base, vec_t *dir, drgb_t *pix,
    double total_dist, object_t *obj, double dist, int depth);

/*
 * ray_trace, with the depth of the recursion that MAX_DEPTH bounds; the
 * work of the whole camera ray is bounded by MAX_WORK (m->st.work_left): a
 * path's distance grows by every hit, but a hit may be as near as the
 * arithmetic allows, a transparent mirror spawns two rays at every hit,
 * and each ray costs a test of every object for itself and for the shadow
 * ray to every light.  A pixel's trace (m->st.log, pixtrace.c) is told every
 * step when it is set; the caller tells it the ray.
 */
static void
trace(model_t *m, vec_t *base, vec_t *dir, drgb_t *pix, double total_dist,
    object_t *last_hit, int depth)
{
	object_t *obj;
	double dist;

	if (total_dist > MAX_DIST || depth > MAX_DEPTH || m->st.work_left < 0) {
		if (m->st.log)
			pixtrace_cut(m, depth, total_dist);
		return;
	}
	obj = find_closest_object(m, base, dir, last_hit, &dist);
	if (obj == NULL) {
		if (m->st.log)
			pixtrace_nothing(m, depth);
		return;
	}
	trace_hit(m, base, dir, pix, total_dist, obj, dist, depth);
}

/* The rest of trace, once the ray has hit obj at dist. */
static void
trace_hit(model_t *m, vec_t *base, vec_t *dir, drgb_t *pix, double total_dist,
    object_t *obj, double dist, int depth)
{
	drgb_t thisray, through, tint, unscaled;
	vec_t refdir;
	double t;
	link_t *l;
	knife_t *k = KNIFE(m);
	knife_save_t ks;

	m->st.live[m->st.nlive++] = obj;	/* its hit point is read until we return */
	obj->live++;
	if (k)
		knife_enter(k, obj, total_dist + (ext_t)dist, &ks);
	obj->getamb(obj, &thisray);
	if (m->st.log)
		pixtrace_hit(m, depth, obj, dist, &thisray);
	lights_ahead(m, obj);
	for (l = m->lights->head; l; l = l->next)
		illuminate(m, l->item, base, obj, &thisray);
	total_dist += (ext_t)dist;
	if (m->st.log || k)
		unscaled = thisray;
	vec_scale(1 / (ext_t)total_dist, &thisray, &thisray);
	if (k)
		knife_scaled(k, &unscaled, total_dist);
	if (m->st.log)
		pixtrace_scaled(m, depth, &unscaled, total_dist, &thisray);
	t = obj->mat->transparency;
	if (t != 0) {
		vec_set(&through, 0, 0, 0);
		if (m->st.log)
			pixtrace_ray(m, depth + 1, "transmission", &obj->hitloc,
			    dir, total_dist);
		if (k)
			knife_child(k, obj, &ks, t, ks.ed);
		trace(m, &obj->hitloc, dir, &through, total_dist, obj,
		    depth + 1);
		object_tint(obj, &tint);
		vec_scale(t, &through, &through);
		vec_mult(&through, &tint, &through);
		vec_scale(1 - (ext_t)t, &thisray, &thisray);
		vec_sum(&through, &thisray, &thisray);
		if (m->st.log)
			pixtrace_mixed(m, depth, t, &tint, &thisray);
	}
	if (obj->mat->specular.x != 0 || obj->mat->specular.y != 0 ||
	    obj->mat->specular.z != 0) {
		drgb_t spec = {0, 0, 0};
		/* NaN after a revsurf's height rejection (docs/rules.md). */
		const vec_t *n = object_normal(obj);

		vec_reflect(n, dir, &refdir);
		if (m->st.log) {
			pixtrace_ray(m, depth + 1, "reflection", &obj->hitloc,
			    &refdir, total_dist);
			pixtrace_normal(m, depth + 1, obj, n);
		}
		if (k)
			knife_reflect(k, obj, &ks);
		trace(m, &obj->hitloc, &refdir, &spec, total_dist, obj,
		    depth + 1);
		vec_mult(&obj->mat->specular, &spec, &spec);
		vec_sum(&thisray, &spec, &thisray);
		if (m->st.log)
			pixtrace_reflected(m, depth, &obj->mat->specular,
			    &thisray);
	}
	vec_sum(pix, &thisray, pix);
	if (m->st.log)
		pixtrace_gives(m, depth, &thisray);
	if (k)
		knife_leave(k, &ks);
	obj->live--;
	m->st.nlive--;
}

/* The work budget of a camera ray (MAX_WORK, or more for a large scene). */
static long long
ray_budget(const model_t *m)
{
	if (m->ray_work > MAX_WORK / MAX_WORK_RAYS)
		return MAX_WORK_RAYS * m->ray_work;
	return MAX_WORK;
}

/*
 * Add to *pix the light that arrives at base from direction dir, after a
 * path of total_dist so far; last_hit is the object the ray leaves.  The
 * caller tells a pixel's trace (m->st.log) of the ray.
 */
void
ray_trace(model_t *m, vec_t *base, vec_t *dir, drgb_t *pix, double total_dist,
    object_t *last_hit)
{
	m->st.work_left = ray_budget(m);
	trace(m, base, dir, pix, total_dist, last_hit, 0);
}

/*
 * The first scans of n camera rays from base, all made before any of the
 * rays is traced (image.c), so that the processor overlaps them: for each,
 * the object found, its distance, and what the scan left in that object
 * (hit point, normal) and in the work budget.  A scan's answer depends on
 * the base and the direction alone, and the only state of its objects read
 * later is the nearest one's (nothing is live at a camera ray): so
 * ray_trace_first, which puts that state back, traces as ray_trace would.
 */
void
ray_first_hits(model_t *m, vec_t *base, const vec_t *dirs, int n,
    first_hit_t *hits)
{
	int i;

	for (i = 0; i < n; i++) {
		first_hit_t *h = &hits[i];
		vec_t dir = dirs[i];

		m->st.work_left = ray_budget(m);
		h->obj = find_closest_object(m, base, &dir, NULL, &h->dist);
		h->work_left = m->st.work_left;
		if (h->obj == NULL)
			continue;
		h->hitloc = h->obj->hitloc;
		h->normal = h->obj->normal;
		h->normal_due = h->obj->normal_due;
	}
}

/* ray_trace of a camera ray from base along dir whose first scan is *h. */
void
ray_trace_first(model_t *m, vec_t *base, vec_t *dir, drgb_t *pix,
    const first_hit_t *h)
{
	m->st.work_left = h->work_left;
	if (h->obj == NULL)
		return;
	h->obj->hitloc = h->hitloc;
	h->obj->normal = h->normal;
	h->obj->normal_due = h->normal_due;
	trace_hit(m, base, dir, pix, 0, h->obj, h->dist, 0);
}
