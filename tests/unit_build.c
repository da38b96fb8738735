/*
 * tests/unit_build.c - unit tests of the build: that it computes in the
 * arithmetic the makefile chose (docs/rules.md, "The arithmetic"), through
 * the project's own code, and the CRC-32 and Adler-32 of out/png.c against
 * their published check values.  The checks are counted by tests/unit.c.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"
#include "tests/unit.h"

/*
 * The arithmetic of the build (docs/rules.md, "The
 * arithmetic"), through the project's own code: results that differ between
 * x87 extended evaluation, rounded where stored, and double evaluation.
 * RAY_ARITH (set by the makefile) says which the build must have.
 */
void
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

/* Check an unsigned 32-bit value. */
static void
check_hex(const char *what, unsigned long got, unsigned long want)
{
	char g[32], w[32];

	snprintf(g, sizeof(g), "0x%08lx", got);
	snprintf(w, sizeof(w), "0x%08lx", want);
	check(got == want, what, g, w);
}

void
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
 * build/tests/unit --parse FILE (tools/bench.py): the processor time of
 * reading the scene alone (model_read_scene), and then of the hierarchy
 * and of the light buffers made over what it read, one thread each, and
 * the rate of the first in MB of scene text a second.  0, or 1 with a
 * message.
 */
int
parse_rate(const char *path)
{
	const char *dirs[] = {".", NULL};
	char err[ERR_LEN];
	clock_t t0, t1, t2, t3;
	model_t *m;
	FILE *f = fopen(path, "rb");
	long size;
	int rc;

	if (f == NULL || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0) {
		fprintf(stderr, "unit: cannot measure %s\n", path);
		if (f)
			fclose(f);
		return 1;
	}
	fclose(f);
	t0 = clock();
	m = model_read_scene(path, dirs, SCENE_MIB, err);
	t1 = clock();
	if (m == NULL) {
		fprintf(stderr, "unit: %s\n", err);
		return 1;
	}
	rc = bvh_build(m, NULL);
	t2 = clock();
	if (rc == 0)
		bvh_buffers(m, NULL);
	t3 = clock();
	model_free(m);
	if (rc < 0) {
		fprintf(stderr, "unit: out of memory\n");
		return 1;
	}
	printf("parse %.3f s, %.1f MB/s; hierarchy %.3f s; light buffers "
	    "%.3f s (CPU, one thread)\n", (double)(t1 - t0) / CLOCKS_PER_SEC,
	    size / 1e6 / ((double)(t1 - t0) / CLOCKS_PER_SEC + 1e-9),
	    (double)(t2 - t1) / CLOCKS_PER_SEC,
	    (double)(t3 - t2) / CLOCKS_PER_SEC);
	return 0;
}

/*
 * scan_strtod gives strtod's double, bit for bit, and stops where it
 * stops: on the numbers scripts write (random decimals of every length
 * and sign), on the edges of its fast path (2^53, 19 digits, 22 places)
 * and on what it leaves to strtod.
 */
void
test_scan_strtod(void)
{
	static const char *const edges[] = {"0", "-0", "+0", "0.", ".5", "-.5",
	    "9007199254740992", "9007199254740993", "9007199254740992.5",
	    "1234567890123456789", "12345678901234567890", "0.1",
	    "0.0000000000000000000001", "0.00000000000000000000001",
	    "1e5", "1.5e-3", "0x1p3", "inf", "nan", "-", ".", "1.2.3", "12a",
	    "+-1", "000000000000000000000001.5", "3.14159265358979323846",
	    "1000000", "-999999.999999", "0.30000000000000004"};
	unsigned long state = 12345;
	char buf[64], *e1, *e2;
	size_t i;
	int bad = 0, n;

	for (i = 0; i < sizeof(edges) / sizeof(edges[0]); i++) {
		double a = scan_strtod(edges[i], &e1), b = strtod(edges[i], &e2);

		if (memcmp(&a, &b, sizeof(a)) != 0 || e1 != e2) {
			check(0, "scan_strtod is strtod", edges[i], "the same");
			bad++;
		}
	}
	for (n = 0; n < 200000; n++) {
		double a, b;
		int k, digits, places;

		state = state * 6364136223846793005UL + 1442695040888963407UL;
		digits = 1 + (int)(state >> 33) % 17;
		places = (int)(state >> 40) % (digits + 1);
		k = 0;
		if (state >> 63)
			buf[k++] = '-';
		for (i = 0; i < (size_t)digits; i++) {
			state = state * 6364136223846793005UL + 1442695040888963407UL;
			if ((int)i == digits - places)
				buf[k++] = '.';
			buf[k++] = (char)('0' + (state >> 40) % 10);
		}
		buf[k] = '\0';
		a = scan_strtod(buf, &e1);
		b = strtod(buf, &e2);
		if ((memcmp(&a, &b, sizeof(a)) != 0 || e1 != e2) && bad++ < 5)
			check(0, "scan_strtod is strtod", buf, "the same");
	}
	check(bad == 0, "scan_strtod is strtod on 200 000 decimals", bad ?
	    "differs" : "same", "same");
}

/*
 * Does dump_fixed write x as printf's "%6.1f" does, taking every finite x
 * below 2^52 in magnitude?  A failure is checked once.
 */
static int
fixed_is_printf(double x, int *bad)
{
	char a[64], b[400];
	int n = dump_fixed(a, x);

	if (n < 0 && isfinite(x) && fabs(x) < 4503599627370496.0) {
		if ((*bad)++ < 5)
			check(0, "dump_fixed takes", "no", "yes");
		return 0;
	}
	if (n < 0)
		return 1;
	a[n] = '\0';
	snprintf(b, sizeof(b), "%6.1f", x);
	if (strcmp(a, b) == 0)
		return 1;
	if ((*bad)++ < 5)
		check(0, "dump_fixed is %6.1f", a, b);
	return 0;
}

/*
 * dump_fixed, the model dump's "%6.1f": the edges (ties, which round to
 * even, signed zeros, the quick path's limits, subnormals, infinities,
 * NaN), the exact ties k/4 and numbers next to them, and random doubles
 * of every size.
 */
void
test_dump_fixed(void)
{
	static const double edges[] = {0.0, -0.0, 0.05, -0.05, 0.25, 0.75,
	    -0.25, 1.25, 0.15, 0.35, 99999.95, 4503599627370495.5,
	    4503599627370496.0, -4503599627370497.0, 1e300, -1e300, 4.9e-324,
	    -4.9e-324, 2.2250738585072014e-308, 0.049999999999999996,
	    123456.78, -1234567.85, 1e15, 1e22};
	unsigned long state = 4242;
	size_t i;
	int bad = 0, n, k;

	for (i = 0; i < sizeof(edges) / sizeof(edges[0]); i++)
		fixed_is_printf(edges[i], &bad);
	fixed_is_printf(HUGE_VAL, &bad);
	fixed_is_printf(-HUGE_VAL, &bad);
	fixed_is_printf(NAN, &bad);
	for (k = -4000; k <= 4000; k++) {
		double x = k / 4.0;

		fixed_is_printf(x, &bad);
		fixed_is_printf(nextafter(x, HUGE_VAL), &bad);
		fixed_is_printf(nextafter(x, -HUGE_VAL), &bad);
		fixed_is_printf(k / 20.0, &bad);
	}
	for (n = 0; n < 300000; n++) {
		uint64_t bits;
		double x;

		state = state * 6364136223846793005UL + 1442695040888963407UL;
		bits = (uint64_t)state;
		/* Exponents mostly near 1, where the dump's numbers are. */
		if (n % 2)
			bits = (bits & 0x800fffffffffffffULL) |
			    ((uint64_t)(1000 + (state >> 20) % 80) << 52);
		memcpy(&x, &bits, sizeof(x));
		fixed_is_printf(x, &bad);
	}
	check(bad == 0, "dump_fixed is printf's %6.1f on some 330 000 doubles",
	    bad ? "differs" : "same", "same");
}

/*
 * The dump's lines against fprintf's: numbers of the quick path, numbers
 * it leaves to printf (1e300, inf, NaN) and labels and names too long
 * for its buffer.
 */
void
test_dump_lines(void)
{
	char longname[400], got[2048], want[2048];
	vec_t v = {1.25, -0.04, 1e300}, w = {-7.5, HUGE_VAL, NAN};
	int ints[2] = {-12, 1234567};
	FILE *a = tmpfile(), *b = tmpfile();
	size_t ng, nw;

	if (a == NULL || b == NULL) {
		check(0, "tmpfile for the dump's lines", "none", "two files");
		return;
	}
	memset(longname, 'x', sizeof(longname) - 1);
	longname[sizeof(longname) - 1] = '\0';
	dump_vec(a, "center", &v);
	fprintf(b, "%-12s%6.1f%6.1f%6.1f \n", "center", v.x, v.y, v.z);
	dump_xyz(a, "xdir", &w, "\n");
	fprintf(b, "%-12s%6.1f%6.1f%6.1f\n", "xdir", w.x, w.y, w.z);
	dump_pair(a, longname, 0.25, 99999.95);
	fprintf(b, "%-12s%6.1f%6.1f\n", longname, 0.25, 99999.95);
	dump_num(a, "radius", -0.0);
	fprintf(b, "%-12s%6.1f \n", "radius", -0.0);
	dump_line(a, "pixel_dim", 2, NULL, ints, " \n");
	fprintf(b, "%-12s%6d%6d \n", "pixel_dim", ints[0], ints[1]);
	dump_head(a, "sphere", "s0");
	fprintf(b, "%-12s %s \n", "sphere", "s0");
	dump_head(a, "material", longname);
	fprintf(b, "%-12s %s \n", "material", longname);
	rewind(a);
	rewind(b);
	ng = fread(got, 1, sizeof(got) - 1, a);
	nw = fread(want, 1, sizeof(want) - 1, b);
	got[ng] = want[nw] = '\0';
	check(ng == nw && memcmp(got, want, ng) == 0, "the dump's lines are "
	    "fprintf's", got, want);
	fclose(a);
	fclose(b);
}
