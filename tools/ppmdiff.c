/*
 * tools/ppmdiff.c - are two PPM pictures the same, and where do they differ?
 *
 *   ppmdiff [-q] [-o diff.ppm|diff.png] a.ppm b.ppm
 *
 * Reads P6 and P3 with any valid header and compares pixels, not header
 * bytes.  Exits 0 when the pixels are equal, 1 when they differ (or the
 * sizes do), 2 when a file cannot be read.  y is counted as the course
 * counts it, 0 at the bottom; the file row is given too.  -o writes a
 * picture of the differences: the first image dimmed, differing pixels red,
 * as a PNG when its name ends in .png, else as a PPM; it is refused (exit
 * 2) when it is one of the two inputs.  The report ends with the command
 * that traces the first differing pixel (ray -p).
 */
#define _POSIX_C_SOURCE 200809L	/* fileno */

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

/* One image read from a file. */
struct image {
	const char *name;
	int w, h, maxval;
	irgb_t *px;
	file_id_t id;		/* the file it was read from */
};

/* Read the image called name; -1 with the message printed. */
static int
load(struct image *im, const char *name)
{
	char err[ERR_LEN];
	FILE *in = fopen(name, "rb");
	int rc;

	im->name = name;
	im->px = NULL;
	if (in == NULL) {
		fprintf(stderr, "ppmdiff: cannot open '%s': %s\n", name,
		    strerror(errno));
		return -1;
	}
	if (file_id_get(NULL, fileno(in), &im->id) < 0) {
		fprintf(stderr, "ppmdiff: cannot read '%s': %s\n", name,
		    strerror(errno));
		fclose(in);
		return -1;
	}
	rc = ppm_read(in, &im->w, &im->h, &im->maxval, &im->px, err,
	    sizeof(err));
	fclose(in);
	if (rc < 0) {
		fprintf(stderr, "ppmdiff: %s: %s\n", name, err);
		return -1;
	}
	return 0;
}

/* A channel value on the 0..255 scale. */
static int
level(const struct image *im, unsigned char v)
{
	return im->maxval == 255 ? v : (v * 255 + im->maxval / 2) / im->maxval;
}

/* The largest channel difference of pixel i. */
static int
pixel_diff(const struct image *a, const struct image *b, size_t i)
{
	const unsigned char *p = &a->px[i].r, *q = &b->px[i].r;
	int c, d, max = 0;

	for (c = 0; c < 3; c++) {
		d = abs(level(a, p[c]) - level(b, q[c]));
		if (d > max)
			max = d;
	}
	return max;
}

/*
 * The picture of the differences into a new array: the first image
 * dimmed, differing pixels red, the redder the larger the difference.
 * NULL when out of memory.
 */
static irgb_t *
diff_picture(const struct image *a, const struct image *b)
{
	size_t i, n = (size_t)a->w * (size_t)a->h;
	irgb_t *px = malloc(n * sizeof(*px));
	int d;

	if (px == NULL)
		return NULL;
	for (i = 0; i < n; i++) {
		d = pixel_diff(a, b, i);
		if (d) {
			px[i].r = 255;
			px[i].g = px[i].b = (unsigned char)(d > 127 ? 0 :
			    127 - d);
		} else {
			px[i].r = px[i].g = px[i].b = (unsigned char)((level(a,
			    a->px[i].r) + level(a, a->px[i].g) +
			    level(a, a->px[i].b)) / 12);
		}
	}
	return px;
}

/*
 * Write the picture of the differences to name, a PNG if the name ends in
 * .png, else a binary PPM; -1 on an error.
 */
static int
write_diff(const char *name, const struct image *a, const struct image *b)
{
	size_t n = (size_t)a->w * (size_t)a->h;
	irgb_t *px = diff_picture(a, b);
	FILE *out;
	int ok, saved;

	if (px == NULL) {
		fprintf(stderr, "ppmdiff: out of memory for '%s'\n", name);
		return -1;
	}
	out = fopen(name, "wb");
	if (out == NULL) {
		fprintf(stderr, "ppmdiff: cannot open '%s': %s\n", name,
		    strerror(errno));
		free(px);
		return -1;
	}
	if (png_name(name))
		ok = png_write(out, px, a->w, a->h) == 0;
	else
		ok = fprintf(out, "P6 %d %d 255\n", a->w, a->h) > 0 &&
		    fwrite(px, sizeof(*px), n, out) == n;
	saved = errno;
	if (fclose(out) != 0 && ok) {
		ok = 0;
		saved = errno;
	}
	free(px);
	if (!ok) {
		fprintf(stderr, "ppmdiff: cannot write '%s': %s\n", name,
		    strerror(saved));
		return -1;
	}
	return 0;
}

/*
 * Is the output name, by device and inode, one of the inputs a and b?
 * Then say so and return -1: writing it would destroy that input.
 */
static int
check_output(const char *name, const struct image *a, const struct image *b)
{
	const struct image *in;
	file_id_t out;

	if (file_id_get(name, -1, &out) < 0)
		return 0;	/* a new file */
	if (file_id_same(&out, &a->id))
		in = a;
	else if (file_id_same(&out, &b->id))
		in = b;
	else
		return 0;
	if (strcmp(name, in->name) == 0)
		fprintf(stderr, "ppmdiff: the output '%s' is an input itself\n",
		    name);
	else
		fprintf(stderr, "ppmdiff: the output '%s' is the input '%s' "
		    "itself\n", name, in->name);
	return -1;
}

/* Compare and report; returns the exit status. */
static int
compare(const struct image *a, const struct image *b, int quiet)
{
	size_t i, n = (size_t)a->w * (size_t)a->h, count = 0, first = 0;
	int x, y, max = 0, x0 = a->w, x1 = -1, y0 = a->h, y1 = -1;

	for (i = 0; i < n; i++) {
		int d = pixel_diff(a, b, i);

		if (d == 0)
			continue;
		if (count++ == 0)
			first = i;
		if (d > max)
			max = d;
		x = (int)(i % (size_t)a->w);
		y = a->h - 1 - (int)(i / (size_t)a->w);
		x0 = x < x0 ? x : x0;
		x1 = x > x1 ? x : x1;
		y0 = y < y0 ? y : y0;
		y1 = y > y1 ? y : y1;
	}
	if (count == 0) {
		if (!quiet)
			printf("same: %d x %d pixels\n", a->w, a->h);
		return 0;
	}
	if (quiet)
		return 1;
	x = (int)(first % (size_t)a->w);
	printf("differ: %zu of %zu pixels (%.3f%%), largest channel "
	    "difference %d\n", count, n, 100.0 * count / n, max);
	printf("first: x %d, y %d (file row %d): %s %d %d %d, %s %d %d %d\n",
	    x, a->h - 1 - (int)(first / (size_t)a->w),
	    (int)(first / (size_t)a->w), a->name, a->px[first].r,
	    a->px[first].g, a->px[first].b, b->name, b->px[first].r,
	    b->px[first].g, b->px[first].b);
	printf("box: x %d..%d, y %d..%d\n", x0, x1, y0, y1);
	printf("trace it: ray -p %d,%d scene.txt\n", x,
	    a->h - 1 - (int)(first / (size_t)a->w));
	return 1;
}

int
main(int argc, char **argv)
{
	const char *diffname = NULL, *names[2];
	struct image a, b;
	int i, nfiles = 0, quiet = 0, rc = 2;

	for (i = 1; i < argc; i++) {
		if (strcmp(argv[i], "-o") == 0 && i + 1 < argc)
			diffname = argv[++i];
		else if (strcmp(argv[i], "-q") == 0)
			quiet = 1;
		else if (nfiles < 2 && (argv[i][0] != '-' || argv[i][1] == 0))
			names[nfiles++] = argv[i];
		else
			nfiles = 3;
	}
	if (nfiles != 2) {
		fprintf(stderr, "usage: ppmdiff [-q] [-o diff.ppm|diff.png] "
		    "a.ppm b.ppm\n");
		return 2;
	}
	if (load(&a, names[0]) < 0)
		return 2;
	if (load(&b, names[1]) < 0)
		goto done;
	if (diffname && check_output(diffname, &a, &b) < 0)
		goto done;
	if (a.w != b.w || a.h != b.h) {
		printf("sizes differ: %s is %d x %d, %s is %d x %d\n", a.name,
		    a.w, a.h, b.name, b.w, b.h);
		rc = 1;
		goto done;
	}
	rc = compare(&a, &b, quiet);
	if (diffname && write_diff(diffname, &a, &b) < 0)
		rc = 2;
done:
	free(a.px);
	free(b.px);
	if (fclose(stdout) != 0)
		rc = 2;
	return rc;
}
