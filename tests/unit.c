/*
 * tests/unit.c - unit tests of the vector functions, the camera, the hits
 * functions and quantisation, against the course's test vectors (docs/rules.md; printed
 * to the digits the course prints) and hand-computed values; CRC-32 and
 * Adler-32 of out/png.c against their published check values.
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

static int passed, failed;

/* Count a check; print it when it fails. */
static void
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
static void
check_vec(const char *what, const vec_t *v, const char *fmt, const char *want)
{
	char got[128], f3[64];

	snprintf(f3, sizeof(f3), "%s %s %s", fmt, fmt, fmt);
	snprintf(got, sizeof(got), f3, v->x, v->y, v->z);
	check(strcmp(got, want) == 0, what, got, want);
}

/* Check that the number x printed with fmt reads want. */
static void
check_num(const char *what, double x, const char *fmt, const char *want)
{
	char got[64];

	snprintf(got, sizeof(got), fmt, x);
	check(strcmp(got, want) == 0, what, got, want);
}

/* Check two numbers for exact equality. */
static void
check_exact(const char *what, double got, double want)
{
	char g[64], w[64];

	snprintf(g, sizeof(g), "%.17g", got);
	snprintf(w, sizeof(w), "%.17g", want);
	check(got == want, what, g, w);
}

/* Load a scene from text; abort the tests if it does not load. */
static model_t *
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
static object_t *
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

#define CAM "camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 } "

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

/* A number in lo .. hi from a small generator of the tests' own. */
static double
uniform(unsigned long *state, double lo, double hi)
{
	*state = *state * 6364136223846793005UL + 1442695040888963407UL;
	return lo + (hi - lo) * (double)((*state >> 11) & 0xFFFFFFFFFFFFUL) /
	    (double)0xFFFFFFFFFFFFUL;
}

/*
 * Does obj's test store something (or hit) although the hierarchy would
 * skip it as storing nothing?  *skipped counts the tests it would skip.
 */
static int
stored_anyway(model_t *m, object_t *obj, vec_t *base, vec_t *dir,
    int *skipped)
{
	vec_t mark = {12345, -6789, 4242};
	double t;

	if (!bvh_stores_nothing(m, obj, base, dir))
		return 0;
	(*skipped)++;
	obj->hitloc = mark;
	obj->normal = mark;
	obj->normal_due = NULL;
	t = obj->hits(base, dir, obj);
	return t > 0 || memcmp(&obj->hitloc, &mark, sizeof(mark)) != 0 ||
	    memcmp(object_normal(obj), &mark, sizeof(mark)) != 0;
}

/* A random unit vector, and in *perp a unit vector across it. */
static void
random_axes(unsigned long *seed, vec_t *d, vec_t *perp)
{
	vec_t any;

	do
		vec_set(d, uniform(seed, -1, 1), uniform(seed, -1, 1),
		    uniform(seed, -1, 1));
	while (vec_len(d) < 0.1);
	vec_unit(d, d);
	vec_set(&any, d->y, d->z, -d->x);	/* not along d */
	vec_cross(d, &any, perp);
	vec_unit(perp, perp);
}

/*
 * The spheres' quick test (cull.c): whenever it says a ray misses,
 * sphere_hits returns -1 and stores nothing.  The rays graze the spheres,
 * passing within some ulps of their radius (where the two arithmetics
 * disagree on the rounding), and at a hundredth outside, which the test
 * must call misses for the spheres that are not tiny beside their
 * distance, or it would save nothing (for a tiny one the rounding of
 * |V|^2 - (V.d)^2 may exceed a hundredth of r^2, and no answer is right).
 */
static void
test_cull(void)
{
	static const char *spheres[] = {
		"center 4 3 -5 radius 2", "center 1000 -2000 -3000 radius 0.001",
		"center 0.001 0.002 -0.003 radius 1e-5", "center 5 5 -5 radius 1e4",
	};
	vec_t mark = {12345, -6789, 4242}, d, perp, at, base;
	unsigned long seed = 777;
	char text[512], got[64];
	int k, i, claimed = 0, wrong = 0, clear = 0, clear_claimed = 0;

	for (k = 0; k < 4; k++) {
		model_t *m;
		object_t *obj;
		sphere_t *sp;

		snprintf(text, sizeof(text), CAM "material g { diffuse 1 1 1 } "
		    "sphere s { material g %s }", spheres[k]);
		m = load(text);
		obj = nth_object(m, 0);
		sp = obj->priv;
		for (i = 0; i < 20000; i++) {
			int far = i % 4 == 0, big = sp->radius >= 1;
			double s = far ? 1.01 : 1 + (double)(i % 129 - 64) *
			    DBL_EPSILON;
			double back = uniform(&seed, 1, 50) * (sp->radius + 1);

			random_axes(&seed, &d, &perp);
			vec_scale(sp->radius * s, &perp, &at);
			vec_sum(&sp->center, &at, &at);
			vec_scale(-back, &d, &base);
			vec_sum(&at, &base, &base);
			clear += far && big;
			if (!sphere_misses(&base, &d, obj))
				continue;
			claimed++;
			clear_claimed += far && big;
			obj->hitloc = mark;
			obj->normal_due = NULL;
			if (obj->hits(&base, &d, obj) != -1 ||
			    memcmp(&obj->hitloc, &mark, sizeof(mark)) != 0)
				wrong++;
		}
		model_free(m);
	}
	snprintf(got, sizeof(got), "%d of %d", wrong, claimed);
	check(wrong == 0, "cull: sphere_misses only where sphere_hits stores "
	    "nothing", got, "0");
	snprintf(got, sizeof(got), "%d of %d", clear_claimed, clear);
	check(clear_claimed == clear, "cull: rays a hundredth outside a sphere "
	    "are misses", got, "all");
}

/* What test_plane_culls counts: claims, wrong claims, clear cases claimed. */
struct cull_count {
	int claimed, wrong, clear, clear_claimed;
};

/*
 * Ask the plane culls of cull.c about the ray from base along dir, with
 * limit; clear says the answer must be "rejects".  A claimed miss must
 * store nothing, a claimed reject must find no distance in (0, limit].
 */
static void
plane_cull_case(object_t *obj, vec_t *base, vec_t *dir, double limit,
    int clear, struct cull_count *c)
{
	vec_t mark = {12345, -6789, 4242};
	double t;

	c->clear += clear;
	if (obj->misses(base, dir, obj)) {
		c->claimed++;
		obj->hitloc = mark;
		if (obj->hits(base, dir, obj) != -1 ||
		    memcmp(&obj->hitloc, &mark, sizeof(mark)) != 0)
			c->wrong++;
	}
	if (!obj->rejects(base, dir, obj, limit))
		return;
	c->claimed++;
	c->clear_claimed += clear;
	t = obj->hits(base, dir, obj);
	if (t > 0 && t <= limit)
		c->wrong++;
}

/*
 * The planes' quick tests (cull.c) near every edge of their answers: hit
 * points within some ulps of z = PLANE_Z_TOL and of a rectangle's sides,
 * limits within some ulps of the distance, and bases almost on the plane
 * far from the origin, where N.base is the difference of large terms.
 * Every claim must hold, and the clear cases (a hundredth beyond an edge)
 * must be claimed.
 */
static void
test_plane_culls(void)
{
	static const char *objs[] = {
		"plane p { material g normal 0.3 -0.7 0.2 point 1 2 -3 }",
		"plane p { material g normal 1 1 0 point 0 0 0 }",
		"fplane f { material g normal 0.2 0.5 1 point 1 -2 -4 "
		    "xdir 1 0 0 dimensions 4 3 }",
		"fplane f { material g normal -0.6 0.1 0.8 point 300 -200 -50 "
		    "xdir 0 1 1 dimensions 0.001 2000 }",
		"tiled_plane t { material g altmaterial g normal 0.1 1 0.3 "
		    "point 0 -1 0 dimension 1 1 }",
	};
	unsigned long seed = 4711;
	struct cull_count c = {0, 0, 0, 0};
	char text[512], got[64];
	int k, i;

	for (k = 0; k < 5; k++) {
		model_t *m;
		object_t *obj;
		const plane_t *p;
		vec_t n, e1, e2, h, d, base, perp;

		snprintf(text, sizeof(text), CAM "material g { diffuse 1 1 1 } "
		    "%s", objs[k]);
		m = load(text);
		obj = nth_object(m, 0);
		p = obj->priv;
		n = p->normal;
		random_axes(&seed, &e1, &e2);
		vec_cross(&n, &e1, &e1);
		vec_unit(&e1, &e1);
		vec_cross(&n, &e1, &e2);
		for (i = 0; i < 20000; i++) {
			int kind = i % 4, off = i % 129 - 64, clear = 0;
			double s = 1 + off * DBL_EPSILON, back, limit = HUGE_VAL;

			random_axes(&seed, &d, &perp);
			if (vec_dot(&d, &n) > 0)
				vec_scale(-1, &d, &d);
			if (i % 8 < 2)	/* away from the plane (never clear) */
				vec_scale(-1, &d, &d);
			back = uniform(&seed, 0.5, 50);
			if (kind == 0 && obj->kind->bounds) {
				/* At a side of the rectangle, or a hundredth out. */
				const frame_t *f = obj->priv;
				double w = f->dims[0], v = f->dims[1], u;

				clear = i % 16 == 4;
				u = clear ? -0.01 * w : i % 3 ? w * s : off *
				    DBL_EPSILON * w;
				vec_scale(u, &f->row[0], &h);
				vec_scale(uniform(&seed, 0, v), &f->row[1], &e1);
				vec_sum(&h, &e1, &h);
				vec_sum(&h, &p->point, &h);
			} else if (kind == 0 || kind == 1) {
				/* At z = PLANE_Z_TOL, or above it. */
				double z;

				clear = i % 16 == 4 || i % 16 == 5;
				z = clear ? 0.5 : PLANE_Z_TOL * s;
				vec_scale(uniform(&seed, -5, 5), &e1, &h);
				vec_sum(&h, &p->point, &h);
				h.y = (p->ndotp - n.x * h.x - n.z * z) / n.y;
				h.z = z;
			} else if (kind == 2) {
				/* A limit within some ulps of the distance. */
				vec_scale(uniform(&seed, -5, 5), &e1, &h);
				vec_sum(&h, &p->point, &h);
				h.z = -fabs(h.z) - 1;
				h.y = (p->ndotp - n.x * h.x - n.z * h.z) / n.y;
				limit = back * s;
				if (i % 16 == 6) {
					limit = back / 2;
					clear = 1;
				}
			} else {
				/* A base almost on the plane, far away. */
				vec_scale(uniform(&seed, -1, 1) * 1e6, &e1, &h);
				vec_sum(&h, &p->point, &h);
				back = off * 1e-12;
			}
			vec_scale(-back, &d, &base);
			vec_sum(&h, &base, &base);
			plane_cull_case(obj, &base, &d, limit, clear, &c);
		}
		model_free(m);
	}
	snprintf(got, sizeof(got), "%d of %d", c.wrong, c.claimed);
	check(c.wrong == 0, "cull: plane misses and rejects claim only what "
	    "the hits functions do", got, "0");
	snprintf(got, sizeof(got), "%d of %d", c.clear_claimed, c.clear);
	check(c.clear_claimed == c.clear, "cull: a hundredth past an edge is "
	    "rejected", got, "all");
}

/*
 * What the spheres and the planar kinds keep for the camera's rays
 * (sphere_view, plane_view): a ray from the viewpoint itself must give
 * the same distance and hit point, bit for bit, as one from a copy of it.
 */
static void
test_view_constants(void)
{
	model_t *m = load("camera c { pixeldim 20 10 worlddim 8 6 viewpoint "
	    "4.1 3.3 5.7 } material g { diffuse 1 1 1 } "
	    "sphere s { material g center 4 3 -5 radius 2 } "
	    "sphere s2 { material g center 1.3 -0.2 -3.1 radius 0.7 } "
	    "plane p { material g normal 0.3 -0.7 0.2 point 1 2 -3 } "
	    "fplane f { material g normal 0.2 0.5 1 point 1 -2 -4 "
	    "xdir 1 0 0 dimensions 4 3 } "
	    "triangle t { material g vertex1 0 0 -2 vertex2 5 0 -3 "
	    "vertex3 2 4 -2.5 }");
	unsigned long seed = 99;
	vec_t copy = m->cam->view_point, d, perp, h0;
	int i, k, differ = 0, hits = 0;
	char got[64];

	for (i = 0; i < 2000; i++) {
		/* Towards a point among the objects. */
		vec_set(&perp, uniform(&seed, 0, 6), uniform(&seed, -1, 5),
		    uniform(&seed, -6, -2));
		vec_diff(&copy, &perp, &d);
		vec_unit(&d, &d);
		for (k = 0; k < m->nobj; k++) {
			object_t *obj = &m->objv[k];
			double t0 = obj->hits(&copy, &d, obj), t1;

			h0 = obj->hitloc;
			t1 = obj->hits(&m->cam->view_point, &d, obj);
			hits += t1 > 0;
			if (memcmp(&t0, &t1, sizeof(t0)) != 0 ||
			    memcmp(&h0, &obj->hitloc, sizeof(h0)) != 0)
				differ++;
		}
	}
	snprintf(got, sizeof(got), "%d of %d tests (%d hits)", differ,
	    2000 * m->nobj, hits);
	check(differ == 0 && hits > 1000, "the viewpoint's constants give "
	    "the bits of the full test", got, "0 differ, over 1000 hits");
	model_free(m);
}

/* A crew job for test_crew: count the calls of each thread number. */
static void
count_job(void *arg, int k)
{
	int *calls = arg;

	calls[k]++;	/* each thread writes its own element */
}

/*
 * The crew (crew.c): every thread of a render runs the job once, with its
 * own number; no crew, or one thread, is the caller alone.
 */
static void
test_crew(void)
{
	int calls[4] = {0, 0, 0, 0}, k, ok = 1;
	crew_t *c = crew_start(3, 1);
	char got[64];

	crew_run(c, count_job, calls);
	for (k = 0; k < 4; k++)
		ok &= calls[k] == (k < 3);
	snprintf(got, sizeof(got), "%d %d %d %d (size %d)", calls[0],
	    calls[1], calls[2], calls[3], crew_size(c));
	check(ok && crew_size(c) == 3, "crew: three threads run the job once "
	    "each", got, "1 1 1 0 (size 3)");
	crew_stop(c);
	calls[0] = 0;
	c = crew_start(1, 1);
	crew_run(c, count_job, calls);
	check(c == NULL && calls[0] == 1 && crew_size(c) == 1, "crew: one "
	    "thread is the caller alone", c ? "a crew" : "none", "none");
	crew_stop(c);
}

/* What test_bvh counts of its rays. */
struct probe {
	int hits, missed, stored, culled;
};

/*
 * Try the ray from base along dir on obj, whose box is b: a hit must meet
 * the box, and a test skipped as storing nothing must store nothing.
 */
static void
probe_ray(model_t *m, object_t *obj, const box_t *b, vec_t *base, vec_t *dir,
    struct probe *p)
{
	if (stored_anyway(m, obj, base, dir, &p->culled))
		p->stored++;
	if (obj->hits(base, dir, obj) > 0) {
		p->hits++;
		if (!bvh_box_test(b, base, dir, HUGE_VAL))
			p->missed++;
	}
}

/*
 * The hierarchy: its build (every bounded object in exactly one leaf,
 * every box inside the one above it, the planes on the side), the box test
 * at edges and with zero direction components, and the boxes conservative:
 * whenever a hits function returns a hit, the ray meets the object's box.
 */
static void
test_bvh(void)
{
	box_t b = {{0, 0, 0}, {1, 1, 1}, 0};
	vec_t base, dir, aim, to, centre[300];
	double radius[300];
	unsigned long seed = 12345;
	model_t *m;
	char text[65536];
	size_t len;
	struct probe p = {0, 0, 0, 0};
	int i, k;

	vec_set(&base, -1, 0.5, 0.5);
	vec_set(&dir, 1, 0, 0);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: along x, two "
	    "components zero", "miss", "hit");
	check(!bvh_box_test(&b, &base, &dir, 0.5), "box: beyond far",
	    "hit", "miss");
	vec_set(&dir, -0.0, -0.0, -1);
	vec_set(&base, 0.5, 0.5, 3);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: along -z, -0 "
	    "components", "miss", "hit");
	vec_set(&base, 1.5, 0.5, 3);
	check(!bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: parallel, "
	    "outside", "hit", "miss");
	vec_set(&base, 0.5, 0.5, -3);
	check(!bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: behind the "
	    "base", "hit", "miss");
	vec_set(&base, 0.25, 0.75, 0.5);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: base inside",
	    "miss", "hit");
	vec_set(&base, -1, -1, -1);
	vec_set(&dir, 1, 1, 1);
	vec_unit(&dir, &dir);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: through a corner",
	    "miss", "hit");
	vec_set(&base, -1, 0, 2);
	vec_set(&dir, 1, 0, -1);
	vec_unit(&dir, &dir);
	check(bvh_box_test(&b, &base, &dir, HUGE_VAL), "box: through an edge",
	    "miss", "hit");

	/* A scene of every bounded kind, ties and nests among the spheres. */
	len = (size_t)snprintf(text, sizeof(text), CAM "material d { ambient 1 "
	    "1 1 } plane p { material d normal 0 1 0 point 0 0 0 } "
	    "fplane f { material d normal 0 0.3 1 point 1 1 -6 xdir 1 0 0 "
	    "dimensions 2 1.5 } triangle t { material d vertex1 0 0 -5 "
	    "vertex2 3 0 -6 vertex3 1 3 -7 } revsurf r { material d surfer 2 "
	    "base 6 0 -5 direction 0 1 0.2 height 3 } revsurf c { material d "
	    "surfer 1 base 2 0 -9 direction 0 1 0 height 6 } ");
	for (i = 0; i < 300; i++) {
		vec_set(&centre[i], floor(uniform(&seed, 0, 8) * 1000) / 1000,
		    floor(uniform(&seed, -1, 6) * 1000) / 1000,
		    floor(uniform(&seed, -10, -0.5) * 1000) / 1000);
		radius[i] = floor(uniform(&seed, 0.01, 1.2) * 1000) / 1000 + 0.001;
		len += (size_t)snprintf(text + len, sizeof(text) - len,
		    "sphere s%d { material d center %.3f %.3f %.3f radius "
		    "%.3f } ", i, centre[i].x, centre[i].y, centre[i].z,
		    radius[i]);
	}
	len += (size_t)snprintf(text + len, sizeof(text) - len, "sphere twin "
	    "{ material d center 4 3 -5 radius 1 } sphere twin2 { material d "
	    "center 4 3 -5 radius 1 } sphere big { material d center 4 3 -5 "
	    "radius 9 }");
	m = load(text);
	check(bvh_check(m) == 0, "bvh: each bounded object in one leaf, boxes "
	    "nested, planes on the side", "broken", "sound");
	/*
	 * Rays from random bases at random points of each object, and some
	 * aimed past a sphere's rim (grazing): a hit always meets the box.
	 */
	for (k = 0; k < m->nobj; k++) {
		object_t *obj = &m->objv[k];

		if (obj->kind->bounds == NULL)
			continue;
		obj->kind->bounds(obj, bvh_reach(m->bvh), &b);
		for (i = 0; i < 400; i++) {
			vec_set(&base, uniform(&seed, -3, 11), uniform(&seed,
			    -3, 9), uniform(&seed, -12, 6));
			vec_set(&aim, uniform(&seed, b.lo.x, b.hi.x),
			    uniform(&seed, b.lo.y, b.hi.y), uniform(&seed,
			    b.lo.z, b.hi.z));
			if (i % 4 == 0)
				aim.x = i % 8 ? b.hi.x : b.lo.x;
			vec_diff(&base, &aim, &to);
			vec_unit(&to, &dir);
			if (i % 2)
				dir.y = -dir.y;	/* rays that miss too */
			probe_ray(m, obj, &b, &base, &dir, &p);
		}
	}
	check(p.culled > 1000 && p.stored == 0, "bvh: a test skipped as "
	    "storing nothing stores nothing", p.stored ? "it stored" :
	    "too few skipped", "none stored");
	check(p.hits > 1000 && p.missed == 0, "bvh: every hit meets its "
	    "object's box", p.missed ? "a box missed" : "too few hits",
	    "none missed");
	/*
	 * Grazing rays, across each axis just inside the rim of each sphere
	 * (from the scene's own numbers, not its box): they meet the sphere
	 * where its box is tightest.
	 */
	memset(&p, 0, sizeof(p));
	for (k = 0; k < 300; k++) {
		object_t *obj = &m->objv[5 + k];
		double *a;

		obj->kind->bounds(obj, bvh_reach(m->bvh), &b);
		for (i = 0; i < 36; i++) {
			int axis = i % 3, across = (axis + 1 + i / 18) % 3;
			double s = (i / 3 % 2 ? -1 : 1) * (1 - pow(10, -(4 +
			    2 * (i / 6 % 3))));

			aim = centre[k];
			a = axis == 0 ? &aim.x : axis == 1 ? &aim.y : &aim.z;
			*a += s * radius[k];
			vec_set(&dir, across == 0, across == 1, across == 2);
			vec_scale(-30, &dir, &to);
			vec_sum(&aim, &to, &base);
			probe_ray(m, obj, &b, &base, &dir, &p);
		}
	}
	check(p.hits > 500 && p.missed == 0, "bvh: every grazing hit meets its "
	    "object's box", p.missed ? "a box missed" : "too few hits",
	    "none missed");
	check(p.stored == 0, "bvh: no grazing test skipped as storing nothing "
	    "stores", "it stored", "none stored");
	check(bvh_bytes(m->bvh) + lightbuf_bytes(m->viewbuf) <= 100 *
	    (size_t)m->nobj, "bvh: at most 100 bytes per object, the "
	    "viewpoint's buffer included", "more", "at most 100");
	model_free(m);
}

/* Is object obj in the lists? */
static int
listed(const lb_lists_t *lists, int obj)
{
	int k, i;

	for (k = 0; k <= LB_LEVELS; k++)
		for (i = 0; i < lists->n[k]; i++)
			if (lists->list[k][i] == obj)
				return 1;
	return 0;
}

/* How many entries the lists hold. */
static int
lists_length(const lb_lists_t *lists)
{
	int k, n = 0;

	for (k = 0; k <= LB_LEVELS; k++)
		n += lists->n[k];
	return n;
}

/*
 * Does every bounded object that the shadow ray from p to the light at
 * "at" may hit appear in the lists of its buffer lb for p?  Counts the hits checked and the lists'
 * lengths; 1 when one is left out.
 */
static int
shadow_left_out(model_t *m, const struct lightbuf_type *lb, const vec_t *at,
    const vec_t *p, const object_t *self, int *checked, long *length)
{
	lb_lists_t lists;
	vec_t to, ldir, base;
	double dist;
	int k, out = 0;

	vec_diff(p, at, &to);
	dist = vec_len(&to);
	vec_scale(1 / dist, &to, &ldir);
	if (lightbuf_lists(lb, p, &lists) < 0)
		return 0;
	*length += lists_length(&lists);
	for (k = 0; k < m->nobj; k++) {
		object_t *obj = &m->objv[k];
		double t;

		if (obj == self || obj->kind->bounds == NULL)
			continue;
		base = *p;
		t = obj->hits(&base, &ldir, obj);
		if (t > 0 && t < dist) {
			(*checked)++;
			if (!listed(&lists, k))
				out = 1;
		}
	}
	return out;
}

/*
 * Does every bounded object that the camera ray along dir may hit appear
 * in the lists of the viewpoint's buffer lb for dir?
 */
static int
camera_left_out(model_t *m, const struct lightbuf_type *lb, const vec_t *dir,
    int *checked, long *length)
{
	lb_lists_t lists;
	vec_t base = m->cam->view_point;
	int k, out = 0;

	if (lightbuf_ray_lists(lb, &base, dir, &lists) < 0)
		return 0;
	*length += lists_length(&lists);
	for (k = 0; k < m->nobj; k++) {
		object_t *obj = &m->objv[k];
		double t;

		if (obj->kind->bounds == NULL)
			continue;
		base = m->cam->view_point;
		t = obj->hits(&base, (vec_t *)dir, obj);
		if (t > 0) {
			(*checked)++;
			if (!listed(&lists, k))
				out = 1;
		}
	}
	return out;
}

/*
 * Check buffers made for the scene text's viewpoint and lights, whatever
 * the budget of lightbuf_build: every object a shadow ray may hit is in
 * the lists of its point, and every object a camera ray may hit in the
 * viewpoint's lists; the lists are short.  The rays are aimed at random
 * points of the objects, grazing their rims, along an axis and along an
 * edge of the cube; the shadow rays start at the camera rays' hits, and
 * at points on the cube's edges from the light.
 */
static void
check_buffers(const char *text, const char *what)
{
	unsigned long seed = 11;
	model_t *m = load(text);
	struct lightbuf_type *view, *lb[4];
	light_t *lt[4];
	link_t *l;
	vec_t p, aim, to, dir, base;
	int i, k, j, out = 0, checked = 0, rays = 0, nl = 0, made;
	long length = 0;
	size_t bytes;
	char name[100];

	view = bvh_light_buffer(m, &m->cam->view_point, SIZE_MAX);
	made = view != NULL;
	for (l = m->lights->head; l && nl < 4; l = l->next, nl++) {
		lt[nl] = l->item;
		lb[nl] = bvh_light_buffer(m, &lt[nl]->location, SIZE_MAX);
		made += lb[nl] != NULL;
	}
	snprintf(name, sizeof(name), "lightbuf, %s: the buffers are made",
	    what);
	check(made == nl + 1, name, "not all", "all");
	bytes = bvh_bytes(m->bvh) + lightbuf_bytes(m->viewbuf);
	for (l = m->lights->head; l; l = l->next)
		bytes += lightbuf_bytes(((light_t *)l->item)->buf);
	snprintf(name, sizeof(name), "lightbuf, %s: the scene's hierarchy and "
	    "buffers hold at most 100 bytes per object", what);
	check(bytes <= 100 * (size_t)m->nobj, name, "more", "at most 100");
	for (i = 0; i < 6000 && made == nl + 1; i++) {
		object_t *obj = &m->objv[(size_t)i % (size_t)m->nobj];
		box_t b;
		int hit;

		obj->kind->bounds(obj, bvh_reach(m->bvh), &b);
		vec_set(&aim, uniform(&seed, b.lo.x, b.hi.x), uniform(&seed,
		    b.lo.y, b.hi.y), uniform(&seed, b.lo.z, b.hi.z));
		if (i % 3 == 0)
			aim.x = i % 2 ? b.hi.x : b.lo.x;	/* the rim */
		vec_diff(&m->cam->view_point, &aim, &to);
		vec_unit(&to, &dir);
		if (i % 10 == 1)
			vec_set(&dir, 0, 0, -1);	/* along an axis */
		if (i % 10 == 2)
			vec_set(&dir, sqrt(0.5), -0.0, -sqrt(0.5)); /* an edge */
		rays++;
		out += camera_left_out(m, view, &dir, &checked, &length);
		base = m->cam->view_point;
		hit = obj->hits(&base, &dir, obj) > 0;
		p = hit ? obj->hitloc : aim;
		for (j = 0; j < nl; j++) {
			const vec_t *at = &lt[j]->location;

			rays++;
			out += shadow_left_out(m, lb[j], at, &p, hit ? obj :
			    NULL, &checked, &length);
			k = i % 4;
			vec_set(&aim, at->x + (k & 1 ? 3 : -3), at->y + 0.5 * k,
			    at->z + (k & 2 ? 3 : -3));
			rays++;
			out += shadow_left_out(m, lb[j], at, &aim, NULL,
			    &checked, &length);
		}
	}
	snprintf(name, sizeof(name), "lightbuf, %s: every object a ray may "
	    "hit is in its lists", what);
	check(out == 0 && checked > 5000, name, out ? "one left out" :
	    "too few hits", "none left out");
	snprintf(name, sizeof(name), "lightbuf, %s: the lists are short", what);
	check(length < (long)rays * m->nobj / 4, name, "long", "under a "
	    "quarter of the objects");
	lightbuf_free(view);
	for (j = 0; j < nl; j++)
		lightbuf_free(lb[j]);
	model_free(m);
}

/*
 * The light buffers (lightbuf.c), of a scene of every bounded kind and
 * 200 spheres, with lights in a sphere, on the diagonal of one (it spans
 * two faces of the cube), among the objects and far away.
 */
static void
test_lightbuf(void)
{
	static char text[40000];
	unsigned long seed = 7;
	size_t len;
	int i;

	len = (size_t)snprintf(text, sizeof(text), "camera c { pixeldim 20 10 "
	    "worlddim 8 6 viewpoint 4 3 5 } material d { ambient 1 1 1 } "
	    "fplane f { material d normal 0 0.3 1 point 1 1 -6 xdir 1 0 0 "
	    "dimensions 2 1.5 } triangle t { material d vertex1 0 0 -5 "
	    "vertex2 3 0 -6 vertex3 1 3 -7 } revsurf r { material d surfer 2 "
	    "base 6 0 -5 direction 0 1 0.2 height 3 } sphere shell { material "
	    "d center 2 4 -4 radius 0.7 } sphere diag { material d center 6 2 "
	    "-6 radius 0.8 } sphere big { material d center 4 3 -30 radius 12 "
	    "} ");
	for (i = 0; i < 200; i++)
		len += (size_t)snprintf(text + len, sizeof(text) - len, "sphere "
		    "s%d { material d center %.3f %.3f %.3f radius %.3f } ", i,
		    uniform(&seed, 0, 8), uniform(&seed, -1, 6),
		    uniform(&seed, -10, -0.5), uniform(&seed, 0.01, 0.6));
	snprintf(text + len, sizeof(text) - len, "light in { location 2 4 -4 "
	    "emissivity 1 1 1 } light edge { location 9 2 -3 emissivity 1 1 1 "
	    "} light among { location 4 2.5 -5 emissivity 1 1 1 } light far { "
	    "location 100 80 60 emissivity 1 1 1 }");
	check_buffers(text, "four lights");
}

/*
 * The arithmetic of the build (docs/rules.md, "The
 * arithmetic"), through the project's own code: results that differ between
 * x87 extended evaluation, rounded where stored, and double evaluation.
 * RAY_ARITH (set by the makefile) says which the build must have.
 */
static void
test_arith(void)
{
	const char *want = getenv("RAY_ARITH");
	int x87;
	/* volatile: the compiler must not fold the sum in its own arithmetic. */
	volatile double big = 1e16;
	vec_t a = {0, 1, 0}, ones = {1, 1, 1}, r = {2.0, 0, 0};
	irgb_t texels[200];
	texture_t tex;
	camera_t cam;
	frame_t f;
	drgb_t texel;

#if defined(__i386__) || defined(__x86_64__)
	x87 = want == NULL || strcmp(want, "double") != 0;
#else
	x87 = want != NULL && strcmp(want, "x87") == 0;
#endif
	/* 1e16 + 1 is exact in a 64-bit mantissa, not in a 53-bit one. */
	a.x = big;
	a.z = -big;
	check_exact(x87 ? "x87 arithmetic: vec_dot keeps 1e16 + 1 extended" :
	    "double arithmetic: vec_dot rounds 1e16 + 1", vec_dot(&a, &ones),
	    x87 ? 1 : 0);
	/*
	 * texplane2's knife edge: r.x = 2.0 over the stored pixel size
	 * 8 / 640 = 0.01250000000000000069 is 159.99999999999999112 extended
	 * (texel 159) and 160 when rounded to a double.
	 */
	memset(&tex, 0, sizeof(tex));
	memset(&cam, 0, sizeof(cam));
	memset(&f, 0, sizeof(f));
	memset(texels, 0, sizeof(texels));
	texels[159].r = 255;
	tex.size[0] = 200;
	tex.size[1] = 1;
	tex.texels = texels;
	cam.pixel_dim[0] = 640;
	cam.pixel_dim[1] = 480;
	cam.world_dim[0] = 8;
	cam.world_dim[1] = 6;
	texture_texel(&tex, 1, &f, &cam, &r, &texel);
	check_num(x87 ? "x87 arithmetic: tile texel of r.x = 2.0 is 159" :
	    "double arithmetic: tile texel of r.x = 2.0 is 160", texel.x,
	    "%.6f", x87 ? "0.996094" : "0.000000");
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

/* Check an unsigned 32-bit value. */
static void
check_hex(const char *what, unsigned long got, unsigned long want)
{
	char g[32], w[32];

	snprintf(g, sizeof(g), "0x%08lx", got);
	snprintf(w, sizeof(w), "0x%08lx", want);
	check(got == want, what, g, w);
}

static void
test_png(void)
{
	static unsigned char ff[100000];
	const unsigned char *digits = (const unsigned char *)"123456789";
	const unsigned char *wiki = (const unsigned char *)"Wikipedia";
	char name[64];
	static const char *const names[] = {"a.png", "A.PNG", "x/b.Png"};
	static const char *const others[] = {"a.ppm", "png", "a.png.ppm",
	    "apng", ""};
	size_t i;

	/* The check values of CRC-32 (ISO-HDLC) and Adler-32. */
	check_hex("crc32 of \"123456789\"", png_crc32(0, digits, 9),
	    0xcbf43926UL);
	check_hex("crc32 in two calls", png_crc32(png_crc32(0, digits, 4),
	    digits + 4, 5), 0xcbf43926UL);
	check_hex("crc32 of nothing", png_crc32(0, digits, 0), 0);
	check_hex("crc32 of the IEND chunk type", png_crc32(0,
	    (const unsigned char *)"IEND", 4), 0xae426082UL);
	check_hex("adler32 of \"Wikipedia\"", png_adler32(1, wiki, 9),
	    0x11e60398UL);
	check_hex("adler32 in two calls", png_adler32(png_adler32(1, wiki, 3),
	    wiki + 3, 6), 0x11e60398UL);
	check_hex("adler32 of nothing", png_adler32(1, wiki, 0), 1);
	/* 100000 bytes of 0xff: the sums wrap many times (values of zlib). */
	memset(ff, 0xff, sizeof(ff));
	check_hex("adler32 of 100000 bytes 0xff", png_adler32(1, ff,
	    sizeof(ff)), 0x149a302cUL);
	check_hex("crc32 of 100000 bytes 0xff", png_crc32(0, ff, sizeof(ff)),
	    0x68c6cec4UL);
	for (i = 0; i < sizeof(names) / sizeof(names[0]); i++) {
		snprintf(name, sizeof(name), "png_name(\"%s\")", names[i]);
		check(png_name(names[i]) == 1, name, "0", "1");
	}
	for (i = 0; i < sizeof(others) / sizeof(others[0]); i++) {
		snprintf(name, sizeof(name), "png_name(\"%s\")", others[i]);
		check(png_name(others[i]) == 0, name, "1", "0");
	}
}

/*
 * tests/unit --bvh-bytes scene.txt: the hierarchy's memory per object of
 * the scene (make bench prints it).
 */
static int
bvh_bytes_of(const char *path)
{
	char err[ERR_LEN], *text;
	const char *dirs[2] = {".", NULL};
	model_t *m;
	link_t *l;
	size_t len, buffers;

	if (model_read_file(path, &text, &len, err) < 0 ||
	    (m = model_load(path, dirs, text, len, err)) == NULL) {
		fprintf(stderr, "unit: %s\n", err);
		return 1;
	}
	printf("%d objects, %zu bytes of hierarchy, %.1f bytes per object",
	    m->nobj, bvh_bytes(m->bvh), (double)bvh_bytes(m->bvh) / m->nobj);
	buffers = lightbuf_bytes(m->viewbuf);
	for (l = m->lights->head; l; l = l->next)
		buffers += lightbuf_bytes(((light_t *)l->item)->buf);
	printf("; light buffers %zu bytes, %.1f per object\n", buffers,
	    (double)buffers / m->nobj);
	model_free(m);
	free(text);
	return 0;
}

int
main(int argc, char **argv)
{
	if (argc == 3 && strcmp(argv[1], "--bvh-bytes") == 0)
		return bvh_bytes_of(argv[2]);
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
	test_trace();
	test_texture();
	test_projector();
	test_arith();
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
