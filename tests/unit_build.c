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
