/*
 * object.c - what every object kind shares: making it, the default
 * material getters, the head of its dump, freeing it.
 */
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

/*
 * Make an object of the given kind with material a->material and private
 * data priv (a malloc'd block, NULL when that failed), and append it to the
 * model.  Returns -1, with priv freed and the error recorded, when out of
 * memory.
 */
int
object_add(model_t *m, const char *name, const object_kind_t *kind,
    attrs_t *a, void *priv, scan_t *s)
{
	object_t *obj = priv ? calloc(1, sizeof(*obj)) : NULL;

	if (obj == NULL || list_add(m->objs, obj) < 0) {
		free(obj);
		free(priv);
		return scan_error(s, a->endline, "out of memory");
	}
	snprintf(obj->name, sizeof(obj->name), "%s", name);
	obj->type = kind->type;
	obj->hits = kind->hits;
	obj->dumper = kind->dumper;
	obj->getamb = kind->getamb ? kind->getamb : default_getamb;
	obj->getdiff = kind->getdiff ? kind->getdiff : default_getdiff;
	obj->mat = a->material;
	obj->priv = priv;
	obj->cost = kind->cost;
	obj->bounds = kind->bounds;
	obj->planar = kind->planar;
	obj->misses = kind->misses;
	obj->rejects = kind->rejects;
	obj->view = kind->view;
	obj->normal_due = NULL;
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
		obj->normal_due(obj);
		obj->normal_due = NULL;
	}
	return &obj->normal;
}

/* Print the first lines of an object's dump: its type, name and material. */
void
object_dump_head(FILE *out, object_t *obj)
{
	dump_head(out, obj->type, obj->name);
	dump_head(out, "material", obj->mat->name);
}

/* Free an object (a list_free callback). */
void
object_free(void *item)
{
	object_t *obj = item;

	free(obj->priv);
	free(obj);
}
