/*
 * model.c - loading a scene into a model, dumping it, freeing it.
 *
 * Every entity is read the same way: KEYWORD NAME { attributes } where an
 * attribute is a name followed by its values.  The table attrdefs says how
 * each attribute is written and checked; the table entities says which
 * kinds exist.  Each kind then makes itself from the attributes it was
 * given (sphere_make, plane_make, ...).  Adding an object kind means
 * writing its file and adding one line to entities[].
 */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/* How an attribute's values are written. */
enum shape {
	V_NUM,			/* one number */
	V_NUM2,			/* two numbers */
	V_VEC3,			/* three numbers */
	V_INT,			/* one whole number */
	V_INT2,			/* two whole numbers */
	V_SPEC,			/* one number, or three (the 2009 form) */
	V_MATERIAL,		/* the name of a material defined earlier */
	V_TEXTURE,		/* the name of a texture defined earlier */
	V_PATH			/* a file name */
};

/* What an attribute's values must satisfy. */
enum check {
	C_ANY,
	C_POSITIVE,		/* every number > 0 */
	C_NONNEG,		/* every number >= 0 */
	C_FRACTION,		/* 0 <= number <= 1 */
	C_NONZERO,		/* a direction: at least MIN_SIZE long */
	C_RANGE			/* lo <= number <= hi */
};

static const struct attrdef {
	const char *name;
	enum shape shape;
	enum check check;
	double lo, hi;
} attrdefs[A_COUNT] = {
	[A_PIXELDIM] = {"pixeldim", V_INT2, C_POSITIVE, 0, 0},
	[A_WORLDDIM] = {"worlddim", V_NUM2, C_POSITIVE, 0, 0},
	[A_VIEWPOINT] = {"viewpoint", V_VEC3, C_ANY, 0, 0},
	[A_AMBIENT] = {"ambient", V_VEC3, C_ANY, 0, 0},
	[A_DIFFUSE] = {"diffuse", V_VEC3, C_ANY, 0, 0},
	[A_SPECULAR] = {"specular", V_SPEC, C_ANY, 0, 0},
	[A_SHININESS] = {"shininess", V_NUM, C_NONNEG, 0, 0},
	[A_TRANSPARENCY] = {"transparency", V_NUM, C_FRACTION, 0, 0},
	[A_LOCATION] = {"location", V_VEC3, C_ANY, 0, 0},
	[A_EMISSIVITY] = {"emissivity", V_VEC3, C_ANY, 0, 0},
	[A_THETA] = {"theta", V_NUM, C_RANGE, 0, 180},
	[A_MATERIAL] = {"material", V_MATERIAL, C_ANY, 0, 0},
	[A_ALTMATERIAL] = {"altmaterial", V_MATERIAL, C_ANY, 0, 0},
	[A_TEXNAME] = {"texname", V_TEXTURE, C_ANY, 0, 0},
	[A_FILENAME] = {"filename", V_PATH, C_ANY, 0, 0},
	[A_MODE] = {"mode", V_INT, C_RANGE, 0, 1},
	[A_CENTER] = {"center", V_VEC3, C_ANY, 0, 0},
	[A_RADIUS] = {"radius", V_NUM, C_POSITIVE, 0, 0},
	[A_NORMAL] = {"normal", V_VEC3, C_NONZERO, 0, 0},
	[A_POINT] = {"point", V_VEC3, C_ANY, 0, 0},
	[A_XDIR] = {"xdir", V_VEC3, C_NONZERO, 0, 0},
	[A_DIMENSION] = {"dimension", V_NUM2, C_POSITIVE, 0, 0},
	[A_DIMENSIONS] = {"dimensions", V_NUM2, C_POSITIVE, 0, 0},
	[A_VERTEX1] = {"vertex1", V_VEC3, C_ANY, 0, 0},
	[A_VERTEX2] = {"vertex2", V_VEC3, C_ANY, 0, 0},
	[A_VERTEX3] = {"vertex3", V_VEC3, C_ANY, 0, 0},
	[A_SURFER] = {"surfer", V_INT, C_RANGE, 1, 3},
	[A_BASE] = {"base", V_VEC3, C_ANY, 0, 0},
	[A_DIRECTION] = {"direction", V_VEC3, C_NONZERO, 0, 0},
	[A_HEIGHT] = {"height", V_NUM, C_POSITIVE, 0, 0},
};

/* The entity kinds, in the order the usage message lists them. */
static const entity_t *const entities[] = {
	&camera_entity,
	&material_entity,
	&light_entity,
	&spotlight_entity,
	&projector_entity,
	&texture_entity,
	&sphere_entity,
	&plane_entity,
	&tplane_entity,
	&fplane_entity,
	&texplane_entity,
	&triangle_entity,
	&revsurf_entity,
};

#define NENTITIES (sizeof(entities) / sizeof(entities[0]))

/* Find the entity kind called word, or NULL. */
static const entity_t *
find_entity(const char *word)
{
	size_t i;

	for (i = 0; i < NENTITIES; i++)
		if (same_word(entities[i]->keyword, word))
			return entities[i];
	return NULL;
}

/* Find the attribute of kind e called word, or -1. */
static int
find_attr(const entity_t *e, const char *word)
{
	int i;

	for (i = 0; i < A_COUNT; i++)
		if ((e->allowed & ATTR(i)) && same_word(attrdefs[i].name, word))
			return i;
	return -1;
}

/* Append the names in a list to buf: "a, b, c". */
static void
list_names(char *buf, size_t size, const entity_t *e)
{
	size_t i;
	int n = 0;

	buf[0] = '\0';
	if (e == NULL) {
		for (i = 0; i < NENTITIES; i++) {
			if (n++)
				strncat(buf, ", ", size - strlen(buf) - 1);
			strncat(buf, entities[i]->keyword, size - strlen(buf) - 1);
		}
		return;
	}
	for (i = 0; i < A_COUNT; i++) {
		if (!(e->allowed & ATTR(i)))
			continue;
		if (n++)
			strncat(buf, ", ", size - strlen(buf) - 1);
		strncat(buf, attrdefs[i].name, size - strlen(buf) - 1);
	}
}

/*
 * Read one number after the attribute attr into *val.  It must be a whole
 * token, finite and no larger than MAX_COORD; whole says it must also be a
 * whole number.
 */
static int
read_number(scan_t *s, int attr, int whole, double *val)
{
	char q[ERR_LEN], *end;
	const char *name = attrdefs[attr].name;

	if (!scan_next(s) || s->toklen >= sizeof(s->tok) - 1)
		goto bad;
	errno = 0;
	*val = scan_strtod(s->tok, &end);
	/*
	 * The whole token (it is not empty), a NUL byte in it too, which
	 * stops the number.
	 */
	if (end != s->tok + s->toklen)
		goto bad;
	if (isnan(*val) || (isinf(*val) && errno != ERANGE))
		return scan_error(s, s->tokline, "expected a finite number "
		    "after '%s', found %s", name, scan_quote(s, q));
	if ((errno == ERANGE && fabs(*val) > 1) || fabs(*val) > MAX_COORD)
		return scan_error(s, s->tokline, "the number %s after '%s' is "
		    "out of range (the limit is %g)", scan_quote(s, q), name,
		    MAX_COORD);
	if (errno == ERANGE)
		*val = 0;	/* an underflow: as good as zero */
	if (whole && *val != floor(*val))
		return scan_error(s, s->tokline, "expected a whole number "
		    "after '%s', found %s", name, scan_quote(s, q));
	return 0;
bad:
	return scan_error(s, s->tokline, "expected %s after '%s', found %s",
	    whole ? "a whole number" : "a number", name, scan_quote(s, q));
}

/* Is the next token a number?  (The 2009 form "specular r g b".) */
static int
next_is_number(scan_t *s)
{
	char *end;
	int more = scan_next(s);

	scan_unget(s);
	if (!more)
		return 0;
	strtod(s->tok, &end);
	return end != s->tok && *end == '\0';
}

/* Check the values of attribute attr against its rule. */
static int
check_values(scan_t *s, int attr, attrs_t *a, int line)
{
	const struct attrdef *d = &attrdefs[attr];
	double v[3];
	int i, n = a->count[attr];

	v[0] = a->v[attr].x;
	v[1] = a->v[attr].y;
	v[2] = a->v[attr].z;
	for (i = 0; i < n; i++) {
		if (d->check == C_POSITIVE && !(v[i] > 0))
			return scan_error(s, line, "'%s' must be greater than 0, "
			    "found %g", d->name, v[i]);
		if (d->check == C_POSITIVE && v[i] < EXT(MIN_SIZE))
			return scan_error(s, line, "'%s' %g is too small (the "
			    "limit is %g)", d->name, v[i], MIN_SIZE);
		if (d->check == C_NONNEG && !(v[i] >= 0))
			return scan_error(s, line, "'%s' must not be negative, "
			    "found %g", d->name, v[i]);
		if (d->check == C_FRACTION && !(v[i] >= 0 && v[i] <= 1))
			return scan_error(s, line, "'%s' must be between 0 and "
			    "1, found %g", d->name, v[i]);
		if (d->check == C_RANGE && !(v[i] >= d->lo && v[i] <= d->hi))
			return scan_error(s, line, "'%s' must be between %g and "
			    "%g, found %g", d->name, d->lo, d->hi, v[i]);
	}
	if (d->check == C_NONZERO && v[0] == 0 && v[1] == 0 && v[2] == 0)
		return scan_error(s, line, "'%s' must not be the zero vector",
		    d->name);
	if (d->check == C_NONZERO && vec_len(&a->v[attr]) < EXT(MIN_SIZE))
		return scan_error(s, line, "'%s' is too short to give a "
		    "direction (its length must be at least %g)", d->name,
		    MIN_SIZE);
	return 0;
}

/* Read the name after attribute attr into buf (NAME_LEN + 1 bytes, or PATH_LEN + 1). */
static int
read_word(scan_t *s, int attr, char *buf, size_t size)
{
	char q[ERR_LEN];

	if (!scan_next(s) || s->tok[0] == '{' || s->tok[0] == '}')
		return scan_error(s, s->tokline, "expected a name after '%s', "
		    "found %s", attrdefs[attr].name, scan_quote(s, q));
	if (s->toklen >= size)
		return scan_error(s, s->tokline, "the name %s after '%s' is "
		    "longer than %d characters", scan_quote(s, q),
		    attrdefs[attr].name, (int)size - 1);
	if (strlen(s->tok) != s->toklen)
		return scan_error(s, s->tokline, "the name %s after '%s' "
		    "contains a NUL byte", scan_quote(s, q), attrdefs[attr].name);
	memcpy(buf, s->tok, s->toklen + 1);
	return 0;
}

/* Read the values of attribute attr into a. */
static int
read_values(model_t *m, scan_t *s, int attr, attrs_t *a)
{
	const struct attrdef *d = &attrdefs[attr];
	double v[3] = {0, 0, 0};
	char word[PATH_LEN + 1];
	material_t *mat;
	int i, n = 0, line = s->tokline;

	switch (d->shape) {
	case V_NUM: case V_INT: n = 1; break;
	case V_NUM2: case V_INT2: n = 2; break;
	case V_VEC3: n = 3; break;
	case V_SPEC: n = 1; break;
	case V_MATERIAL:
		if (read_word(s, attr, word, NAME_LEN + 1) < 0)
			return -1;
		mat = material_find(m, word);
		if (mat == NULL)
			return scan_error(s, s->tokline, "material '%s' is not "
			    "defined (a material must be defined before it is "
			    "used)", word);
		if (attr == A_MATERIAL)
			a->material = mat;
		else
			a->altmaterial = mat;
		return 0;
	case V_TEXTURE:
		if (read_word(s, attr, word, NAME_LEN + 1) < 0)
			return -1;
		a->texture = texture_find(m, word);
		if (a->texture == NULL)
			return scan_error(s, s->tokline, "texture '%s' is not "
			    "defined (a texture must be defined before it is "
			    "used)", word);
		return 0;
	case V_PATH:
		return read_word(s, attr, a->filename, sizeof(a->filename));
	}
	for (i = 0; i < n; i++)
		if (read_number(s, attr, d->shape == V_INT ||
		    d->shape == V_INT2, &v[i]) < 0)
			return -1;
	if (d->shape == V_SPEC && next_is_number(s)) {
		for (n = 1; n < 3; n++)
			if (read_number(s, attr, 0, &v[n]) < 0)
				return -1;
	}
	if (d->shape == V_SPEC && n == 1)
		v[1] = v[2] = v[0];
	vec_set(&a->v[attr], v[0], v[1], v[2]);
	a->count[attr] = n;
	return check_values(s, attr, a, line);
}

/* Read the attributes of one entity of kind e, up to its closing brace. */
static int
read_attrs(model_t *m, scan_t *s, const entity_t *e, const char *name,
    attrs_t *a)
{
	char q[ERR_LEN], names[ERR_LEN];
	int attr, i;

	memset(a, 0, sizeof(*a));
	for (;;) {
		if (!scan_next(s) || s->tok[0] == '{') {
			list_names(names, sizeof(names), e);
			return scan_error(s, s->tokline, "expected an attribute "
			    "of %s '%s' (%s) or '}', found %s", e->keyword,
			    name, names, scan_quote(s, q));
		}
		if (s->tok[0] == '}')
			break;
		attr = find_attr(e, s->tok);
		if (attr < 0) {
			list_names(names, sizeof(names), e);
			return scan_error(s, s->tokline, "expected an attribute "
			    "of %s '%s' (%s) or '}', found %s", e->keyword,
			    name, names, scan_quote(s, q));
		}
		if (a->seen & ATTR(attr))
			return scan_error(s, s->tokline, "'%s' is given twice "
			    "in %s '%s' (first on line %d)", attrdefs[attr].name,
			    e->keyword, name, a->line[attr]);
		a->seen |= ATTR(attr);
		a->line[attr] = s->tokline;
		if (read_values(m, s, attr, a) < 0)
			return -1;
	}
	a->endline = s->tokline;
	for (i = 0; i < A_COUNT; i++)
		if ((e->required & ATTR(i)) && !(a->seen & ATTR(i)))
			return scan_error(s, a->endline, "%s '%s' has no '%s'",
			    e->keyword, name, attrdefs[i].name);
	return 0;
}

/* Read one entity: KEYWORD NAME { attributes }. */
static int
read_entity(model_t *m, scan_t *s)
{
	char q[ERR_LEN], names[ERR_LEN], name[NAME_LEN + 1];
	const entity_t *e;
	attrs_t a;

	int line = s->tokline;

	e = find_entity(s->tok);
	if (e == NULL) {
		list_names(names, sizeof(names), NULL);
		return scan_error(s, s->tokline, "expected an entity (%s), "
		    "found %s", names, scan_quote(s, q));
	}
	if (!scan_next(s) || s->tok[0] == '{' || s->tok[0] == '}')
		return scan_error(s, s->tokline, "expected a name after '%s', "
		    "found %s", e->keyword, scan_quote(s, q));
	if (s->toklen > NAME_LEN)
		return scan_error(s, s->tokline, "the name %s is longer than "
		    "%d characters", scan_quote(s, q), NAME_LEN);
	if (strlen(s->tok) != s->toklen)
		return scan_error(s, s->tokline, "the name %s contains a NUL "
		    "byte", scan_quote(s, q));
	memcpy(name, s->tok, s->toklen + 1);
	if (!scan_next(s) || s->tok[0] != '{')
		return scan_error(s, s->tokline, "expected '{' after '%s %s', "
		    "found %s", e->keyword, name, scan_quote(s, q));
	if (read_attrs(m, s, e, name, &a) < 0)
		return -1;
	a.startline = line;
	return e->make(m, name, &a, s);
}

/* Make an empty model; NULL when out of memory. */
static model_t *
model_new(void)
{
	model_t *m = calloc(1, sizeof(*m));

	if (m == NULL)
		return NULL;
	m->mats = list_init();
	m->objs = list_init();
	m->lights = list_init();
	m->textures = list_init();
	if (!m->mats || !m->objs || !m->lights || !m->textures) {
		model_free(m);
		return NULL;
	}
	return m;
}

/*
 * Give the system back the memory the builds of the hierarchy and the
 * light buffers freed.  glibc serves blocks below its mmap threshold, which
 * freeing a large block raises to 32 MiB, from its heap, and keeps the
 * pages of those freed between blocks still in use: a million objects'
 * scratch leaves some 40 MB resident through the render, when the helper
 * threads' copies of the objects are made.  Elsewhere, nothing.
 */
static void
give_back(void)
{
#ifdef __GLIBC__
	malloc_trim(0);
#endif
}

/*
 * Put the loaded objects (m->objv, in file order) on the model's list of
 * objects, the course's, with their links in one block (two mallocs an
 * object cost 32 bytes), made after the hierarchy, whose build's boxes
 * are then given back: the peak of the load holds one or the other.  -1
 * when out of memory.
 */
static int
list_objects(model_t *m)
{
	int i;

	m->objlinks = malloc(((size_t)m->nobj + 1) * sizeof(link_t));
	if (m->objlinks == NULL)
		return -1;
	for (i = 0; i < m->nobj; i++) {
		m->objlinks[i].item = &m->objv[i];
		m->objlinks[i].next = i + 1 < m->nobj ? &m->objlinks[i + 1] : NULL;
	}
	if (m->nobj > 0) {
		m->objs->head = &m->objlinks[0];
		m->objs->tail = &m->objlinks[m->nobj - 1];
		m->objs->count = m->nobj;
	}
	return 0;
}

/*
 * Build what tracing the loaded objects (m->objv, in file order) needs,
 * and list them: the cost of a scan, whether anything is transparent, what the
 * objects keep for the camera's rays, and, unless the model is
 * traced with the linear scan alone (m->linear), the hierarchy and the
 * lights' buffers, with the threads of crew (NULL: this one alone).  -1
 * when out of memory.
 */
static int
model_index(model_t *m, crew_t *crew)
{
	object_t *fit;
	int i;

	/* objv grew by doubling: give back what the last doubling left over. */
	if (m->nobj > 0 && m->nobj < m->objcap &&
	    (fit = realloc(m->objv, (size_t)m->nobj * sizeof(*fit))) != NULL) {
		m->objv = fit;
		m->objcap = m->nobj;
	}
	for (i = 0; i < m->nobj; i++) {
		m->scan_cost += m->objv[i].kind->cost;
		if (m->objv[i].mat->transparency != 0)
			m->has_transparent = 1;
	}
	for (i = 0; i < m->nobj; i++) {
		object_t *obj = &m->objv[i];

		if (obj->kind->view)
			obj->kind->view(obj, &m->cam->view_point);
	}
	if (!m->linear) {
		if (bvh_build(m, crew) < 0)
			return -1;
		bvh_buffers(m, crew);
		give_back();
	}
	return list_objects(m);
}

/* The work of one ray with its shadow rays: every object tested once per light and once more. */
static long long
ray_work(model_t *m)
{
	long long work = 0;
	int i;

	for (i = 0; i < m->nobj; i++)
		work += m->objv[i].kind->cost;
	return work * (m->lights->count + 1);
}

/*
 * Load the scene that the scanner s reads (its messages call it fname),
 * as model_load says.  The scanner's first error wins: a read error or
 * the size limit of a file read in pieces comes before what its end made
 * of the entity being read.
 */
static model_t *
model_parse(scan_t *s, int index, crew_t *crew, char *err)
{
	model_t *m;
	int last = 1;

	m = model_new();
	if (m == NULL) {
		snprintf(err, ERR_LEN, "%s: out of memory", s->fname);
		return NULL;
	}
	m->linear = index == 2;
	while (scan_next(s)) {
		if (read_entity(m, s) < 0)
			goto fail;
		last = s->tokline;
	}
	if (s->err[0] != '\0')
		goto fail;
	if (m->cam == NULL) {
		scan_error(s, last, "the scene has no camera");
		goto fail;
	}
	m->ray_work = ray_work(m);
	if (index && model_index(m, crew) < 0) {
		scan_error(s, last, "out of memory");
		goto fail;
	}
	return m;
fail:
	snprintf(err, ERR_LEN, "%s", s->err);
	model_free(m);
	return NULL;
}

/*
 * Load the scene text (len bytes) that messages call fname.  dirs, a NULL
 * terminated list, names the scene's folder, which relative texture paths
 * start from, and then the folders of -I, where a texture not found there
 * is looked for by its file name.  Returns NULL with the message
 * in err (ERR_LEN bytes) on any error.
 */
model_t *
model_load(const char *fname, const char *const *dirs, const char *text,
    size_t len, char *err)
{
	scan_t s;

	scan_init(&s, fname, text, len);
	s.dirs = dirs;
	return model_parse(&s, 1, NULL, err);
}

/*
 * Load the scene file at path (standard input when NULL) as model_load
 * does, reading it in pieces: the text is never held whole.  A file of
 * more than mib MiB is refused, before any of it is read when its size is
 * known (a regular file), else once the pieces pass the limit.  index:
 * build what tracing needs (model_index), else only read the scene; 2:
 * for the linear scan alone (no hierarchy, no light buffers).
 */
static model_t *
load_file(const char *path, const char *fname, const char *const *dirs,
    long mib, int index, crew_t *crew, char *err)
{
	FILE *in = path ? fopen(path, "rb") : stdin;
	const char *name = path ? path : "standard input";
	unsigned long long limit = (unsigned long long)mib * 1024 * 1024;
	model_t *m = NULL;
	char *chunk = NULL;
	long here, size;
	scan_t s;

	if (in == NULL) {
		snprintf(err, ERR_LEN, "cannot open '%s': %s", path,
		    strerror(errno));
		return NULL;
	}
	here = ftell(in);
	if (here >= 0 && fseek(in, 0, SEEK_END) == 0) {
		size = ftell(in);
		if (fseek(in, here, SEEK_SET) != 0)
			size = -1;
		if (size > here && (unsigned long long)(size - here) > limit) {
			snprintf(err, ERR_LEN, "%s is larger than the %ld MiB "
			    "limit", name, mib);
			goto done;
		}
	}
	clearerr(in);
	chunk = malloc(SCAN_CHUNK);
	if (chunk == NULL) {
		snprintf(err, ERR_LEN, "out of memory reading %s", name);
		goto done;
	}
	scan_init(&s, fname, NULL, 0);
	s.dirs = dirs;
	scan_stream(&s, in, name, chunk, limit);
	m = model_parse(&s, index, crew, err);
done:
	free(chunk);
	if (path)
		fclose(in);
	return m;
}

/*
 * Load the scene file at path as load_file says, ready to trace; with
 * linear, only with the course's linear scan (ray -l): the hierarchy and
 * the light buffers, which it never reads, are not built.  The threads of
 * crew (NULL: this one alone) build them.
 */
model_t *
model_load_file(const char *path, const char *fname,
    const char *const *dirs, long mib, int linear, crew_t *crew, char *err)
{
	return load_file(path, fname, dirs, mib, linear ? 2 : 1, crew, err);
}

/*
 * Only read the scene file at path into a model, which cannot be traced
 * but can be dumped and freed: the parse alone, whose speed the bench
 * measures (build/tests/unit --parse).
 */
model_t *
model_read_scene(const char *path, const char *const *dirs, long mib,
    char *err)
{
	return load_file(path, path, dirs, mib, 0, NULL, err);
}

/* Print the model to out in the course's log layout. */
void
model_dump(FILE *out, model_t *m)
{
	link_t *l;

	camera_dump(out, m->cam);
	fprintf(out, "\n\n\n");
	for (l = m->mats->head; l; l = l->next)
		material_dump(out, l->item);
	for (l = m->objs->head; l; l = l->next) {
		object_t *obj = l->item;

		obj->dumper(out, obj);
	}
	for (l = m->lights->head; l; l = l->next) {
		light_t *lt = l->item;

		lt->dumper(out, lt);
	}
}

/* Free the model and everything in it; NULL is fine. */
void
model_free(model_t *m)
{
	int i;

	if (m == NULL)
		return;
	camera_free(m->cam);
	list_free(m->mats, free);
	for (i = 0; i < m->nobj; i++)
		if (!m->objv[i].kind->pooled)
			free(m->objv[i].priv);
	if (m->objs && m->objlinks)	/* its links are one block */
		m->objs->head = NULL;
	list_free(m->objs, NULL);
	free(m->objlinks);
	object_names_free(m);
	free(m->objv);
	bvh_free(m->bvh);
	lightbuf_free(m->viewbuf);
	list_free(m->lights, light_free);
	list_free(m->textures, texture_free);
	free(m);
}

/*
 * Read the whole scene file at path (standard input when NULL) into a new
 * NUL-terminated buffer *text of *len bytes, at most SCENE_MIB MiB; -1
 * with a message in err.  (The fuzz harness and the unit tests load from
 * memory; ray reads in pieces, model_load_file.)
 */
int
model_read_file(const char *path, char **text, size_t *len, char *err)
{
	FILE *in = path ? fopen(path, "rb") : stdin;
	const char *name = path ? path : "standard input";
	size_t cap = 0, n = 0, got;
	char *buf = NULL, *bigger;

	if (in == NULL) {
		snprintf(err, ERR_LEN, "cannot open '%s': %s", path,
		    strerror(errno));
		return -1;
	}
	do {
		if (n == cap) {	/* full: a small file is read with no realloc */
			if (cap >= (size_t)SCENE_MIB * 1024 * 1024 &&
			    getc(in) == EOF)
				break;
			if (cap >= (size_t)SCENE_MIB * 1024 * 1024) {
				snprintf(err, ERR_LEN, "%s is larger than the "
				    "%ld MiB limit", name, SCENE_MIB);
				goto fail;
			}
			cap = cap ? 2 * cap : 65536;
			bigger = realloc(buf, cap + 1);
			if (bigger == NULL) {
				snprintf(err, ERR_LEN, "out of memory reading "
				    "%s", name);
				goto fail;
			}
			buf = bigger;
		}
		got = fread(buf + n, 1, cap - n, in);
		n += got;
		/* At the end: a terminal's Ctrl-D is not asked for twice. */
	} while (got > 0 && !feof(in));
	if (ferror(in)) {
		snprintf(err, ERR_LEN, "cannot read %s: %s", name,
		    strerror(errno));
		goto fail;
	}
	if (path)
		fclose(in);
	buf[n] = '\0';
	*text = buf;
	*len = n;
	return 0;
fail:
	if (path)
		fclose(in);
	free(buf);
	return -1;
}
