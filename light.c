/*
 * light.c - point lights and the lighting of a hit point: diffuse light,
 * shadows (also through transparent occluders) and glints.  Spotlights and
 * projectors are lights with a visibility test of their own (spotlight.c,
 * projector.c).
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/* Print a light's location and emissivity in the log's layout. */
void
light_dump_head(FILE *out, light_t *lt)
{
	dump_head(out, "light", lt->name);
	dump_vec(out, "location", &lt->location);
	dump_vec(out, "emissivity", &lt->emissivity);
}

/* Print a point light. */
static void
light_dump(FILE *out, light_t *lt)
{
	light_dump_head(out, lt);
	fprintf(out, "\n");
}

/*
 * Make a light with the given private data (a malloc'd block or NULL) and
 * append it to the model; NULL, with priv freed, when out of memory.
 */
light_t *
light_add(model_t *m, const char *name, attrs_t *a, void *priv, scan_t *s)
{
	light_t *lt = calloc(1, sizeof(*lt));

	if (lt == NULL || list_add(m->lights, lt) < 0) {
		free(lt);
		free(priv);
		scan_error(s, a->endline, "out of memory");
		return NULL;
	}
	snprintf(lt->name, sizeof(lt->name), "%s", name);
	lt->index = m->lights->count - 1;
	lt->location = a->v[A_LOCATION];
	lt->emissivity = a->v[A_EMISSIVITY];
	lt->priv = priv;
	lt->dumper = light_dump;
	return lt;
}

/* Make a point light entity. */
static int
light_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	return light_add(m, name, a, NULL, s) ? 0 : -1;
}

const entity_t light_entity = {
	.keyword = "light",
	.allowed = ATTR(A_LOCATION) | ATTR(A_EMISSIVITY),
	.required = ATTR(A_LOCATION) | ATTR(A_EMISSIVITY),
	.make = light_make,
};

/* Free a light (a list_free callback). */
void
light_free(void *item)
{
	light_t *lt = item;

	free(lt->priv);
	lightbuf_free(lt->buf);
	free(lt);
}

/* The colour a transparent object tints light with: diffuse / its largest channel. */
void
object_tint(object_t *obj, drgb_t *tint)
{
	double m;

	obj->getdiff(obj, tint);
	m = max3(tint);
	if (m <= 0)
		vec_set(tint, 0, 0, 0);
	else
		vec_scale(1 / (ext_t)m, tint, tint);
}

/*
 * The nearest object from start along ldir, as find_closest_object finds
 * it; or, where nothing in the scene is transparent and the hierarchy is
 * used (more than LINEAR_OBJECTS objects), any object nearer than
 * remaining: every such object shadows, so the answer is the same and the
 * search stops at the first (through the light's buffer, when it has one).
 */
static object_t *
find_occluder(model_t *m, light_t *lt, vec_t *start, vec_t *ldir,
    object_t *skip, double remaining, double *close)
{
	if (!m->linear && !m->has_transparent && m->nobj > LINEAR_OBJECTS &&
	    !knife_on && bvh_covers(m->bvh, start))
		return bvh_any(m, lt->buf, start, ldir, skip, remaining, close);
	/*
	 * The trace of a pixel tells of the nearest, even beyond the light;
	 * the knife edges need it, to tell whether it lies at the light.
	 */
	return find_nearer_object(m, start, ldir, skip, m->st.log ||
	    knife_on ? HUGE_VAL : remaining, close);
}

/*
 * The error bounds of a light's geometry at a hit point (knife edges,
 * explain/knife.c): of the hit point and normal, of the unit direction to
 * the light, of the distance to divide by and of the cosine.
 */
struct knife_light {
	double eh, en, el, edist, ecos;
};

/* Fill *kl for the light at dist from obj's hit point (k: its state). */
static void
knife_light_make(const knife_t *k, const object_t *obj, double dist,
    struct knife_light *kl)
{
	const knife_err_t *e = &k->obj[obj->index];

	kl->eh = e->h;
	kl->en = e->n;
	kl->el = e->h / dist + 4 * DBL_EPSILON;
	kl->edist = e->h + 2 * DBL_EPSILON * dist;
	kl->ecos = kl->el + kl->en + 4 * DBL_EPSILON;
}

/*
 * Follow the shadow ray from hit towards the light through transparent
 * occluders.  Returns 0 when an opaque object shadows the point, or when
 * more than MAX_DEPTH transparent ones do: two transparent surfaces in the
 * same place hand the ray to each other for ever, as the hit point need
 * not move.  Otherwise *emiss is the light that arrives and *dist the
 * distance to divide by.
 */
static int
shadow(model_t *m, light_t *lt, object_t *obj, vec_t *hit, vec_t *ldir,
    drgb_t *emiss, double *dist, struct knife_light *kl)
{
	vec_t *start = hit, to_light;
	object_t *skip = obj, *occ;
	double close, remaining = *dist, erem = kl ? kl->edist : 0;
	drgb_t tint;
	int depth;

	for (depth = 0; depth <= MAX_DEPTH; depth++) {
		if (kl)
			knife_ray(m->st.knife, start, depth ? m->st.knife->obj[
			    skip->index].h : kl->eh, kl->el);
		occ = find_occluder(m, lt, start, ldir, skip, remaining, &close);
		if (kl && occ)
			knife_edge(m->st.knife, "a shadow ray's end at the "
			    "light", close - remaining, erem +
			    m->st.knife->obj[occ->index].t);
		if (occ == NULL || close >= remaining) {
			if (m->st.log)
				pixtrace_shadow(m, start, ldir, remaining, occ,
				    close, SHADOW_LIT, emiss);
			return 1;
		}
		if (occ->mat->transparency == 0) {
			if (m->st.log)
				pixtrace_shadow(m, start, ldir, remaining, occ,
				    close, SHADOW_OPAQUE, emiss);
			return 0;
		}
		object_tint(occ, &tint);
		vec_scale(occ->mat->transparency, emiss, emiss);
		vec_mult(emiss, &tint, emiss);
		if (m->st.log)
			pixtrace_shadow(m, start, ldir, remaining, occ, close,
			    SHADOW_PASSED, emiss);
		start = &occ->hitloc;
		skip = occ;
		vec_diff(start, &lt->location, &to_light);
		remaining = vec_len(&to_light);
		if (kl)
			erem = m->st.knife->obj[occ->index].h +
			    2 * DBL_EPSILON * remaining;
		/* The reference program does this, and its images show it. */
		if (obj->kind->id == KIND_PLANE &&
		    occ->kind->id == KIND_SPHERE) {
			*dist = remaining;
			if (kl)
				kl->edist = erem;
			if (m->st.log)
				pixtrace_note(m, "a plane shadowed by a sphere: "
				    "the distance is the sphere's to the light,",
				    remaining);
		}
	}
	if (m->st.log)
		pixtrace_shadow(m, start, ldir, remaining, NULL, 0, SHADOW_CUT,
		    emiss);
	return 0;
}

/* Do a and b hold the same bits? */
static int
same_vec(const vec_t *a, const vec_t *b)
{
	return memcmp(a, b, sizeof(*a)) == 0;
}

/*
 * The glint's halfway direction at hit for a ray from base,
 * unit(unit(hit - base) + ldir).  unit(hit - base) is made again only for
 * another hit point or base than the last (m->st.view): the lights of a hit
 * point share it.
 */
static void
glint_dir(model_t *m, const vec_t *hit, const vec_t *base, const vec_t *ldir,
    vec_t *h)
{
	if (!m->st.view.valid || !same_vec(&m->st.view.hit, hit) ||
	    !same_vec(&m->st.view.base, base)) {
		m->st.view.hit = *hit;
		m->st.view.base = *base;
		vec_diff(hit, base, &m->st.view.dir);
		vec_unit(&m->st.view.dir, &m->st.view.dir);
		m->st.view.valid = 1;
	}
	vec_sum(&m->st.view.dir, ldir, h);
	vec_unit(h, h);
}

/* Is every coordinate of v no larger than DULL_COORD in size (and not NaN)? */
static int
vec_modest(const vec_t *v)
{
	return fabs(v->x) <= EXT(DULL_COORD) && fabs(v->y) <= EXT(DULL_COORD) &&
	    fabs(v->z) <= EXT(DULL_COORD);
}

/*
 * May obj's glints be left out where glint_is_zero says?  Not in ray -l,
 * the course's arithmetic step by step, nor in a pixel's trace (m->st.log),
 * which shows every glint.
 */
static int
glint_may_be_zero(const model_t *m, const object_t *obj)
{
	return obj->mat->dull && !m->linear && !m->st.log;
}

/*
 * Is the glint of a dull material (material.c) surely a zero, so that
 * adding it would leave each channel of the pixel as it is (or turn -0
 * into +0, the same byte)?  It is pow(h.n, shininess) 0 emiss, and h, made
 * from unit(hit - base) and the unit vector to the light, is at most 1.25
 * long (ray.h) when hit - base does not overflow: so it is when the
 * emissivity is finite and the normal at most DULL_NORMAL long.  (A light
 * direction that is not finite made the diffuse term NaN, and the pixel.)
 */
static int
glint_is_zero(const model_t *m, object_t *obj, const vec_t *hit,
    const vec_t *base, const drgb_t *emiss)
{
	const vec_t *n;

	if (!glint_may_be_zero(m, obj))
		return 0;
	n = object_normal(obj);
	return vec_modest(hit) && vec_modest(base) && isfinite(emiss->x) &&
	    isfinite(emiss->y) && isfinite(emiss->z) &&
	    vec_dot(n, n) <= DULL_NORMAL * DULL_NORMAL;
}

/*
 * The unit vector *ldir from hit to the light lt, the distance *dist (not
 * above 0: no direction) and the cosine n . ldir, as illuminate makes
 * them.
 */
static void
light_geometry(const light_t *lt, const vec_t *hit, const vec_t *n,
    vec_t *ldir, double *dist, double *cosine)
{
	vec_t to_light;

	vec_diff(hit, &lt->location, &to_light);
	*dist = vec_len(&to_light);
	*cosine = 0;
	if (!(*dist > 0)) {
		vec_set(ldir, 0, 0, 0);
		return;
	}
	vec_scale(1 / (ext_t)*dist, &to_light, ldir);	/* vec_unit, its length known */
	*cosine = vec_dot(ldir, n);
}

/*
 * Make the directions of the first LIGHTS_AHEAD lights from obj's hit
 * point, before any of them is traced: they do not depend on each other,
 * so the processor overlaps their square roots and divisions, which one
 * light's shadow rays would otherwise wait for before the next.  Not with
 * one light, or one object, whose shadow rays test nothing: then there is
 * nothing to overlap, and the copies only cost.
 * Nor in ray -l or a pixel's trace, which make each as the course does.
 */
void
lights_ahead(model_t *m, object_t *obj)
{
	const vec_t *n;
	link_t *l;
	int i;

	m->st.ahead.n = 0;
	if (m->linear || m->st.log || m->lights->count < 2 || m->nobj < 2)
		return;
	n = object_normal(obj);
	m->st.ahead.hit = obj->hitloc;
	m->st.ahead.normal = *n;
	for (i = 0, l = m->lights->head; l && i < LIGHTS_AHEAD; l = l->next,
	    i++) {
		struct light_dir *a = &m->st.ahead.dir[i];

		light_geometry(l->item, &m->st.ahead.hit, n, &a->ldir, &a->dist,
		    &a->cosine);
	}
	m->st.ahead.n = i;
}

/*
 * light_geometry, from what lights_ahead made when it was made from this
 * hit point and normal (a shadow ray through glass may test the object
 * again and move them).
 */
static void
light_dir(model_t *m, const light_t *lt, const vec_t *hit, const vec_t *n,
    vec_t *ldir, double *dist, double *cosine)
{
	const struct light_dir *a;

	if (lt->index < m->st.ahead.n && same_vec(&m->st.ahead.hit, hit) &&
	    same_vec(&m->st.ahead.normal, n)) {
		a = &m->st.ahead.dir[lt->index];
		*ldir = a->ldir;
		*dist = a->dist;
		*cosine = a->cosine;
		return;
	}
	light_geometry(lt, hit, n, ldir, dist, cosine);
}

static void knife_glint(model_t *m, const object_t *obj, const vec_t *hit,
    const vec_t *base, const vec_t *ldir, const vec_t *h, const vec_t *n,
    double spec, const drgb_t *emiss, const struct knife_light *kl);

/*
 * Add the light lt's contribution at the hit point of obj to *pix: the
 * diffuse term, and the glint when the material is shiny.  base is where
 * the ray came from; it is read only when the glint is computed
 * (docs/rules.md, "State the images depend on").
 * A light at the hit point, or nearer than a double can tell (the length
 * underflows to 0), adds nothing: the diffuse term divides by the distance.
 * A pixel's trace (m->st.log) is told each step.
 */
void
illuminate(model_t *m, light_t *lt, vec_t *base, object_t *obj, drgb_t *pix)
{
	vec_t *hit = &obj->hitloc, *n = object_normal(obj), ldir, h;
	vec_t hit0, base0;
	double dist, cosine, spec;
	drgb_t emiss, diff, term, glint;
	int shiny = obj->mat->shininess != 0, early;
	struct knife_light kls, *kl = NULL;

	light_dir(m, lt, hit, n, &ldir, &dist, &cosine);
	if (!(dist > 0)) {
		if (m->st.log)
			pixtrace_light(m, lt, dist, 0, LIGHT_AT_HIT);
		return;		/* the light is at the hit point, as doubles tell */
	}
	if (knife_on) {
		kl = &kls;
		knife_light_make(m->st.knife, obj, dist, kl);
		knife_edge(m->st.knife, "a light at the surface's horizon",
		    cosine, kl->ecos);
		m->st.knife->eh = kl->eh;
	}
	if (cosine <= 0) {
		if (m->st.log)
			pixtrace_light(m, lt, dist, cosine, LIGHT_BEHIND);
		return;
	}
	emiss = lt->emissivity;
	if (lt->visible && !lt->visible(lt, hit, &emiss)) {
		if (m->st.log)
			pixtrace_light(m, lt, dist, cosine, LIGHT_HIDDEN);
		return;
	}
	if (m->st.log)
		pixtrace_light(m, lt, dist, cosine, LIGHT_FACES);
	/*
	 * The glint's direction is computed before the shadow test, whose work
	 * it then overlaps, and kept only if the test left
	 * the hit point and the base as they were: the glint reads the base
	 * as the shadow test leaves it (docs/rules.md).
	 */
	early = shiny && !glint_may_be_zero(m, obj);
	if (early) {
		hit0 = *hit;
		base0 = *base;
		glint_dir(m, hit, base, &ldir, &h);
	}
	if (!shadow(m, lt, obj, hit, &ldir, &emiss, &dist, kl))
		return;
	if (!(dist > 0)) {
		if (m->st.log)
			pixtrace_note(m, "no light: the distance to divide by "
			    "is", dist);
		return;
	}
	obj->getdiff(obj, &diff);
	vec_mult(&diff, &emiss, &term);
	vec_scale((ext_t)cosine / dist, &term, &term);
	vec_sum(pix, &term, pix);
	if (kl)
		m->st.knife->epix += m->st.knife->w * (knife_mag(&diff) *
		    knife_mag(&emiss) * (kl->ecos + fabs(cosine) * (kl->edist /
		    dist + 8 * DBL_EPSILON)) / dist);
	if (!shiny || glint_is_zero(m, obj, hit, base, &emiss)) {
		if (m->st.log)
			pixtrace_lit(m, &diff, &emiss, dist, &term, NULL, 0,
			    pix);
		return;
	}
	if (!early || !same_vec(&hit0, hit) || !same_vec(&base0, base))
		glint_dir(m, hit, base, &ldir, &h);
	/* The shadow test may have tested obj again (through glass). */
	n = object_normal(obj);
	spec = pow(vec_dot(&h, n), obj->mat->shininess);
	vec_scale(spec, &obj->mat->specular, &glint);
	vec_mult(&emiss, &glint, &glint);
	vec_sum(pix, &glint, pix);
	if (kl)
		knife_glint(m, obj, hit, base, &ldir, &h, n, spec, &emiss, kl);
	if (m->st.log)
		pixtrace_lit(m, &diff, &emiss, dist, &term, &glint, spec, pix);
}

/*
 * The error of a glint pow(h.n, shininess) specular emiss, from the bounds
 * of the view direction unit(hit - base) (the base is the stored hit point
 * of the object the ray left, k->from, as the shadow rays may have left
 * it), of the light's direction and of the normal; h.n = 0 decides the
 * sign of pow's base.
 */
static void
knife_glint(model_t *m, const object_t *obj, const vec_t *hit,
    const vec_t *base, const vec_t *ldir, const vec_t *h, const vec_t *n,
    double spec, const drgb_t *emiss, const struct knife_light *kl)
{
	knife_t *k = m->st.knife;
	vec_t v, sum;
	double E = DBL_EPSILON, hn = vec_dot(h, n), s = obj->mat->shininess;
	double eb = k->from ? k->obj[k->from->index].h : 0, ev, eh, ehn, es, ls;

	vec_diff(base, hit, &v);
	ls = vec_len(&v);
	ev = ls > 0 ? (kl->eh + eb) / ls + 4 * E : HUGE_VAL;
	/* h = unit(view + ldir): the sum may nearly cancel. */
	vec_sum(&m->st.view.dir, ldir, &sum);
	ls = vec_len(&sum);
	eh = ls > 0 ? 2 * (ev + kl->el) / ls + 4 * E : HUGE_VAL;	/* no direction */
	ehn = eh + kl->en + 4 * E;
	knife_edge(k, "a glint's halfway vector at the horizon", hn, ehn);
	es = hn != 0 ? fabs(s * spec / hn) * ehn + 8 * E * fabs(spec) : 0;
	k->epix += k->w * es * knife_mag(&obj->mat->specular) *
	    knife_mag(emiss);
}
