/*
 * tests/unit.c - unit tests of the vector functions, the camera, the hits
 * functions and quantisation, against the test vectors of SPEC.md (printed
 * to the digits the course prints) and hand-computed values.
 *
 * Prints one line per failure and "unit: N passed, M failed".
 */
#include <math.h>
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

/* sphere_hits for a ray from (4, 3, 5), against SPEC 4. */
static void
sphere_case(const char *what, const char *sphere, vec_t dir, const char *dist,
    const char *hit)
{
	char text[512];
	vec_t base = {4, 3, 5};
	model_t *m;
	object_t *obj;
	double t;

	snprintf(text, sizeof(text), "camera c { pixeldim 2 2 worlddim 1 1 "
	    "viewpoint 0 0 1 } material g { ambient 1 1 1 } sphere s { "
	    "material g %s }", sphere);
	m = load(text);
	obj = nth_object(m, 0);
	t = sphere_hits(&base, &dir, obj);
	check_num(what, t, "%.3f", dist);
	if (hit)
		check_vec(what, &obj->hitloc, "%.3f", hit);
	model_free(m);
}

static void
test_sphere(void)
{
	vec_t down = {0, 0, -1}, up = {0, 1, 0};

	sphere_case("sphere r 5", "center 4 3.25 -6 radius 5", down, "6.006",
	    "4.000 3.000 -1.006");
	sphere_case("sphere vertical ray", "center 4 3.25 -6 radius 5", up,
	    "-1.000", NULL);
	sphere_case("sphere r 3", "center 4 3.25 -6 radius 3", down, "8.010",
	    "4.000 3.000 -3.010");
	sphere_case("sphere r 4", "center 2 3 -8 radius 4", down, "9.536",
	    "4.000 3.000 -4.536");
	/* A tangent ray (disc = 0) is a miss: x = 4 touches radius 2 at x = 4. */
	sphere_case("sphere tangent", "center 2 3 -8 radius 2", down, "-1.000",
	    NULL);
	/* Entry at z = +1 (the sphere straddles z = 0): rejected. */
	sphere_case("sphere straddling z = 0", "center 4 3 -1 radius 2", down,
	    "-1.000", NULL);
	/* The sphere behind the viewpoint: the entry point has z > 0. */
	sphere_case("sphere behind the viewpoint", "center 4 3 9 radius 1",
	    down, "-1.000", NULL);
	/* From inside: the near root lies behind the base, at z = 7 > 0. */
	sphere_case("sphere around the base", "center 4 3 4 radius 3", down,
	    "-1.000", NULL);
}

/* plane_hits for a ray from (4, 3, 5), against SPEC 4. */
static void
plane_case(const char *what, const char *plane, vec_t dir, const char *dist,
    const char *hit)
{
	char text[512];
	vec_t base = {4, 3, 5};
	model_t *m;
	object_t *obj;
	double t;

	snprintf(text, sizeof(text), "camera c { pixeldim 2 2 worlddim 1 1 "
	    "viewpoint 0 0 1 } material g { ambient 1 1 1 } plane p { "
	    "material g %s }", plane);
	m = load(text);
	obj = nth_object(m, 0);
	t = plane_hits(&base, &dir, obj);
	check_num(what, t, "%.3f", dist);
	if (hit)
		check_vec(what, &obj->hitloc, "%.3f", hit);
	model_free(m);
}

static void
test_plane(void)
{
	vec_t down = {0, 0, -1}, up = {0, 1, 0}, slant = {0, -2.1, -1};

	vec_unit(&slant, &slant);
	plane_case("plane 1", "normal 0 0 1 point 3 2 -2", down, "7.000",
	    "4.000 3.000 -2.000");
	plane_case("plane 2", "normal 0 1 1 point 0 0 -7", down, "15.000",
	    "4.000 3.000 -10.000");
	plane_case("plane 2 hit at z = 0.161", "normal 0 1 1 point 0 0 -7",
	    slant, "-1.000", NULL);
	plane_case("plane parallel ray", "normal 0 0 1 point 3 2 -2", up,
	    "-1.000", NULL);
	plane_case("plane behind the base", "normal 0 0 1 point 3 2 9", down,
	    "-1.000", NULL);
	/* A hit at z = 0.005 is inside the 0.01 tolerance of planes. */
	plane_case("plane z tolerance", "normal 0 0 1 point 0 0 0.005", down,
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
}

int
main(void)
{
	test_vectors();
	test_camera();
	test_sphere();
	test_plane();
	test_quantise();
	test_random();
	printf("unit: %d passed, %d failed\n", passed, failed);
	return failed != 0;
}
