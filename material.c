/*
 * material.c - materials: the reflectivities objects are made of.
 * Attributes not given are 0.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"

/* The bucket of model_t.mat_hash for a material's name (FNV-1a). */
static unsigned
name_bucket(const char *name)
{
	unsigned long h = 2166136261UL;

	for (; *name; name++)
		h = ((h ^ (unsigned char)*name) * 16777619UL) & 0xffffffffUL;
	return (unsigned)(h % MAT_HASH);
}

/* The material called name, or NULL. */
material_t *
material_find(model_t *m, const char *name)
{
	material_t *mat;

	for (mat = m->mat_hash[name_bucket(name)]; mat; mat = mat->next_same)
		if (same_word(mat->name, name))
			return mat;
	return NULL;
}

/*
 * May mat's glints be 0 (light.c, glint_is_zero)?  A glint is spec 0
 * emiss when the specular reflectivity is 0; spec = pow(h.n, shininess) is
 * finite for a bounded h.n when the shininess is a positive whole number
 * up to DULL_SHININESS (a negative h.n to a fraction is NaN).
 */
static int
material_dull(const material_t *mat)
{
	double s = mat->shininess;

	return mat->specular.x == 0 && mat->specular.y == 0 &&
	    mat->specular.z == 0 && s > 0 && s <= DULL_SHININESS &&
	    s == floor(s);
}

/* Make a material; two materials may not share a name. */
static int
material_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	material_t *mat;

	if (material_find(m, name))
		return scan_error(s, a->startline, "material '%s' is defined "
		    "twice", name);
	mat = calloc(1, sizeof(*mat));
	if (mat == NULL)
		return scan_error(s, a->endline, "out of memory");
	snprintf(mat->name, sizeof(mat->name), "%s", name);
	mat->ambient = a->v[A_AMBIENT];
	mat->diffuse = a->v[A_DIFFUSE];
	mat->specular = a->v[A_SPECULAR];
	mat->spec_values = a->count[A_SPECULAR] == 3 ? 3 : 1;
	mat->shininess = a->v[A_SHININESS].x;
	mat->transparency = a->v[A_TRANSPARENCY].x;
	mat->dull = material_dull(mat);
	if (list_add(m->mats, mat) < 0) {
		free(mat);
		return scan_error(s, a->endline, "out of memory");
	}
	mat->next_same = m->mat_hash[name_bucket(mat->name)];
	m->mat_hash[name_bucket(mat->name)] = mat;
	return 0;
}

const entity_t material_entity = {
	.keyword = "material",
	.allowed = ATTR(A_AMBIENT) | ATTR(A_DIFFUSE) | ATTR(A_SPECULAR) |
	    ATTR(A_SHININESS) | ATTR(A_TRANSPARENCY),
	.required = 0,
	.make = material_make,
};

/* Print the material in the log's layout. */
void
material_dump(FILE *out, material_t *mat)
{
	fprintf(out, "\n");
	dump_head(out, "material", mat->name);
	dump_vec(out, "ambient", &mat->ambient);
	dump_vec(out, "diffuse", &mat->diffuse);
	if (mat->spec_values == 3)
		dump_vec(out, "specular", &mat->specular);
	else
		dump_num(out, "specular", mat->specular.x);
	fprintf(out, "\n");
	dump_num(out, "shininess", mat->shininess);
	fprintf(out, "\n");
	dump_num(out, "transparency", mat->transparency);
	fprintf(out, "\n");
}
