/*
 * tests/unit.c - unit tests of the vector functions, the camera, the hits
 * functions, quantisation, lighting and textures, against the course's test
 * vectors (docs/rules.md; printed to the digits the course prints) and
 * hand-computed values; it counts the checks of tests/unit_accel.c and
 * tests/unit_build.c too, and runs them.
 *
 * Prints one line per failure and "unit: N passed, M failed".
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
#include "tests/unit.h"

static int passed, failed;

/* Count a check; print it when it fails. */
void
check(int ok, const char *what, const char *got, const char *want)
{
	if (ok) {
		passed++;
		return;
	}
	failed++;
	printf("FAIL %s: got %s, want %s\n", what, got, want);
}

/* Check that v printed with fmt ("%.3f" each) reads want. */
void
check_vec(const char *what, const vec_t *v, const char *fmt, const char *want)
{
	char got[128], f3[64];

	snprintf(f3, sizeof(f3), "%s %s %s", fmt, fmt, fmt);
	snprintf(got, sizeof(got), f3, v->x, v->y, v->z);
	check(strcmp(got, want) == 0, what, got, want);
}

/* Check that the number x printed with fmt reads want. */
void
check_num(const char *what, double x, const char *fmt, const char *want)
{
	char got[64];

	snprintf(got, sizeof(got), fmt, x);
	check(strcmp(got, want) == 0, what, got, want);
}

/* Check two numbers for exact equality. */
void
check_exact(const char *what, double got, double want)
{
	char g[64], w[64];

	snprintf(g, sizeof(g), "%.17g", got);
	snprintf(w, sizeof(w), "%.17g", want);
	check(got == want, what, g, w);
}

/* Load a scene from text; abort the tests if it does not load. */
model_t *
load(const char *text)
{
	char err[ERR_LEN];
	model_t *m = model_load("unit", NULL, text, strlen(text), err);

	if (m == NULL) {
		printf("FAIL loading a test scene: %s\n", err);
		exit(1);
	}
	return m;
}

/* The n-th object of m (0 first). */
object_t *
nth_object(model_t *m, int n)
{
	link_t *l = m->objs->head;

	while (n-- > 0)
		l = l->next;
	return l->item;
}

static void
test_vectors(void)
{
	vec_t a = {1, 2, 3}, b = {4, -5, 6}, c, n = {0, 1, 0}, w = {1, -1, 0};

	check_exact("vec_dot", vec_dot(&a, &b), 4 - 10 + 18);
	vec_diff(&a, &b, &c);
	check_vec("vec_diff is b - a", &c, "%g", "3 -7 3");
	vec_sum(&a, &b, &c);
	check_vec("vec_sum", &c, "%g", "5 -3 9");
	vec_scale(2, &a, &c);
	check_vec("vec_scale takes the scalar first", &c, "%g", "2 4 6");
	vec_mult(&a, &b, &c);
	check_vec("vec_mult", &c, "%g", "4 -10 18");
	vec_cross(&a, &b, &c);
	check_vec("vec_cross", &c, "%g", "27 6 -13");
	vec_cross(&a, &b, &a);
	check_vec("vec_cross into its input", &a, "%g", "27 6 -13");
	vec_set(&a, 3, 0, 4);
	check_exact("vec_len", vec_len(&a), 5);
	vec_unit(&a, &c);
	check_vec("vec_unit", &c, "%g", "0.6 0 0.8");
	vec_set(&a, 0, 0, 0);
	vec_unit(&a, &c);
	check_vec("vec_unit of zero stays zero", &c, "%g", "0 0 0");
	vec_copy(&b, &c);
	check_vec("vec_copy", &c, "%g", "4 -5 6");
	vec_reflect(&n, &w, &c);
	check_vec("vec_reflect", &c, "%g", "1 1 0");
}

static void
test_camera(void)
{
	model_t *m = load("camera c { pixeldim 640 480 worlddim 8 6 "
	    "viewpoint 4 3 6 }");
	vec_t d;

	camera_getdir(m->cam, 0, 0, &d);
	check_vec("getdir 640x480 (0,0)", &d, "%.3f", "-0.512 -0.384 -0.768");
	camera_getdir(m->cam, 639, 0, &d);
	check_vec("getdir 640x480 (639,0)", &d, "%.3f", "0.512 -0.384 -0.768");
	camera_getdir(m->cam, 320, 240, &d);
	check_vec("getdir 640x480 (320,240)", &d, "%.3f", "0.001 0.001 -1.000");
	model_free(m);
	m = load("camera c { pixeldim 601 901 worlddim 6 9 viewpoint 3 4.5 6 }");
	camera_getdir(m->cam, 0, 0, &d);
	check_vec("getdir 601x901 (0,0)", &d, "%.3f", "-0.371 -0.557 -0.743");
	camera_getdir(m->cam, 300, 450, &d);
	check_vec("getdir 601x901 (300,450)", &d, "%.3f", "0.000 0.000 -1.000");
	model_free(m);
}

/*
 * Call hits (sphere_hits or plane_hits) for the ray from (4, 3, 5) along dir
 * against the object "KIND s { material g ATTRS }"; check the distance and,
 * when hit is not NULL, the hit point (docs/rules.md, "The hits functions").
 */
static void
hits_case(const char *what, double (*hits)(vec_t *, vec_t *, object_t *),
    const char *object, vec_t dir, const char *dist, const char *hit)
{
	char text[512];
	vec_t base = {4, 3, 5};
	model_t *m;
	object_t *obj;
	double t;

	snprintf(text, sizeof(text), "camera c { pixeldim 2 2 worlddim 1 1 "
	    "viewpoint 0 0 1 } material g { ambient 1 1 1 } %s", object);
	m = load(text);
	obj = nth_object(m, 0);
	t = hits(&base, &dir, obj);
	check_num(what, t, "%.3f", dist);
	if (hit)
		check_vec(what, &obj->hitloc, "%.3f", hit);
	model_free(m);
}

/* A sphere of the given attributes, for hits_case. */
#define SPHERE(attrs) sphere_hits, "sphere s { material g " attrs " }"
/* A plane of the given attributes, for hits_case. */
#define PLANE(attrs) plane_hits, "plane p { material g " attrs " }"

static void
test_sphere(void)
{
	vec_t down = {0, 0, -1}, up = {0, 1, 0};

	hits_case("sphere r 5", SPHERE("center 4 3.25 -6 radius 5"), down, "6.006",
	    "4.000 3.000 -1.006");
	hits_case("sphere vertical ray", SPHERE("center 4 3.25 -6 radius 5"), up,
	    "-1.000", NULL);
	hits_case("sphere r 3", SPHERE("center 4 3.25 -6 radius 3"), down, "8.010",
	    "4.000 3.000 -3.010");
	hits_case("sphere r 4", SPHERE("center 2 3 -8 radius 4"), down, "9.536",
	    "4.000 3.000 -4.536");
	/* A tangent ray (disc = 0) is a miss: x = 4 touches radius 2 at x = 4. */
	hits_case("sphere tangent", SPHERE("center 2 3 -8 radius 2"), down, "-1.000",
	    NULL);
	/* Entry at z = +1 (the sphere straddles z = 0): rejected. */
	hits_case("sphere straddling z = 0", SPHERE("center 4 3 -1 radius 2"), down,
	    "-1.000", NULL);
	/* The sphere behind the viewpoint: the entry point has z > 0. */
	hits_case("sphere behind the viewpoint", SPHERE("center 4 3 9 radius 1"),
	    down, "-1.000", NULL);
	/* From inside: the near root lies behind the base, at z = 7 > 0. */
	hits_case("sphere around the base", SPHERE("center 4 3 4 radius 3"), down,
	    "-1.000", NULL);
}

static void
test_plane(void)
{
	vec_t down = {0, 0, -1}, up = {0, 1, 0}, slant = {0, -2.1, -1};

	vec_unit(&slant, &slant);
	hits_case("plane 1", PLANE("normal 0 0 1 point 3 2 -2"), down, "7.000",
	    "4.000 3.000 -2.000");
	hits_case("plane 2", PLANE("normal 0 1 1 point 0 0 -7"), down, "15.000",
	    "4.000 3.000 -10.000");
	hits_case("plane 2 hit at z = 0.161", PLANE("normal 0 1 1 point 0 0 -7"),
	    slant, "-1.000", NULL);
	hits_case("plane parallel ray", PLANE("normal 0 0 1 point 3 2 -2"), up,
	    "-1.000", NULL);
	hits_case("plane behind the base", PLANE("normal 0 0 1 point 3 2 9"), down,
	    "-1.000", NULL);
	/* A hit at z = 0.005 is inside the 0.01 tolerance of planes. */
	hits_case("plane z tolerance", PLANE("normal 0 0 1 point 0 0 0.005"), down,
	    "4.995", "4.000 3.000 0.005");
}

static void
test_quantise(void)
{
	struct { double v; quant_t q; int want; } c[] = {
		{0.25, QUANT_ROUND255, 64}, {-0.3, QUANT_ROUND255, 0},
		{1.2, QUANT_ROUND255, 255}, {0.94, QUANT_ROUND255, 240},
		{0.07, QUANT_ROUND255, 18}, {0.0, QUANT_ROUND255, 0},
		{0.25, QUANT_FLOOR255, 63}, {0.94, QUANT_FLOOR255, 239},
		{1.0, QUANT_FLOOR255, 255}, {7.5, QUANT_FLOOR255, 255},
		{0.999, QUANT_TRUNC256, 255}, {0.5, QUANT_TRUNC256, 128},
		{1.0, QUANT_TRUNC256, 255}, {0.25, QUANT_TRUNC256, 64},
		{-1.0, QUANT_TRUNC256, 0}, {1e300, QUANT_FLOOR255, 255},
	};
	char what[64], got[16], want[16];
	size_t i;

	for (i = 0; i < sizeof(c) / sizeof(c[0]); i++) {
		int q = quantise(c[i].v, c[i].q);

		snprintf(what, sizeof(what), "quantise %g rule %d", c[i].v,
		    (int)c[i].q);
		snprintf(got, sizeof(got), "%d", q);
		snprintf(want, sizeof(want), "%d", c[i].want);
		check(q == c[i].want, what, got, want);
	}
	snprintf(got, sizeof(got), "%d", quantise(NAN, QUANT_FLOOR255));
	check(strcmp(got, "0") == 0, "quantise NaN", got, "0");
}

/* rng_skip(n) leaves the generator where n calls of rng_next do. */
static void
test_skip(void)
{
	unsigned long long n[] = {0, 1, 30, 31, 61, 62, 63, 100, 1000, 65537,
	    1234567};
	char what[64], got[32], w[32];
	rng_t a, b;
	size_t i;
	unsigned long long k;
	int j, same;

	for (i = 0; i < sizeof(n) / sizeof(n[0]); i++) {
		rng_seed(&a, 1);
		rng_seed(&b, 1);
		rng_next(&a);	/* not at the seed's alignment */
		rng_next(&b);
		for (k = 0; k < n[i]; k++)
			rng_next(&a);
		rng_skip(&b, n[i]);
		for (same = 1, j = 0; j < 3 * RNG_DEG; j++) {
			long va = rng_next(&a), vb = rng_next(&b);

			if (va != vb) {
				snprintf(got, sizeof(got), "%ld", vb);
				snprintf(w, sizeof(w), "%ld", va);
				same = 0;
				break;
			}
		}
		snprintf(what, sizeof(what), "rng_skip(%llu) = %llu rng_next",
		    n[i], n[i]);
		check(same, what, same ? "" : got, same ? "" : w);
	}
}

static void
test_random(void)
{
	/* glibc's random() after srandom(1): its well-known first values. */
	long want[] = {1804289383, 846930886, 1681692777, 1714636915,
	    1957747793, 424238335, 719885386, 1649760492};
	char got[32], w[32];
	rng_t g;
	size_t i;

	rng_seed(&g, 1);
	for (i = 0; i < sizeof(want) / sizeof(want[0]); i++) {
		long v = rng_next(&g);

		snprintf(got, sizeof(got), "%ld", v);
		snprintf(w, sizeof(w), "%ld", want[i]);
		check(v == want[i], "glibc random() sequence", got, w);
	}
	test_skip();
}

/* The colour that obj, hit from base along dir, gets from every light. */
static void
light_at(model_t *m, object_t *obj, vec_t base, vec_t dir, drgb_t *pix)
{
	link_t *l;

	vec_set(pix, 0, 0, 0);
	obj->hits(&base, &dir, obj);
	for (l = m->lights->head; l; l = l->next)
		illuminate(m, l->item, &base, obj, pix);
}

/* Check the light on the first object of scene, seen from the origin down -z. */
static void
light_case(const char *what, const char *scene, const char *want)
{
	vec_t eye = {0, 0, 0}, down = {0, 0, -1};
	drgb_t pix;
	model_t *m = load(scene);

	light_at(m, nth_object(m, 0), eye, down, &pix);
	check_vec(what, &pix, "%.6f", want);
	model_free(m);
}

/* Check the colour ray_trace finds in scene from (0, 0, 1) down -z. */
static void
trace_case(const char *what, const char *scene, const char *want)
{
	vec_t base = {0, 0, 1}, down = {0, 0, -1};
	drgb_t pix = {0, 0, 0};
	model_t *m = load(scene);

	ray_trace(m, &base, &down, &pix, 0, NULL);
	check_vec(what, &pix, "%.6f", want);
	model_free(m);
}

static void
test_lights(void)
{
	/* Light at the eye, 2 away, straight on: diffuse * emissivity * 1 / 2. */
	light_case("diffuse light straight on",
	    CAM "material d { diffuse 3 2 1 } plane p { material d "
	    "normal 0 0 1 point 0 0 -2 } light l { location 0 0 0 "
	    "emissivity 2 2 2 }",
	    "3.000000 2.000000 1.000000");
	/* At 60 degrees: cos = 0.5, distance 4 -> diffuse * 2 * 0.5 / 4. */
	light_case("diffuse light at 60 degrees",
	    CAM "material d { diffuse 4 4 4 } plane p { material d "
	    "normal 0 0 1 point 0 0 -2 } light l { location 0 3.4641016151377544 0 "
	    "emissivity 2 2 2 }",
	    "1.000000 1.000000 1.000000");
	/* A light behind the surface adds nothing. */
	light_case("light behind the surface",
	    CAM "material d { diffuse 4 4 4 } plane p { material d "
	    "normal 0 0 1 point 0 0 -2 } light l { location 0 0 -5 "
	    "emissivity 2 2 2 }",
	    "0.000000 0.000000 0.000000");
	/* An opaque sphere between the plane and the light: shadow. */
	light_case("shadow of an opaque sphere",
	    CAM "material d { diffuse 3 2 1 } plane p { material d "
	    "normal 0 0 1 point 0 0 -2 } sphere s { material d center 0 0 -1 "
	    "radius 0.5 } light l { location 0 0 0 emissivity 2 2 2 }",
	    "0.000000 0.000000 0.000000");
	/*
	 * A transparent sphere (t 0.5, tint (0, 1, 0.5)) between: the light
	 * becomes 0.5 * 2 * tint = (0, 1, 0.5), and as the lit object is a
	 * plane and the occluder a sphere, the distance becomes the occluder's
	 * to the light, 1.5: (3 * 0, 2 * 1, 1 * 0.5) / 1.5.
	 */
	light_case("light through a transparent sphere",
	    CAM "material d { diffuse 3 2 1 } material g { diffuse 0 4 2 "
	    "transparency 0.5 } plane p { material d normal 0 0 1 point 0 0 -2 }"
	    " sphere s { material g center 0 0 -1 radius 0.5 } light l { "
	    "location 0 0 0 emissivity 2 2 2 }",
	    "0.000000 1.333333 0.333333");
	/* Glint: eye and light both straight on, h . N = 1: emissivity * specular. */
	light_case("glint straight on",
	    CAM "material d { specular 0.5 shininess 20 } plane p { "
	    "material d normal 0 0 1 point 0 0 -2 } light l { location 0 0 0 "
	    "emissivity 2 2 2 }",
	    "1.000000 1.000000 1.000000");
	/*
	 * Glint off axis: eye at the origin, light at (0, 2, 0), hit (0, 0, -2):
	 * ldir = (0, 1, 1)/sqrt 2, v = (0, 0, 1), h = unit(v + ldir), h . N =
	 * cos(22.5 degrees) = 0.9238795; ^2 = 0.8535534; diffuse 0.
	 */
	light_case("glint at 45 degrees",
	    CAM "material d { specular 1 shininess 2 } plane p { "
	    "material d normal 0 0 1 point 0 0 -2 } light l { location 0 2 0 "
	    "emissivity 1 1 1 }",
	    "0.853553 0.853553 0.853553");
}

static void
test_spotlight(void)
{
	vec_t eye = {0, 0, 0}, down = {0, 0, -1}, dir;
	drgb_t pix;
	model_t *m;

	/* Aimed straight down the z axis with theta 10: (0, 0, -2) is lit. */
	m = load(CAM "material d { diffuse 1 1 1 } plane p { material d "
	    "normal 0 0 1 point 0 0 -2 } spotlight s { location 0 0 0 "
	    "emissivity 2 2 2 point 0 0 -10 theta 10 }");
	light_at(m, nth_object(m, 0), eye, down, &pix);
	check_vec("spotlight on its axis", &pix, "%.6f",
	    "1.000000 1.000000 1.000000");
	/* (0, 0.5, -2) is 14 degrees off the axis: dark. */
	vec_set(&dir, 0, 0.5, -2);
	vec_unit(&dir, &dir);
	light_at(m, nth_object(m, 0), eye, dir, &pix);
	check_vec("spotlight outside its cone", &pix, "%.6f",
	    "0.000000 0.000000 0.000000");
	/* (0, 0.3, -2) is 8.5 degrees off: lit, cos 0.98893 / 2.02237 * 2. */
	vec_set(&dir, 0, 0.3, -2);
	vec_unit(&dir, &dir);
	light_at(m, nth_object(m, 0), eye, dir, &pix);
	check_vec("spotlight inside its cone", &pix, "%.6f",
	    "0.977995 0.977995 0.977995");
	model_free(m);
}

static void
test_fplane(void)
{
	vec_t base = {1, 1, 5}, down = {0, 0, -1};
	model_t *m;
	object_t *obj;

	/* The rectangle 0..4 by 0..2 from (0, 0, -2), xdir along x. */
	m = load(CAM "material d { ambient 1 1 1 } fplane f { material d "
	    "normal 0 0 1 point 0 0 -2 xdir 1 0 0 dimensions 4 2 }");
	obj = nth_object(m, 0);
	check_num("fplane inside", obj->hits(&base, &down, obj), "%.3f", "7.000");
	vec_set(&base, 4, 2, 5);
	check_num("fplane corner (inclusive)", obj->hits(&base, &down, obj),
	    "%.3f", "7.000");
	vec_set(&base, 4.01, 1, 5);
	check_num("fplane right of it", obj->hits(&base, &down, obj), "%.3f",
	    "-1.000");
	check_vec("fplane stores the plane hit even on a miss", &obj->hitloc,
	    "%.3f", "4.010 1.000 -2.000");
	vec_set(&base, 1, -0.5, 5);
	check_num("fplane below it", obj->hits(&base, &down, obj), "%.3f",
	    "-1.000");
	model_free(m);
	/* Turned 90 degrees: xdir along y, so r.x runs up y and r.y along -x. */
	m = load(CAM "material d { ambient 1 1 1 } fplane f { material d "
	    "normal 0 0 1 point 0 0 -2 xdir 0 1 0 dimensions 4 2 }");
	obj = nth_object(m, 0);
	vec_set(&base, -1, 3, 5);
	check_num("fplane turned, inside", obj->hits(&base, &down, obj), "%.3f",
	    "7.000");
	vec_set(&base, 1, 3, 5);
	check_num("fplane turned, outside", obj->hits(&base, &down, obj),
	    "%.3f", "-1.000");
	model_free(m);
}

static void
test_tplane(void)
{
	vec_t base = {0.5, 2, 5}, down = {0, 0, -1};
	drgb_t c;
	model_t *m;
	object_t *obj;

	/* The C form on a floor y = 0: tile (ix, iz) even -> material. */
	m = load(CAM "material a { ambient 1 0 0 diffuse 5 0 0 } material b { "
	    "ambient 0 1 0 diffuse 0 5 0 } tiled_plane t { material a normal 0 1 0 "
	    "point 0 0 0 dimension 1 2 altmaterial b }");
	obj = nth_object(m, 0);
	vec_set(&obj->hitloc, 0.5, 0, -1);	/* ix 10000, iz 4999: odd */
	obj->getamb(obj, &c);
	check_vec("tiled_plane C form, odd tile", &c, "%g", "0 1 0");
	vec_set(&obj->hitloc, 1.5, 0, -1);	/* ix 10001, iz 4999: even */
	obj->getamb(obj, &c);
	check_vec("tiled_plane C form, even tile", &c, "%g", "1 0 0");
	obj->getdiff(obj, &c);
	check_vec("tiled_plane C form, diffuse switches too", &c, "%g", "5 0 0");
	model_free(m);
	/* The xdir form on the wall z = -2: r = rot H = (x, y, -2). */
	m = load(CAM "material a { ambient 1 0 0 } material b { ambient 0 1 0 }"
	    " tiled_plane t { material a normal 0 0 1 point 0 0 -2 xdir 1 0 0 "
	    "dimensions 1 1 altmaterial b }");
	obj = nth_object(m, 0);
	obj->hits(&base, &down, obj);		/* (0.5, 2): relx 10000, rely 10002 */
	obj->getamb(obj, &c);
	check_vec("tiled_plane xdir form, even -> altmaterial", &c, "%g",
	    "0 1 0");
	vec_set(&base, 1.5, 2, 5);		/* relx 10001: odd */
	obj->hits(&base, &down, obj);
	obj->getamb(obj, &c);
	check_vec("tiled_plane xdir form, odd -> material", &c, "%g", "1 0 0");
	model_free(m);
}

static void
test_triangle(void)
{
	vec_t base = {1, 1, 5}, down = {0, 0, -1};
	model_t *m;
	object_t *obj;

	m = load(CAM "material d { ambient 1 1 1 } triangle t { material d "
	    "vertex1 0 0 -3 vertex2 4 0 -3 vertex3 0 4 -3 }");
	obj = nth_object(m, 0);
	check_num("triangle inside", obj->hits(&base, &down, obj), "%.3f",
	    "8.000");
	check_vec("triangle normal", &obj->normal, "%.3f", "0.000 0.000 1.000");
	vec_set(&base, 2, 2, 5);
	check_num("triangle on its hypotenuse", obj->hits(&base, &down, obj),
	    "%.3f", "8.000");
	vec_set(&base, 2.5, 2, 5);
	check_num("triangle beyond its hypotenuse",
	    obj->hits(&base, &down, obj), "%.3f", "-1.000");
	vec_set(&base, -0.1, 1, 5);
	check_num("triangle left of it", obj->hits(&base, &down, obj), "%.3f",
	    "-1.000");
	model_free(m);
}

static void
test_revsurf(void)
{
	vec_t base = {0, 0, 5}, down = {0, 0, -1};
	model_t *m;
	object_t *obj;

	/*
	 * surfer 2 about the y axis through (0, 0, -5): r(0) = 1.5.  The rule
	 * (docs/rules.md) bisects [0, t_c] = [0, 10] to a bracket of at most 1e-4:
	 * 17 halvings, u = 10 / 2^17.  The root 8.5 = 111411.2 u lies in
	 * [111411 u, 111412 u], so t = 111411.5 u = 8.50002288818359375.
	 */
	m = load(CAM "material d { ambient 1 1 1 } revsurf r { material d "
	    "surfer 2 base 0 0 -5 direction 0 1 0 height 3 }");
	obj = nth_object(m, 0);
	check_exact("revsurf surfer 2 at h 0", obj->hits(&base, &down, obj),
	    8.50002288818359375);
	check_vec("revsurf surfer 2 normal at h 0", &obj->normal, "%.6f",
	    "0.000000 0.000000 1.000000");
	/*
	 * At h = pi/2: r = 1, r' = -0.5.  The root 9 = 117964.8 u, so
	 * t = 117964.5 u = 8.99997711181640625; the radial part there is
	 * (0, 0, 10 - t) and the normal unit((0, 0.5, 1.0000228881835938)).
	 */
	vec_set(&base, 0, 1.5707963267948966, 5);
	check_exact("revsurf surfer 2 at h pi/2", obj->hits(&base, &down, obj),
	    8.99997711181640625);
	check_vec("revsurf surfer 2 normal at h pi/2", &obj->normal, "%.6f",
	    "0.000000 0.447205 0.894431");
	vec_set(&base, 0, 3.5, 5);
	check_num("revsurf above its height", obj->hits(&base, &down, obj),
	    "%.6f", "-1.000000");
	model_free(m);
	/*
	 * surfer 1, the cone r = 4 - 2h/3: at h 3, r = 2; its normal uses
	 * r' = -4/3.  The root 8 = 104857.6 u, so t = 104857.5 u =
	 * 7.99999237060546875.
	 */
	m = load(CAM "material d { ambient 1 1 1 } revsurf r { material d "
	    "surfer 1 base 0 0 -5 direction 0 2 0 height 6 }");
	obj = nth_object(m, 0);
	vec_set(&base, 0, 3, 5);
	check_exact("revsurf cone at h 3", obj->hits(&base, &down, obj),
	    7.99999237060546875);
	/*
	 * radial (0, 0, 10 - t) - 2 (-4/3) (0, 1, 0) = (0, 8/3, 2.0000076294):
	 * unit (0, 0.799999, 0.600001), not quite (0, 0.8, 0.6).
	 */
	check_vec("revsurf cone normal", &obj->normal, "%.6f",
	    "0.000000 0.799999 0.600001");
	/* Outside the cone's largest radius 4 at the closest approach: a miss. */
	vec_set(&base, 4.5, 3, 5);
	check_num("revsurf outside at the closest approach",
	    obj->hits(&base, &down, obj), "%.6f", "-1.000000");
	/*
	 * Going away from the axis, t_c = -10 < 0: the loop does not run and
	 * t = t_c / 2 = -5, whose point is stored before t <= 0 rejects it.
	 */
	vec_set(&base, 0, 3, 5);
	vec_set(&down, 0, 0, 1);
	check_num("revsurf behind the base", obj->hits(&base, &down, obj),
	    "%.6f", "-1.000000");
	check_vec("revsurf behind the base: point stored", &obj->hitloc,
	    "%.3f", "0.000 3.000 0.000");
	model_free(m);
	/* Above its height 3: the point at h 3.5 is stored, then rejected. */
	m = load(CAM "material d { ambient 1 1 1 } revsurf r { material d "
	    "surfer 2 base 0 0 -5 direction 0 1 0 height 3 }");
	obj = nth_object(m, 0);
	vec_set(&base, 0, 3.5, 5);
	vec_set(&down, 0, 0, -1);
	check_num("revsurf above its height: rejected",
	    obj->hits(&base, &down, obj), "%.6f", "-1.000000");
	check_num("revsurf above its height: point stored", obj->hitloc.y,
	    "%.3f", "3.500");
	model_free(m);
}

static void
test_trace(void)
{
	/* Ambient only: (2, 4, 6) at distance 2. */
	trace_case("ray_trace ambient / distance",
	    CAM "material a { ambient 2 4 6 } plane p { material a normal "
	    "0 0 1 point 0 0 -1 }",
	    "1.000000 2.000000 3.000000");
	/*
	 * A mirror 26 away: the camera ray still sees it (MAX_DIST is tested
	 * before a ray is followed), but its reflection starts past MAX_DIST
	 * and adds nothing: (2, 4, 6) / 26 although the ceiling is there.
	 */
	trace_case("ray_trace: no reflection past MAX_DIST",
	    CAM "material a { ambient 2 4 6 specular 1 } material g { "
	    "ambient 0 3 0 } plane p { material a normal 0 1 1 point 0 0 -25 } "
	    "plane c { material g normal 0 -1 0 point 0 1 0 }",
	    "0.076923 0.153846 0.230769");
	/*
	 * Transparency 0.5 (tint 1 1 1) at distance 2 with ambient (2, 2, 2),
	 * a red wall 2 further: 0.5 (4, 0, 0) / 4 + 0.5 (1, 1, 1).
	 */
	trace_case("ray_trace through a transparent plane",
	    CAM "material t { ambient 2 2 2 diffuse 1 1 1 transparency "
	    "0.5 } material r { ambient 4 0 0 } plane a { material t normal 0 0 1 "
	    "point 0 0 -1 } plane b { material r normal 0 0 1 point 0 0 -3 }",
	    "1.000000 0.500000 0.500000");
	/*
	 * A mirror (specular 0.5) tilted 45 degrees sends the ray up +y to a
	 * green ceiling 1 away: (2, 2, 2) / 2 + 0.5 (0, 3, 0) / 3.
	 */
	trace_case("ray_trace off a mirror",
	    CAM "material mir { ambient 2 2 2 specular 0.5 } material g { "
	    "ambient 0 3 0 } plane m { material mir normal 0 1 1 point 0 0 -1 }"
	    " plane c { material g normal 0 -1 0 point 0 1 0 }",
	    "1.000000 1.500000 1.000000");
}

static void
test_texture(void)
{
	vec_t base, down = {0, 0, -1};
	drgb_t c;
	model_t *m;
	object_t *obj;

	/*
	 * scenes/textures/checker.ppm is 16 x 8, its left column green
	 * (0, 200, 0) and its bottom row red (255, 0, 0); texels are
	 * byte / 256.  Mode 0 fits it to the 8 x 4 rectangle at z = -2.
	 */
	m = load(CAM "material w { ambient 1 1 1 diffuse 2 2 2 } texture t { "
	    "filename scenes/textures/checker.ppm } texplane p { material w "
	    "normal 0 0 1 point 0 0 -2 xdir 1 0 0 dimensions 8 4 texname t "
	    "mode 0 }");
	obj = nth_object(m, 0);
	vec_set(&base, 0.2, 2, 5);		/* i 0: the green column */
	obj->hits(&base, &down, obj);
	obj->getamb(obj, &c);
	check_vec("texplane mode 0, left column", &c, "%.6f",
	    "0.000000 0.781250 0.000000");
	obj->getdiff(obj, &c);
	check_vec("texplane mode 0, diffuse", &c, "%.6f",
	    "0.000000 1.562500 0.000000");
	vec_set(&base, 4, 0.2, 5);		/* j 0: the red bottom row */
	obj->hits(&base, &down, obj);
	obj->getamb(obj, &c);
	check_vec("texplane mode 0, bottom row", &c, "%.6f",
	    "0.996094 0.000000 0.000000");
	vec_set(&base, 8, 4, 5);		/* the far corner: clamped to (15, 7) */
	obj->hits(&base, &down, obj);
	obj->getamb(obj, &c);
	check_vec("texplane mode 0, clamped corner", &c, "%.6f",
	    "0.996094 0.996094 0.996094");
	model_free(m);
	/*
	 * Mode 1 tiles one texel per camera pixel: pixel size 8 / 20 = 0.4 by
	 * 6 / 10 = 0.6, so x = 16 * 0.4 + 0.1 is column 0 again.
	 */
	m = load(CAM "material w { ambient 1 1 1 } texture t { filename "
	    "scenes/textures/checker.ppm } texplane p { material w normal 0 0 1 "
	    "point 0 0 -2 xdir 1 0 0 dimensions 100 100 texname t mode 1 }");
	obj = nth_object(m, 0);
	vec_set(&base, 6.5, 2, 5);
	obj->hits(&base, &down, obj);
	obj->getamb(obj, &c);
	check_vec("texplane mode 1 wraps around", &c, "%.6f",
	    "0.000000 0.781250 0.000000");
	model_free(m);
}

static void
test_projector(void)
{
	vec_t eye = {0, 0, 0}, dir;
	drgb_t pix;
	model_t *m;

	/*
	 * A projector at the origin shines checker.ppm through the 8 x 4
	 * slide at z = -1 (from (-4, -2)) onto a wall at z = -2.  Straight
	 * ahead, the slide's point (4, 2) is texel (8, 4): white, 255 / 256.
	 */
	m = load(CAM "material w { diffuse 2 2 2 } plane p { material w normal "
	    "0 0 1 point 0 0 -2 } texture t { filename scenes/textures/checker.ppm }"
	    " projector j { location 0 0 0 emissivity 2 2 2 point -4 -2 -1 "
	    "normal 0 0 1 xdir 1 0 0 dimensions 8 4 texname t mode 0 }");
	vec_set(&dir, 0, 0, -1);
	light_at(m, nth_object(m, 0), eye, dir, &pix);
	check_vec("projector straight ahead", &pix, "%.6f",
	    "1.992188 1.992188 1.992188");
	/* Outside the slide (x beyond 4 at z = -1): dark. */
	vec_set(&dir, 5, 0, -1);
	vec_unit(&dir, &dir);
	light_at(m, nth_object(m, 0), eye, dir, &pix);
	check_vec("projector outside its slide", &pix, "%.6f",
	    "0.000000 0.000000 0.000000");
	model_free(m);
}

int
main(int argc, char **argv)
{
	if (argc == 3 && strcmp(argv[1], "--bvh-bytes") == 0)
		return bvh_bytes_of(argv[2]);
	if (argc == 3 && strcmp(argv[1], "--parse") == 0)
		return parse_rate(argv[2]);
	test_vectors();
	test_camera();
	test_sphere();
	test_plane();
	test_quantise();
	test_random();
	test_lights();
	test_spotlight();
	test_fplane();
	test_tplane();
	test_triangle();
	test_revsurf();
	test_revsurf_height_state();
	test_jitter_width();
	test_knife_decisions();
	test_trace();
	test_texture();
	test_projector();
	test_arith();
	test_scan_strtod();
	test_dump_fixed();
	test_dump_lines();
	test_cull();
	test_plane_culls();
	test_view_constants();
	test_crew();
	test_bvh();
	test_lightbuf();
	test_png();
	printf("unit: %d passed, %d failed\n", passed, failed);
	return failed != 0;
}
