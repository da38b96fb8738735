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
 * Make an object of the given type with material a->material and private
 * data priv (freed by release), and append it to the model.  Returns NULL,
 * with priv released and the error recorded, when out of memory.
 */
object_t *
object_add(model_t *m, const char *name, const char *type, attrs_t *a,
    void *priv, void (*release)(void *), scan_t *s)
{
	object_t *obj;

	if (priv == NULL) {
		scan_error(s, a->endline, "out of memory");
		return NULL;
	}
	obj = calloc(1, sizeof(*obj));
	if (obj == NULL || list_add(m->objs, obj) < 0) {
		free(obj);
		release(priv);
		scan_error(s, a->endline, "out of memory");
		return NULL;
	}
	snprintf(obj->name, sizeof(obj->name), "%s", name);
	obj->type = type;
	obj->mat = a->material;
	obj->priv = priv;
	obj->release = release;
	obj->cost = 1;
	obj->getamb = default_getamb;
	obj->getdiff = default_getdiff;
	return obj;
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

	if (obj->release)
		obj->release(obj->priv);
	free(obj);
}
