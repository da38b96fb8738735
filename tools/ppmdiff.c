/*
 * tools/ppmdiff.c - are two pictures the same, and where do they differ?
 *
 *   ppmdiff [-q] [-f N] [-o diff.ppm|diff.png] a b
 *
 * Reads PPM (P6, P3) and PGM (P5, P2) with any valid header and a maxval
 * up to 65535, and PNG (out/pngread.c), and compares pixels on the 0..255
 * scale, not file bytes.  Exits 0 when the pixels are equal (or differ by
 * at most N in every channel, with -f N), 1 when they differ (or the
 * sizes do), 2 when a file cannot be read or the command line is wrong.
 * y is counted as the course counts it, 0 at the bottom; the file row is
 * given too.  The report names the first differing pixel and the largest
 * difference.  -o writes a picture of the differences: the first image
 * dimmed, differing pixels red, as a PNG when its name ends in .png, else
 * as a PPM; it is refused (exit 2) when it is one of the two inputs.  The
 * report ends with the command that traces the first differing pixel.
 */
#define _POSIX_C_SOURCE 200809L	/* fileno */

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

#define USAGE "usage: ppmdiff [-q] [-f N] [-o diff.ppm|diff.png] a b\n"

static const char help[] = USAGE
    "  Compares the pixels of two pictures: PPM (P6, P3), PGM (P5, P2), any\n"
    "  maxval up to 65535, or PNG, on the 0..255 scale.  Exits 0 when they are\n"
    "  the same, 1 when they differ, 2 on trouble.\n"
    "  -q       quiet: print nothing, the exit status tells\n"
    "  -f N     tolerance: channel differences up to N (0 to 255) count as equal\n"
    "  -o FILE  write a picture of the differences (a PNG if FILE ends in .png)\n"
    "  -V, --version  print the version\n"
    "  -h, --help     print this help\n";

static const char try_help[] = "Try 'ppmdiff -h' for more.\n";

/*
 * How to run ray from here, for the hint a student pastes: ./ray when the
 * current folder has one (the lab's folder before make install), else ray.
 */
static const char *
ray_command(void)
{
	FILE *f = fopen("ray", "rb");

	if (f == NULL)
		return "ray";
	fclose(f);
	return "./ray";
}

/* One image read from a file. */
struct image {
	const char *name;
	int w, h;
	irgb_t *px;		/* on the 0..255 scale */
	file_id_t id;		/* the file it was read from */
};

/*
 * The whole of the open file in, into a new buffer *data of *len bytes;
 * -1 with errno set when it cannot be read or memory runs out.
 */
static int
read_all(FILE *in, unsigned char **data, size_t *len)
{
	size_t cap = 0, n = 0, got;
	unsigned char *buf = NULL, *bigger;

	do {
		if (n == cap) {
			cap = cap ? 2 * cap : 65536;
			bigger = cap > n ? realloc(buf, cap) : NULL;
			if (bigger == NULL) {
				free(buf);
				errno = ENOMEM;
				return -1;
			}
			buf = bigger;
		}
		got = fread(buf + n, 1, cap - n, in);
		n += got;
	} while (got > 0 && !feof(in));
	if (ferror(in)) {
		free(buf);
		return -1;
	}
	*data = buf;
	*len = n;
	return 0;
}

/* Read the picture called name; -1 with the message printed. */
static int
load(struct image *im, const char *name)
{
	char err[ERR_LEN];
	FILE *in = fopen(name, "rb");
	unsigned char *data;
	size_t len;
	int rc;

	im->name = name;
	im->px = NULL;
	if (in == NULL) {
		fprintf(stderr, "ppmdiff: cannot open '%s': %s\n", name,
		    strerror(errno));
		return -1;
	}
	if (file_id_get(NULL, fileno(in), &im->id) < 0 ||
	    read_all(in, &data, &len) < 0) {
		fprintf(stderr, "ppmdiff: cannot read '%s': %s\n", name,
		    strerror(errno));
		fclose(in);
		return -1;
	}
	fclose(in);
	rc = picture_decode(data, len, &im->w, &im->h, &im->px, err,
	    sizeof(err));
	free(data);
	if (rc < 0) {
		fprintf(stderr, "ppmdiff: %s: %s\n", name, err);
		return -1;
	}
	return 0;
}

/* The largest channel difference of pixel i. */
static int
pixel_diff(const struct image *a, const struct image *b, size_t i)
{
	const unsigned char *p = &a->px[i].r, *q = &b->px[i].r;
	int c, d, max = 0;

	for (c = 0; c < 3; c++) {
		d = abs(p[c] - q[c]);
		if (d > max)
			max = d;
	}
	return max;
}

/*
 * The picture of the differences into a new array: the first image
 * dimmed, pixels that differ by more than tol red, the redder the larger
 * the difference.  NULL when out of memory.
 */
static irgb_t *
diff_picture(const struct image *a, const struct image *b, int tol)
{
	size_t i, n = (size_t)a->w * (size_t)a->h;
	irgb_t *px = malloc(n * sizeof(*px));
	int d;

	if (px == NULL)
		return NULL;
	for (i = 0; i < n; i++) {
		d = pixel_diff(a, b, i);
		if (d > tol) {
			px[i].r = 255;
			px[i].g = px[i].b = (unsigned char)(d > 127 ? 0 :
			    127 - d);
		} else {
			px[i].r = px[i].g = px[i].b = (unsigned char)((
			    a->px[i].r + a->px[i].g + a->px[i].b) / 12);
		}
	}
	return px;
}

/*
 * Write the picture of the differences beyond tol to name, a PNG if the
 * name ends in .png, else a binary PPM; -1 on an error.
 */
static int
write_diff(const char *name, const struct image *a, const struct image *b,
    int tol)
{
	size_t n = (size_t)a->w * (size_t)a->h;
	irgb_t *px = diff_picture(a, b, tol);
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

/* Print pixel i of a and b, as "x X, y Y (file row R): a R G B, b R G B". */
static void
print_pixel(const char *what, const struct image *a, const struct image *b,
    size_t i)
{
	int row = (int)(i / (size_t)a->w);

	printf("%s: x %d, y %d (file row %d): %s %d %d %d, %s %d %d %d\n", what,
	    (int)(i % (size_t)a->w), a->h - 1 - row, row, a->name, a->px[i].r,
	    a->px[i].g, a->px[i].b, b->name, b->px[i].r, b->px[i].g,
	    b->px[i].b);
}

/*
 * Compare and report; returns the exit status.  Pixels whose channels
 * differ by at most tol count as equal.
 */
static int
compare(const struct image *a, const struct image *b, int quiet, int tol)
{
	size_t i, n = (size_t)a->w * (size_t)a->h, count = 0, within = 0;
	size_t first = 0, largest = 0;
	int x, y, max = 0, wmax = 0, x0 = a->w, x1 = -1, y0 = a->h, y1 = -1;

	for (i = 0; i < n; i++) {
		int d = pixel_diff(a, b, i);

		if (d == 0)
			continue;
		if (d <= tol) {
			within++;
			wmax = d > wmax ? d : wmax;
			continue;
		}
		if (count++ == 0)
			first = i;
		if (d > max) {
			max = d;
			largest = i;
		}
		x = (int)(i % (size_t)a->w);
		y = a->h - 1 - (int)(i / (size_t)a->w);
		x0 = x < x0 ? x : x0;
		x1 = x > x1 ? x : x1;
		y0 = y < y0 ? y : y0;
		y1 = y > y1 ? y : y1;
	}
	if (count == 0) {
		if (quiet)
			return 0;
		if (within == 0)
			printf("same: %d x %d pixels\n", a->w, a->h);
		else
			printf("same within %d: %d x %d pixels, %zu of them "
			    "differ, by at most %d\n", tol, a->w, a->h, within,
			    wmax);
		return 0;
	}
	if (quiet)
		return 1;
	printf("differ: %zu of %zu pixels (%.3f%%)", count, n,
	    100.0 * count / n);
	if (tol > 0)
		printf(" by more than %d", tol);
	printf(", largest channel difference %d\n", max);
	print_pixel("first", a, b, first);
	print_pixel("largest", a, b, largest);	/* the first of the largest */
	printf("box: x %d..%d, y %d..%d\n", x0, x1, y0, y1);
	x = (int)(first % (size_t)a->w);
	printf("trace it: %s -p %d,%d scene.txt\n", ray_command(), x,
	    a->h - 1 - (int)(first / (size_t)a->w));
	return 1;
}

/* Print a mistake on the command line and the hint; the exit status 2. */
static int
mistake(const char *fmt, const char *what)
{
	fputs("ppmdiff: ", stderr);
	fprintf(stderr, fmt, what);
	fputs("\n", stderr);
	fputs(try_help, stderr);
	return 2;
}

/* Print text on standard output and exit 0, or 2 when it cannot be written. */
static int
print_exit(const char *text)
{
	fputs(text, stdout);
	return fclose(stdout) == 0 ? 0 : 2;
}

int
main(int argc, char **argv)
{
	const char *diffname = NULL, *names[2], *val;
	struct image a, b;
	int nfiles = 0, quiet = 0, tol = 0, rc = 2, opt;
	char letter[2] = "";
	long v;
	char *end;
	opts_t s;

	opts_start(&s, argc, argv);
	for (;;) {
		switch (opts_next(&s, "qf:o:hV", &opt, &val)) {
		case OPTS_END:
			goto parsed;
		case OPTS_OPERAND:
			if (nfiles == 2) {
				fputs(USAGE, stderr);
				fputs(try_help, stderr);
				return 2;
			}
			names[nfiles++] = val;
			continue;
		case OPTS_LONG:
			if (strcmp(val, "help") == 0)
				return print_exit(help);
			if (strcmp(val, "version") == 0)
				return print_exit("ppmdiff " RAY_VERSION "\n");
			return mistake("unknown option '--%.40s'", val);
		case OPTS_UNKNOWN:
			letter[0] = (char)(opt > ' ' && opt < 0x7f ? opt : '?');
			return mistake("unknown option '-%s'", letter);
		case OPTS_MISSING:
			return mistake(opt == 'f' ? "-f needs a tolerance%s" :
			    "-o needs a file name%s", "");
		}
		if (opt == 'h')
			return print_exit(help);
		if (opt == 'V')
			return print_exit("ppmdiff " RAY_VERSION "\n");
		if (opt == 'q') {
			quiet = 1;
		} else if (opt == 'o') {
			diffname = val;
		} else {
			v = strtol(val, &end, 10);
			if (end == val || *end != '\0' || v < 0 || v > 255) {
				fprintf(stderr, "ppmdiff: -f needs a tolerance "
				    "from 0 to 255, found '%.40s'\n", val);
				return 2;
			}
			tol = (int)v;
		}
	}
parsed:
	if (nfiles != 2) {
		fputs(USAGE, stderr);
		fputs(try_help, stderr);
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
	rc = compare(&a, &b, quiet, tol);
	if (diffname && write_diff(diffname, &a, &b, tol) < 0)
		rc = 2;
done:
	free(a.px);
	free(b.px);
	if (fclose(stdout) != 0)
		rc = 2;
	return rc;
}
