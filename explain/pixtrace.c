/*
 * explain/pixtrace.c - the story of one pixel (ray -p X,Y): the tree of its rays,
 * told by the tracer itself as it runs.  ray_trace (raytrace.c) and
 * illuminate (light.c) call these functions when m->st.log is set; they only
 * print, and never change what is computed.  Each ray is indented by its
 * depth; numbers are short (%.6g) or, for diffing two machines' traces,
 * full (%.17g, ray -P).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "vector.h"

/* A trace being printed. */
struct pixtrace_type {
	FILE *out;
	const char *num;	/* the format of one number */
	int base;		/* the indent of the camera rays */
	int depth;		/* the depth of the ray whose hit is being told */
	drgb_t camera;		/* what the last camera ray gave */
};

/* Begin a line indented by level steps. */
static void
line(struct pixtrace_type *t, int level)
{
	fprintf(t->out, "%*s", 2 * (t->base + level), "");
}

/* Print a number. */
static void
num(struct pixtrace_type *t, double v)
{
	fprintf(t->out, t->num, v);
}

/* Print a vector or a colour as "(x, y, z)". */
static void
vec(struct pixtrace_type *t, const vec_t *v)
{
	fputc('(', t->out);
	num(t, v->x);
	fputs(", ", t->out);
	num(t, v->y);
	fputs(", ", t->out);
	num(t, v->z);
	fputc(')', t->out);
}

/* Print text, a number, and the end of the line. */
static void
num_end(struct pixtrace_type *t, const char *text, double v)
{
	fputs(text, t->out);
	num(t, v);
	fputc('\n', t->out);
}

/* Print text, a vector, and the end of the line. */
static void
vec_end(struct pixtrace_type *t, const char *text, const vec_t *v)
{
	fputs(text, t->out);
	vec(t, v);
	fputc('\n', t->out);
}

/*
 * Sample i of n of the pixel begins, at screen point (sx, sy): its camera
 * ray has the direction dir.
 */
void
pixtrace_sample(model_t *m, int i, int n, double sx, double sy,
    const vec_t *dir)
{
	struct pixtrace_type *t = m->st.log;

	fprintf(t->out, "sample %d of %d at (", i + 1, n);
	num(t, sx);
	fputs(", ", t->out);
	num(t, sy);
	fputs(")\n", t->out);
	t->camera.x = t->camera.y = t->camera.z = 0;
	pixtrace_ray(m, 0, "camera", &m->cam->view_point, dir, 0);
}

/* Sample i is traced; the pixel's sum is now *sum. */
void
pixtrace_sampled(model_t *m, int i, const drgb_t *sum)
{
	struct pixtrace_type *t = m->st.log;

	fprintf(t->out, "sample %d gives ", i + 1);
	vec(t, &t->camera);
	vec_end(t, ", sum ", sum);
}

/* A ray begins: its kind, base, direction and the path's length so far. */
void
pixtrace_ray(model_t *m, int depth, const char *kind, const vec_t *base,
    const vec_t *dir, double total_dist)
{
	struct pixtrace_type *t = m->st.log;

	line(t, depth);
	fprintf(t->out, "%s ray: base ", kind);
	vec(t, base);
	fputs(" dir ", t->out);
	vec(t, dir);
	num_end(t, " distance so far ", total_dist);
}

/*
 * A reflection ray leaves obj, whose normal is n: say so when n is
 * unusable (NaN), as a revsurf's height rejection leaves it
 * (docs/rules.md): the ray's direction is then NaN and it finds nothing.
 */
void
pixtrace_normal(model_t *m, int depth, const object_t *obj, const vec_t *n)
{
	struct pixtrace_type *t = m->st.log;

	if (!isnan(n->x) && !isnan(n->y) && !isnan(n->z))
		return;
	line(t, depth + 1);
	fprintf(t->out, "it leaves %s '%s' from an unusable (NaN) normal%s: "
	    "the direction is NaN\n", obj->type, obj->name,
	    obj->kind->id == KIND_REVSURF ? ", stored when the object's "
	    "last test rejected a ray on height" : "");
}

/* The ray is not followed: MAX_DIST, MAX_DEPTH or the work budget. */
void
pixtrace_cut(model_t *m, int depth, double total_dist)
{
	struct pixtrace_type *t = m->st.log;

	line(t, depth + 1);
	if (total_dist > MAX_DIST) {
		fputs("cut: the distance so far ", t->out);
		num(t, total_dist);
		fprintf(t->out, " is over MAX_DIST %g: adds nothing\n",
		    MAX_DIST);
	} else if (depth > MAX_DEPTH) {
		fprintf(t->out, "cut: depth %d is over MAX_DEPTH %d: adds "
		    "nothing\n", depth, MAX_DEPTH);
	} else {
		fprintf(t->out, "cut: the camera ray's work budget (MAX_WORK) "
		    "is spent, %lld left: adds nothing\n", m->st.work_left);
	}
}

/* The ray hits nothing. */
void
pixtrace_nothing(model_t *m, int depth)
{
	line(m->st.log, depth + 1);
	fputs("hits nothing: adds nothing\n", m->st.log->out);
}

/* The ray hits obj at dist; its ambient colour there is *ambient. */
void
pixtrace_hit(model_t *m, int depth, object_t *obj, double dist,
    const drgb_t *ambient)
{
	struct pixtrace_type *t = m->st.log;

	t->depth = depth;
	line(t, depth + 1);
	fprintf(t->out, "hits %s '%s' at ", obj->type, obj->name);
	num(t, dist);
	fputs(": point ", t->out);
	vec(t, &obj->hitloc);
	vec_end(t, " normal ", object_normal(obj));
	line(t, depth + 1);
	vec_end(t, "ambient ", ambient);
}

/* What the light lt does at the hit point: see light_step_t. */
void
pixtrace_light(model_t *m, const light_t *lt, double dist, double cosine,
    light_step_t step)
{
	struct pixtrace_type *t = m->st.log;

	line(t, t->depth + 1);
	fprintf(t->out, "light '%s' at ", lt->name);
	vec(t, &lt->location);
	fputs(": distance ", t->out);
	num(t, dist);
	if (step == LIGHT_AT_HIT) {
		fputs(": at the hit point, no light\n", t->out);
		return;
	}
	fputs(", cos ", t->out);
	num(t, cosine);
	if (step == LIGHT_BEHIND)
		fputs(": the surface faces away, no light", t->out);
	else if (step == LIGHT_HIDDEN)
		fputs(": outside its cone or its slide, no light", t->out);
	fputc('\n', t->out);
}

/*
 * A shadow ray from start along ldir, remaining to the light, met occ at
 * close (or nothing); the light that goes on is *emiss.
 */
void
pixtrace_shadow(model_t *m, const vec_t *start, const vec_t *ldir,
    double remaining, const object_t *occ, double close, shadow_step_t step,
    const drgb_t *emiss)
{
	struct pixtrace_type *t = m->st.log;

	line(t, t->depth + 2);
	if (step == SHADOW_CUT) {
		fprintf(t->out, "shadow cut: more than MAX_DEPTH %d transparent "
		    "objects, no light\n", MAX_DEPTH);
		return;
	}
	fputs("shadow ray: base ", t->out);
	vec(t, start);
	fputs(" dir ", t->out);
	vec(t, ldir);
	num_end(t, " light at ", remaining);
	line(t, t->depth + 3);
	if (occ != NULL) {
		fprintf(t->out, "%s %s '%s' at ", step == SHADOW_LIT ?
		    "beyond the light:" : "meets", occ->type, occ->name);
		num(t, close);
	}
	switch (step) {
	case SHADOW_LIT:
		fputs(occ ? ": lit\n" : "nothing before the light: lit\n",
		    t->out);
		break;
	case SHADOW_OPAQUE:
		fputs(": opaque, shadowed\n", t->out);
		break;
	default:
		fputs(", transparency ", t->out);
		num(t, occ->mat->transparency);
		vec_end(t, ": the light goes on as ", emiss);
		break;
	}
}

/* Something the light's computation did, with a number. */
void
pixtrace_note(model_t *m, const char *what, double value)
{
	struct pixtrace_type *t = m->st.log;

	line(t, t->depth + 2);
	fprintf(t->out, "%s ", what);
	num(t, value);
	fputc('\n', t->out);
}

/* The light's diffuse term and glint (NULL: not shiny); the colour is *pix. */
void
pixtrace_lit(model_t *m, const drgb_t *diff, const drgb_t *emiss,
    double dist, const drgb_t *term, const drgb_t *glint, double spec,
    const drgb_t *pix)
{
	struct pixtrace_type *t = m->st.log;

	line(t, t->depth + 2);
	fputs("diffuse ", t->out);
	vec(t, diff);
	fputs(" * light ", t->out);
	vec(t, emiss);
	fputs(" * cos / ", t->out);
	num(t, dist);
	vec_end(t, " = ", term);
	if (glint != NULL) {
		line(t, t->depth + 2);
		fputs("glint: (h . n) ^ shininess ", t->out);
		num(t, spec);
		vec_end(t, ", * specular * light = ", glint);
	}
	line(t, t->depth + 2);
	vec_end(t, "colour now ", pix);
}

/* The ray's colour, before and after the division by the path's length. */
void
pixtrace_scaled(model_t *m, int depth, const drgb_t *unscaled,
    double total_dist, const drgb_t *scaled)
{
	struct pixtrace_type *t = m->st.log;

	line(t, depth + 1);
	fputs("colour ", t->out);
	vec(t, unscaled);
	fputs(" / total distance ", t->out);
	num(t, total_dist);
	vec_end(t, " = ", scaled);
}

/* The transmitted light, mixed in by the transparency t. */
void
pixtrace_mixed(model_t *m, int depth, double t, const drgb_t *tint,
    const drgb_t *mixed)
{
	struct pixtrace_type *p = m->st.log;

	line(p, depth + 1);
	fputs("transparency ", p->out);
	num(p, t);
	fputs(": t * transmitted * tint ", p->out);
	vec(p, tint);
	vec_end(p, " + (1 - t) * colour = ", mixed);
}

/* The reflected light, times the specular reflectivity, added. */
void
pixtrace_reflected(model_t *m, int depth, const drgb_t *specular,
    const drgb_t *sum)
{
	struct pixtrace_type *t = m->st.log;

	line(t, depth + 1);
	fputs("colour + specular ", t->out);
	vec(t, specular);
	vec_end(t, " * reflected = ", sum);
}

/* The ray's colour, added to its parent's (or to the pixel). */
void
pixtrace_gives(model_t *m, int depth, const drgb_t *colour)
{
	struct pixtrace_type *t = m->st.log;

	if (depth == 0)
		t->camera = *colour;
	line(t, depth + 1);
	vec_end(t, "gives ", colour);
}

/* The name of a quantisation rule. */
static const char *
quant_name(quant_t q)
{
	return q == QUANT_ROUND255 ? "round255" : q == QUANT_TRUNC256 ?
	    "trunc256" : "floor255";
}

/* How the rule q makes a byte of v, and the scaled value it rounds. */
static void
quant_tell(struct pixtrace_type *t, const drgb_t *pix, quant_t q)
{
	double k = q == QUANT_TRUNC256 ? 256 : 255;
	vec_t scaled;

	scaled.x = (ext_t)k * pix->x;
	scaled.y = (ext_t)k * pix->y;
	scaled.z = (ext_t)k * pix->z;
	fprintf(t->out, "%s: %s, clamped to 0..255, of %g v = ", quant_name(q),
	    q == QUANT_ROUND255 ? "floor(255 v + 0.5)" : q == QUANT_TRUNC256 ?
	    "floor(256 v)" : "floor(255 v)", k);
	vec(t, &scaled);
	fputc('\n', t->out);
}

/*
 * Begin the trace of pixel (x, y) of the model (inside the picture),
 * rendered with the options opts, on out: its first line, and m->st.log set,
 * so that the tracer tells every ray of it (image_trace_pixel drives the
 * pixel).  jitter: the width the samples are jittered over (image.c's
 * table).  full: every number with 17 digits.  -1 when out of memory.
 */
int
pixtrace_begin(model_t *m, int x, int y, const render_opts_t *opts,
    double jitter, int full, const char *scene, FILE *out)
{
	struct pixtrace_type *t = malloc(sizeof(*t));
	camera_t *cam = m->cam;

	if (t == NULL)
		return -1;
	t->out = out;
	t->num = full ? "%.17g" : "%.6g";
	t->base = opts->samples > 1;
	t->depth = 0;
	vec_set(&t->camera, 0, 0, 0);
	fprintf(out, "pixel %d %d (file row %d) of %s: %d x %d pixels, %s, "
	    "%d sample%s", x, y, cam->pixel_dim[1] - 1 - y,
	    scene ? scene : "standard input", cam->pixel_dim[0],
	    cam->pixel_dim[1], quant_name(opts->quant), opts->samples,
	    opts->samples == 1 ? "" : "s");
	if (opts->samples > 1 && jitter == 1)
		fputs(" jittered over the whole pixel", out);
	else if (opts->samples > 1)
		fprintf(out, " jittered over the central %g x %g of the pixel",
		    jitter, jitter);
	fprintf(out, ", %s\n", m->linear ? "the linear scan" :
	    "the hierarchy");
	m->st.log = t;
	return 0;
}

/*
 * End the trace of pixel (x, y), whose colour is pix: the colour, how the
 * quantisation of opts makes its bytes and "pixel X Y: R G B", the bytes
 * the picture has there; m->st.log is cleared.  -1 when the trace could not
 * be written.
 */
/*
 * Whether the pixel is a knife edge (explain/knife.c), and the first
 * decision that makes it one: its value and the bound it lay within.
 */
static void
knife_tell(struct pixtrace_type *t, const knife_t *k)
{
	if (k == NULL)
		return;
	if (!k->marked) {
		fputs("not a knife edge: every decision lay beyond the bound "
		    "of its error\n", t->out);
		return;
	}
	fprintf(t->out, "a knife edge: %s, at ", k->why);
	num(t, k->margin);
	fputs(" within the bound ", t->out);
	num(t, k->bound);
	fprintf(t->out, " of its error (%d such decision%s)\n", k->marked,
	    k->marked == 1 ? "" : "s");
}

int
pixtrace_end(model_t *m, int x, int y, const render_opts_t *opts,
    const drgb_t *pix)
{
	struct pixtrace_type *t = m->st.log;
	FILE *out = t->out;

	m->st.log = NULL;
	if (opts->samples > 1)
		fprintf(out, "the sum / %d samples = ", opts->samples);
	else
		fputs("the pixel's colour ", out);
	vec(t, pix);
	fputc('\n', out);
	quant_tell(t, pix, opts->quant);
	knife_tell(t, m->st.knife);
	fprintf(out, "pixel %d %d: %d %d %d\n", x, y,
	    quantise(pix->x, opts->quant), quantise(pix->y, opts->quant),
	    quantise(pix->z, opts->quant));
	free(t);
	return ferror(out) ? -1 : 0;
}
