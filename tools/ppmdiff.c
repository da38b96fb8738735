/*
 * tools/ppmdiff.c - are two pictures the same, and where do they differ?
 *
 *   ppmdiff [-qS] [-f N] [-k mask] [-o diff.ppm|diff.png] a b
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
 * as a PPM; it is refused (exit 2) when it is one of the inputs.  The
 * report ends with the command that traces the first differing pixel.
 *
 * -k mask sorts the differing pixels into those on the knife edges the
 * mask marks (pixels whose bytes a rounding could change: ray -k writes
 * the mask) and those off them, and exits 0 when none is off them; -S
 * keeps the strict status, 1 for any difference.  A mask is a PGM (P5,
 * P2, any maxval) or an 8-bit grey PNG of the pictures' size, nonzero on
 * a knife edge (mask_decode).  In the picture of the differences the
 * differing pixels on the knife edges are blue, the other knife edges
 * dimmed blue.
 */
#define _POSIX_C_SOURCE 200809L	/* fileno */

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

#define USAGE \
    "usage: ppmdiff [-qS] [-f N] [-k mask] [-o diff.ppm|diff.png] a b\n"

static const char help[] = USAGE
    "  Compares the pixels of two pictures: PPM (P6, P3), PGM (P5, P2), any\n"
    "  maxval up to 65535, or PNG, on the 0..255 scale.  Exits 0 when they are\n"
    "  the same, 1 when they differ, 2 on trouble.\n"
    "  -q       quiet: print nothing, the exit status tells\n"
    "  -f N     tolerance: channel differences up to N (0 to 255) count as equal\n"
    "  -k MASK  sort the differing pixels: on the knife edges MASK marks (a PGM or\n"
    "           an 8-bit grey PNG, nonzero on a knife edge) or off them; exit 1\n"
    "           only when some are off them\n"
    "  -S, --strict  with -k: exit 1 when any pixel differs, as without -k\n"
    "  -o FILE  write a picture of the differences (a PNG if FILE ends in .png);\n"
    "           with -k, the differences on the knife edges are blue\n"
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

/* One image read from a file: a picture, or a mask of knife edges. */
struct image {
	const char *name;
	int w, h;
	irgb_t *px;		/* a picture's, on the 0..255 scale */
	unsigned char *marks;	/* a mask's: 1 on a knife edge, else 0 */
	size_t marked;		/* a mask's: how many pixels it marks */
	file_id_t id;		/* the file it was read from */
};

/* The differing pixels of one kind: how many, the first, the largest. */
struct tally {
	size_t count;
	size_t first, largest;	/* pixel indices, when count > 0 */
	int max;		/* the largest channel difference */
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

/*
 * Read the picture called name, or with mask set the mask of knife edges;
 * -1 with the message printed.
 */
static int
load(struct image *im, const char *name, int mask)
{
	char err[ERR_LEN];
	FILE *in = fopen(name, "rb");
	unsigned char *data;
	size_t len, i;
	int rc;

	im->name = name;
	im->px = NULL;
	im->marks = NULL;
	im->marked = 0;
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
	if (mask)
		rc = mask_decode(data, len, &im->w, &im->h, &im->marks, err,
		    sizeof(err));
	else
		rc = picture_decode(data, len, &im->w, &im->h, &im->px, err,
		    sizeof(err));
	free(data);
	if (rc < 0) {
		fprintf(stderr, "ppmdiff: %s: %s\n", name, err);
		return -1;
	}
	for (i = 0; mask && i < (size_t)im->w * (size_t)im->h; i++)
		im->marked += im->marks[i];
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
 * the difference.  With a mask k, those on its knife edges blue instead
 * (the bluer the larger), and its other knife edges dimmed blue, so that
 * the picture shows the mask too.  NULL when out of memory.
 */
static irgb_t *
diff_picture(const struct image *a, const struct image *b,
    const struct image *k, int tol)
{
	size_t i, n = (size_t)a->w * (size_t)a->h;
	irgb_t *px = malloc(n * sizeof(*px));
	unsigned char pale, dim;
	int d, edge;

	if (px == NULL)
		return NULL;
	for (i = 0; i < n; i++) {
		d = pixel_diff(a, b, i);
		edge = k != NULL && k->marks[i];
		pale = (unsigned char)(d > 127 ? 0 : 127 - d);
		dim = (unsigned char)((a->px[i].r + a->px[i].g + a->px[i].b) /
		    12);
		if (d > tol && edge) {
			px[i].r = px[i].g = pale;
			px[i].b = 255;
		} else if (d > tol) {
			px[i].r = 255;
			px[i].g = px[i].b = pale;
		} else {
			px[i].r = px[i].g = dim;
			px[i].b = (unsigned char)(edge ? dim + 128 : dim);
		}
	}
	return px;
}

/*
 * Write the picture of the differences beyond tol (with the knife edges of
 * k, when there is a mask) to name, a PNG if the name ends in .png, else a
 * binary PPM; -1 on an error.
 */
static int
write_diff(const char *name, const struct image *a, const struct image *b,
    const struct image *k, int tol)
{
	size_t n = (size_t)a->w * (size_t)a->h;
	irgb_t *px = diff_picture(a, b, k, tol);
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
 * Is the output name, by device and inode, one of the n inputs in[]
 * (the pictures, the mask)?  Then say so and return -1: writing it would
 * destroy that input.
 */
static int
check_output(const char *name, const struct image *const *ins, int n)
{
	const struct image *in = NULL;
	file_id_t out;
	int i;

	if (file_id_get(name, -1, &out) < 0)
		return 0;	/* a new file */
	for (i = 0; i < n && in == NULL; i++)
		if (file_id_same(&out, &ins[i]->id))
			in = ins[i];
	if (in == NULL)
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

/* Count the differing pixel i, of channel difference d, in t. */
static void
tally_add(struct tally *t, size_t i, int d)
{
	if (t->count++ == 0)
		t->first = i;
	if (d > t->max) {
		t->max = d;
		t->largest = i;
	}
}

/* The line of how many pixels the mask k marks, of its n. */
static void
print_mask(const struct image *k)
{
	size_t n = (size_t)k->w * (size_t)k->h;

	printf("mask: %zu of %zu pixels (%.3f%%) are knife edges\n", k->marked,
	    n, 100.0 * k->marked / n);
}

/*
 * The lines of the differing pixels on (or off) the knife edges, t of the
 * all that differ: how many, the largest difference, the first pixel and
 * the first of the largest, indented under them.
 */
static void
print_side(const char *where, const struct tally *t, size_t all,
    const struct image *a, const struct image *b)
{
	if (t->count == 0) {
		printf("%s the knife edges: none\n", where);
		return;
	}
	if (t->count == all)
		printf("%s the knife edges: all %zu", where, all);
	else
		printf("%s the knife edges: %zu of %zu", where, t->count, all);
	printf(", largest channel difference %d\n", t->max);
	print_pixel("  first", a, b, t->first);
	print_pixel("  largest", a, b, t->largest);
}

/*
 * Compare and report; returns the exit status.  Pixels whose channels
 * differ by at most tol count as equal.  With a mask k the differing
 * pixels are sorted on and off its knife edges, and the status is 1 only
 * for one off them (strict: for any).
 */
static int
compare(const struct image *a, const struct image *b, const struct image *k,
    int quiet, int tol, int strict)
{
	size_t i, n = (size_t)a->w * (size_t)a->h, within = 0;
	struct tally all, on, off;
	int x, y, wmax = 0, x0 = a->w, x1 = -1, y0 = a->h, y1 = -1, rc;

	memset(&all, 0, sizeof(all));
	on = off = all;
	for (i = 0; i < n; i++) {
		int d = pixel_diff(a, b, i);

		if (d == 0)
			continue;
		if (d <= tol) {
			within++;
			wmax = d > wmax ? d : wmax;
			continue;
		}
		tally_add(&all, i, d);
		if (k != NULL)
			tally_add(k->marks[i] ? &on : &off, i, d);
		x = (int)(i % (size_t)a->w);
		y = a->h - 1 - (int)(i / (size_t)a->w);
		x0 = x < x0 ? x : x0;
		x1 = x > x1 ? x : x1;
		y0 = y < y0 ? y : y0;
		y1 = y > y1 ? y : y1;
	}
	if (all.count == 0) {
		if (quiet)
			return 0;
		if (within == 0)
			printf("same: %d x %d pixels\n", a->w, a->h);
		else
			printf("same within %d: %d x %d pixels, %zu of them "
			    "differ, by at most %d\n", tol, a->w, a->h, within,
			    wmax);
		if (k != NULL)
			print_mask(k);
		return 0;
	}
	rc = k == NULL || strict || off.count > 0;
	if (quiet)
		return rc;
	printf("differ: %zu of %zu pixels (%.3f%%)", all.count, n,
	    100.0 * all.count / n);
	if (tol > 0)
		printf(" by more than %d", tol);
	printf(", largest channel difference %d\n", all.max);
	print_pixel("first", a, b, all.first);
	print_pixel("largest", a, b, all.largest);	/* the first of the largest */
	printf("box: x %d..%d, y %d..%d\n", x0, x1, y0, y1);
	if (k != NULL) {
		print_mask(k);
		print_side("on", &on, all.count, a, b);
		print_side("off", &off, all.count, a, b);
	}
	/* The pixel to trace: the first off the knife edges, if any is. */
	i = k != NULL && off.count > 0 ? off.first : all.first;
	printf("trace it: %s -p %d,%d scene.txt\n", ray_command(),
	    (int)(i % (size_t)a->w), a->h - 1 - (int)(i / (size_t)a->w));
	return rc;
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
	const char *diffname = NULL, *maskname = NULL, *names[2], *val;
	const struct image *ins[3];
	struct image a, b, k;
	int nfiles = 0, quiet = 0, strict = 0, tol = 0, rc = 2, opt;
	char letter[2] = "";
	long v;
	char *end;
	opts_t s;

	opts_start(&s, argc, argv);
	for (;;) {
		switch (opts_next(&s, "qSf:k:o:hV", &opt, &val)) {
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
			if (strcmp(val, "strict") == 0) {
				strict = 1;
				continue;
			}
			return mistake("unknown option '--%.40s'", val);
		case OPTS_UNKNOWN:
			letter[0] = (char)(opt > ' ' && opt < 0x7f ? opt : '?');
			return mistake("unknown option '-%s'", letter);
		case OPTS_MISSING:
			return mistake(opt == 'f' ? "-f needs a tolerance%s" :
			    opt == 'k' ? "-k needs a mask file%s" :
			    "-o needs a file name%s", "");
		}
		if (opt == 'h')
			return print_exit(help);
		if (opt == 'V')
			return print_exit("ppmdiff " RAY_VERSION "\n");
		if (opt == 'q') {
			quiet = 1;
		} else if (opt == 'S') {
			strict = 1;
		} else if (opt == 'k') {
			maskname = val;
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
	k.marks = NULL;
	if (load(&a, names[0], 0) < 0)
		return 2;
	if (load(&b, names[1], 0) < 0)
		goto done;
	if (maskname && load(&k, maskname, 1) < 0)
		goto done;
	ins[0] = &a;
	ins[1] = &b;
	ins[2] = &k;
	if (diffname && check_output(diffname, ins, maskname ? 3 : 2) < 0)
		goto done;
	if (a.w != b.w || a.h != b.h) {
		printf("sizes differ: %s is %d x %d, %s is %d x %d\n", a.name,
		    a.w, a.h, b.name, b.w, b.h);
		rc = 1;
		goto done;
	}
	if (maskname && (k.w != a.w || k.h != a.h)) {
		fprintf(stderr, "ppmdiff: %s: the mask is %d x %d pixels, the "
		    "pictures %d x %d\n", k.name, k.w, k.h, a.w, a.h);
		goto done;
	}
	rc = compare(&a, &b, maskname ? &k : NULL, quiet, tol, strict);
	if (diffname && write_diff(diffname, &a, &b, maskname ? &k : NULL,
	    tol) < 0)
		rc = 2;
done:
	free(a.px);
	free(b.px);
	free(k.marks);
	if (fclose(stdout) != 0)
		rc = 2;
	return rc;
}
