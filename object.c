/*
 * object.c - what every object kind shares: making it, the default
 * material getters, the head of its dump, a helper thread's copy of it.
 */
#include <assert.h>
#include <limits.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"

/* The ambient reflectivity of the object's material. */
static void
default_getamb(object_t *obj, drgb_t *value)
{
	*value = obj->mat->ambient;
}

/* The diffuse reflectivity of the object's material. */
static void
default_getdiff(object_t *obj, drgb_t *value)
{
	*value = obj->mat->diffuse;
}

/* The blocks that the objects' names (and pooled data) are kept in. */
#define NAME_POOL_BLOCK	65536

/* A block of names, or of pooled data; the model keeps the newest first. */
struct name_pool {
	struct name_pool *next;
	size_t used;
	char text[NAME_POOL_BLOCK];
};

/*
 * A copy of name (at most NAME_LEN characters) in the model's pool of
 * names, or NULL when out of memory.  The names never move: the objects
 * point at them.
 */
static const char *
pool_name(model_t *m, const char *name)
{
	size_t n = strlen(name) + 1;
	struct name_pool *p = m->names;
	char *at;

	if (p == NULL || p->used + n > NAME_POOL_BLOCK) {
		p = malloc(sizeof(*p));
		if (p == NULL)
			return NULL;
		p->next = m->names;
		p->used = 0;
		m->names = p;
	}
	at = p->text + p->used;
	memcpy(at, name, n);
	p->used += n;
	return at;
}

/*
 * size bytes of zeroes for an object's data, from the model's pool, or
 * NULL when out of memory (a kind whose table says pooled).  A struct's
 * alignment is a power of two that divides its size, and malloc's blocks
 * hold any type, so an offset that is a multiple of the largest power of
 * two dividing size (up to 16) suits it.
 */
void *
object_priv(model_t *m, size_t size)
{
	struct name_pool *p = m->privs;
	size_t align = size & (~size + 1), at;

	if (align > 16 || align == 0)
		align = 16;
	at = p ? (p->used + align - 1) / align * align : 0;
	if (size > NAME_POOL_BLOCK)
		return NULL;
	if (p == NULL || at + size > NAME_POOL_BLOCK) {
		p = malloc(sizeof(*p));
		if (p == NULL)
			return NULL;
		p->next = m->privs;
		m->privs = p;
		at = 0;
	}
	p->used = at + size;
	memset(p->text + at, 0, size);
	return p->text + at;
}

/* Free a chain of pool blocks. */
static void
pool_free(struct name_pool *p)
{
	struct name_pool *next;

	for (; p; p = next) {
		next = p->next;
		free(p);
	}
}

/* Free the model's pools: the names and the pooled kinds' data. */
void
object_names_free(model_t *m)
{
	pool_free(m->names);
	pool_free(m->privs);
	m->names = NULL;
	m->privs = NULL;
}

/*
 * A new zeroed slot at the end of m->objv, which grows by doubling (a
 * large block grows in place, mapped anew), or NULL when out of memory.
 * The objects are made in the array they are traced in: made one by one
 * and copied there, they would touch twice the pages, and on a virtual
 * machine each new page is a trip through the hypervisor.
 */
static object_t *
object_slot(model_t *m)
{
	object_t *bigger;
	size_t cap;

	if (m->nobj == m->objcap) {
		if (m->objcap > INT_MAX / 2)
			return NULL;
		cap = m->objcap ? 2 * (size_t)m->objcap : 16;
		if (cap > SIZE_MAX / sizeof(object_t))
			return NULL;
		bigger = realloc(m->objv, cap * sizeof(object_t));
		if (bigger == NULL)
			return NULL;
		m->objv = bigger;
		m->objcap = (int)cap;
	}
	memset(&m->objv[m->nobj], 0, sizeof(object_t));
	return &m->objv[m->nobj];
}

/*
 * Make an object of the given kind with material a->material and private
 * data priv (a malloc'd block, NULL when that failed), and append it to the
 * model's objects (m->objv, in file order).  Returns -1, with priv freed
 * and the error recorded, when out of memory.
 */
int
object_add(model_t *m, const char *name, const object_kind_t *kind,
    attrs_t *a, void *priv, scan_t *s)
{
	object_t *obj = priv ? object_slot(m) : NULL;
	const char *copy = obj ? pool_name(m, name) : NULL;

	if (copy == NULL) {
		if (!kind->pooled)
			free(priv);
		return scan_error(s, a->endline, "out of memory");
	}
	m->nobj++;
	obj->index = m->nobj - 1;
	obj->name = copy;
	obj->kind = kind;
	obj->type = kind->type;
	obj->hits = kind->hits;
	obj->dumper = kind->dumper;
	obj->getamb = kind->getamb ? kind->getamb : default_getamb;
	obj->getdiff = kind->getdiff ? kind->getdiff : default_getdiff;
	obj->mat = a->material;
	obj->priv = priv;
	return 0;
}

/*
 * The unit normal at obj's hit point.  A sphere's test leaves it due, to
 * be made here from the hit point: most tests are of objects whose normal
 * is never read (shadow rays, objects that are not the nearest), and the
 * normal is a function of the hit point alone, so it comes out as the
 * test would have made it.
 */
vec_t *
object_normal(object_t *obj)
{
	if (obj->normal_due) {
		obj->kind->normal(obj);
		obj->normal_due = 0;
	}
	return &obj->normal;
}

/* The bytes of an object that tracing a ray changes: live to normal. */
#define HIT_FIRST	offsetof(object_t, live)
#define HIT_END		(offsetof(object_t, normal) + sizeof(vec_t))

/*
 * Make the tracer t a helper thread's: a table of its copies of the
 * objects, and room for a copy of each, which the pages of memory are
 * given to only as the copies are made (a block this large is mapped
 * anew).  -1 when out of memory.
 */
int
object_own_begin(model_t *t)
{
	size_t n = t->nobj > 0 ? (size_t)t->nobj : 1;

	t->own = calloc(n, sizeof(*t->own));
	t->own_room = malloc(n * sizeof(object_t));
	t->own_used = 0;
	return t->own && t->own_room ? 0 : -1;
}

/*
 * A helper thread's copy of object i, made when its tracer t first tests
 * it: the threads share what they only read, the model's objects, and a
 * thread that meets a few of a million objects copies those few.  The
 * copy takes all but the hit state from the model's object, which the
 * calling thread is tracing: that writes only the hit state, and this
 * reads all but that.  The hit state starts zeroed: a pixel reads only
 * what its own rays wrote (the modes test renders with one thread and
 * two, which start different states).
 */
object_t *
object_adopt(model_t *t, int i)
{
	static const object_t zero;
	const char *from = (const char *)&t->objv[i];
	char *to;

	assert(t->own != NULL && t->own[i] == 0 && t->own_used < t->nobj);
	to = (char *)&t->own_room[t->own_used];
	memcpy(to, from, HIT_FIRST);
	memcpy(to + HIT_FIRST, (const char *)&zero + HIT_FIRST,
	    HIT_END - HIT_FIRST);
	memcpy(to + HIT_END, from + HIT_END, sizeof(object_t) - HIT_END);
	t->own[i] = ++t->own_used;
	return (object_t *)to;
}

/* Free a helper's copies (object_own_begin); a model without is fine. */
void
object_own_free(model_t *t)
{
	free(t->own);
	free(t->own_room);
	t->own = NULL;
	t->own_room = NULL;
}

/* Print the first lines of an object's dump: its type, name and material. */
void
object_dump_head(FILE *out, object_t *obj)
{
	dump_head(out, obj->type, obj->name);
	dump_head(out, "material", obj->mat->name);
}
