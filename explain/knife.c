/*
 * explain/knife.c - knife edges: which pixels a rounding could change
 * (ray -k, and the last line of ray -p; docs/knife-edges.md).
 *
 * A pixel is a knife edge when a decision on its path was taken within
 * the error that the computation before it may carry.  The error is a
 * running forward bound, carried with the rays: every ray has a bound on
 * the error of its base (eb, a length) and of its unit direction (ed);
 * every hits function derives from them bounds on its distance, hit point
 * and normal (knife_err_t, per object), and tests each of its comparisons
 * against the bound of the value compared (knife_edge).  The lighting
 * carries the bounds on to the colour, and the quantisation tests the
 * pixel's colour against its bound (knife_quantise).
 *
 * Why a bound and not re-renders: a re-render finds the pixels that one
 * other arithmetic changes, a bound the pixels that any arithmetic within
 * it may change (a student's other order of the same expressions too), in
 * one pass.  The bounds are first-order (a product of two errors is left
 * out) and multiplied by KNIFE_SAFETY: every pixel where the x87 and the
 * double renders differ must be on the mask (tests/sec_knife.py).
 *
 * The work is done only when the mask is asked for: the tracer's hooks
 * test knife_on, a constant (ray.h): ray -k and ray -p run a second copy
 * of the renderer compiled with them (RAY_KNIFE, main.c), so that the
 * picture alone costs not one instruction more.
 */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/* The relative error of one rounding to double, with room: the unit E. */
#define E	DBL_EPSILON
/* The error of a camera ray's unit direction (its pixel's few operations). */
#define KNIFE_CAMERA	(16 * E)

/* Each thread's knife state (knife_begin), for the hits functions. */
static pthread_key_t knife_key;
static pthread_once_t knife_once = PTHREAD_ONCE_INIT;

/* Make the key of the threads' states. */
static void
knife_key_make(void)
{
	if (pthread_key_create(&knife_key, NULL) != 0)
		abort();	/* only at the first mask of the process */
}

/*
 * Make the calling thread's knife state for the tracer m, whose scene
 * reaches reach (the size of the region the hierarchy serves, or of the
 * scene); -1 when out of memory.
 */
int
knife_begin(model_t *m)
{
	knife_t *k;

	pthread_once(&knife_once, knife_key_make);
	k = calloc(1, sizeof(*k));
	if (k == NULL)
		return -1;
	k->obj = calloc((size_t)m->nobj + 1, sizeof(*k->obj));
	if (k->obj == NULL) {
		free(k);
		return -1;
	}
	k->reach = m->bvh ? bvh_reach(m->bvh) : 0;
	k->box = m->bvh ? bvh_bounds(m->bvh) : NULL;
	k->view = m->cam->view_point;
	m->st.knife = k;
	knife_bind(m);
	return 0;
}

/* Give the calling thread the tracer m's knife state (none: nothing). */
void
knife_bind(model_t *m)
{
	if (m->st.knife)
		pthread_setspecific(knife_key, m->st.knife);
}

/* Free the tracer m's knife state; none is fine. */
void
knife_end(model_t *m)
{
	if (m->st.knife == NULL)
		return;
	pthread_setspecific(knife_key, NULL);
	free(m->st.knife->obj);
	free(m->st.knife);
	m->st.knife = NULL;
}

/* The calling thread's knife state, or NULL (no mask is made). */
knife_t *
knife_here(void)
{
	return knife_on ? pthread_getspecific(knife_key) : NULL;
}

/*
 * The decision what, on the value margin that may be off by bound: the
 * pixel is a knife edge when the margin lies within the bound (a NaN
 * margin decides the same in every arithmetic; a NaN bound knows nothing).
 */
void
knife_edge(knife_t *k, const char *what, double margin, double bound)
{
	bound *= KNIFE_SAFETY;
	if (isnan(margin) || fabs(margin) > bound)
		return;
	if (k->marked++)
		return;
	k->why = what;
	k->margin = margin;
	k->bound = bound;
}

/*
 * The truncation of x, off by bound, to an integer in lo..hi (an integer
 * outside them, where clamping makes both sides the same, decides
 * nothing).
 */
void
knife_trunc(knife_t *k, const char *what, double x, double bound, double lo,
    double hi)
{
	double n = floor(x + 0.5);

	if (n < lo || n > hi)
		return;
	knife_edge(k, what, x - n, bound);
}

/* The largest of |x|, |y|, |z|. */
double
knife_mag(const vec_t *v)
{
	return fmax(fabs(v->x), fmax(fabs(v->y), fabs(v->z)));
}

static double knife_far(const box_t *b, const vec_t *p);

/* Begin a pixel: no decision yet, and the camera ray's errors. */
void
knife_pixel(knife_t *k)
{
	k->marked = 0;
	k->why = NULL;
	k->epix = 0;
	knife_camera(k);
}

/* Begin a camera ray (a sample of the pixel): its base is exact. */
void
knife_camera(knife_t *k)
{
	k->w = 1;
	k->etd = 0;
	k->from = NULL;
	knife_ray(k, &k->view, 0, KNIFE_CAMERA);
}

/*
 * The next ray's errors.  A base or direction off by more than the boxes
 * of the hierarchy were widened for (box_slack) could find objects the
 * hierarchy does not offer it: the pixel is then a knife edge outright.
 */
void
knife_ray(knife_t *k, const vec_t *base, double eb, double ed)
{
	k->eb = eb;
	k->ed = ed;
	if (k->box && !(eb + ed * knife_far(k->box, base) <= KNIFE_SLACK *
	    k->reach))
		knife_edge(k, "the ray's error outgrew the hierarchy's slack",
		    0, 1);
}

/* How far from p the farthest point of the box b lies (a bound). */
static double
knife_far(const box_t *b, const vec_t *p)
{
	vec_t d;

	d.x = fmax(fabs(p->x - b->lo.x), fabs(p->x - b->hi.x));
	d.y = fmax(fabs(p->y - b->lo.y), fabs(p->y - b->hi.y));
	d.z = fmax(fabs(p->z - b->lo.z), fabs(p->z - b->hi.z));
	return sqrt(vec_dot(&d, &d));
}

/* The errors of obj's last hit: distance et, point eh, normal en. */
void
knife_hit(knife_t *k, const object_t *obj, double et, double eh, double en)
{
	knife_err_t *e = &k->obj[obj->index];

	e->t = et;
	e->h = eh;
	e->n = en;
	k->eh = eh;
	if (k->box && !(et <= KNIFE_SLACK * k->reach))
		knife_edge(k, "a hit's error outgrew the hierarchy's slack",
		    0, 1);
}

/*
 * The error of the point base + t dir (|dir| = 1) whose distance t is off
 * by et, for the ray being traced.
 */
double
knife_point(const knife_t *k, const vec_t *h, double t, double et)
{
	return k->eb + fabs(t) * k->ed + et + 2 * E * (knife_mag(h) + fabs(t));
}

/*
 * A hit at t (or a miss, t <= 0) of obj against the nearest so far, near
 * at t0 (NULL: none): when both are hits within their errors of each other
 * the nearer is the arithmetic's choice.
 */
void
knife_nearer(knife_t *k, const object_t *obj, double t, const object_t *near,
    double t0)
{
	if (!(t > 0))
		return;
	knife_edge(k, "a hit at the ray's base", t, k->obj[obj->index].t);
	if (near)
		knife_edge(k, "two objects at the same distance", t - t0,
		    k->obj[obj->index].t + k->obj[near->index].t);
}

/*
 * The rounding of the pixel's colour pix by the quantisation rule q: a
 * channel whose scaled value lies within its error of an integer that
 * changes the byte.
 */
void
knife_quantise(knife_t *k, const drgb_t *pix, quant_t q)
{
	double c[3] = {pix->x, pix->y, pix->z}, s = 255, off = 0;
	int i;

	if (q == QUANT_TRUNC256)
		s = 256;
	if (q == QUANT_ROUND255)
		off = 0.5;
	for (i = 0; i < 3; i++) {
		double x = s * c[i] + off;

		knife_trunc(k, "the quantisation of the colour", x,
		    s * (k->epix + 4 * E * fabs(c[i])), 1, 255);
	}
}

/*
 * A ray has hit obj, the path's total distance now total_dist: keep what
 * the hit's rays change, and weigh the hit's own light, which is divided
 * by total_dist and, when obj lets light through, scaled by
 * 1 - transparency (raytrace.c).
 */
void
knife_enter(knife_t *k, const object_t *obj, double total_dist,
    knife_save_t *ks)
{
	double t = obj->mat->transparency;

	ks->eb = k->eb;
	ks->ed = k->ed;
	ks->from = k->from;
	ks->w = k->w;
	ks->etd = k->etd;
	k->etd += k->obj[obj->index].t + 2 * E * total_dist;
	ks->etd_hit = k->etd;
	k->w = ks->w * (t != 0 ? fabs(1 - t) : 1) / total_dist;
}

/* The error of the hit's light from that of the distance it is divided by. */
void
knife_scaled(knife_t *k, const drgb_t *unscaled, double total_dist)
{
	k->epix += k->w * knife_mag(unscaled) * (k->etd / total_dist + 8 * E);
}

/*
 * The state for a ray that leaves obj's hit point with the direction's
 * error ed, whose colour counts weight times as much as the hit's.
 */
void
knife_child(knife_t *k, const object_t *obj, const knife_save_t *ks,
    double weight, double ed)
{
	k->w = ks->w * fabs(weight);
	k->etd = ks->etd_hit;
	k->from = obj;
	knife_ray(k, &obj->hitloc, k->obj[obj->index].h, ed);
}

/*
 * The state for the mirror ray that leaves obj's hit point: a reflection
 * keeps the size of its direction's error, and the normal's error adds
 * (four times: d - 2 (d.n) n); its colour counts the specular's largest
 * channel times the hit's.
 */
void
knife_reflect(knife_t *k, const object_t *obj, const knife_save_t *ks)
{
	knife_child(k, obj, ks, knife_mag(&obj->mat->specular), ks->ed +
	    4 * k->obj[obj->index].n + 8 * E);
}

/*
 * The end of a pixel of the given samples whose colour is pix: the error
 * of the colour is that of the samples' sum, divided as the sum is; then
 * the test of its quantisation by the rule q.
 */
void
knife_pixel_done(knife_t *k, int samples, const drgb_t *pix, quant_t q)
{
	if (samples > 1)
		k->epix /= samples;
	knife_quantise(k, pix, q);
}

/* Put back the state of the ray that hit. */
void
knife_leave(knife_t *k, const knife_save_t *ks)
{
	k->eb = ks->eb;
	k->ed = ks->ed;
	k->from = ks->from;
	k->w = ks->w;
	k->etd = ks->etd;
}
