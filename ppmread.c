/*
 * ppmread.c - reading a netpbm PPM image, P6 (binary) or P3 (text), with
 * any valid header: comments, any white space, a maxval from 1 to 255, for
 * textures; and, for ppmdiff, PPM and PGM with a maxval up to 65535 on the
 * 0..255 scale (pnm_decode), and a PGM as a mask (pgm_marks).
 */
#include <ctype.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

/* Skip white space and '#' comments in a header. */
static void
skip_space(FILE *in)
{
	int c;

	while ((c = getc(in)) != EOF) {
		if (c == '#') {
			while ((c = getc(in)) != EOF && c != '\n')
				;
		} else if (!isspace(c)) {
			ungetc(c, in);
			return;
		}
	}
}

/* Read an unsigned decimal number of a header or a P3 body; -1 if there is none. */
static long
read_uint(FILE *in)
{
	long v = 0;
	int c, digits = 0;

	skip_space(in);
	while ((c = getc(in)) != EOF && isdigit(c)) {
		if (v < 100000000)
			v = v * 10 + (c - '0');
		digits++;
	}
	if (c != EOF)
		ungetc(c, in);
	return digits ? v : -1;
}

/*
 * Read a PPM image from in: *w by *h pixels into a new array *pixels, top
 * row first, values as in the file; *maxval gets the maxval.  Returns -1
 * with a message in err (errsize bytes) when the file is not a valid PPM.
 */
int
ppm_read(FILE *in, int *w, int *h, int *maxval, irgb_t **pixels, char *err,
    size_t errsize)
{
	long width, height, maxv, v;
	size_t n, i;
	unsigned char *bytes;
	int c0 = getc(in), c1 = getc(in);

	if (c0 != 'P' || (c1 != '6' && c1 != '3')) {
		snprintf(err, errsize, "not a PPM image (no P6 or P3 header)");
		return -1;
	}
	width = read_uint(in);
	height = read_uint(in);
	maxv = read_uint(in);
	if (width < 1 || height < 1 || maxv < 1) {
		snprintf(err, errsize, "bad PPM header");
		return -1;
	}
	if (width > MAX_PIXELS || height > MAX_PIXELS) {
		snprintf(err, errsize, "the image is larger than the %d x %d "
		    "limit", MAX_PIXELS, MAX_PIXELS);
		return -1;
	}
	if (maxv > 255) {
		snprintf(err, errsize, "maxval %ld is not supported (at most "
		    "255)", maxv);
		return -1;
	}
	if (c1 == '6' && !isspace(getc(in))) {
		snprintf(err, errsize, "bad PPM header");
		return -1;
	}
	n = (size_t)width * (size_t)height * 3;
	bytes = malloc(n);
	if (bytes == NULL) {
		snprintf(err, errsize, "out of memory");
		return -1;
	}
	if (c1 == '6') {
		if (fread(bytes, 1, n, in) != n)
			goto short_read;
	} else {
		for (i = 0; i < n; i++) {
			v = read_uint(in);
			if (v < 0)
				goto short_read;
			if (v > maxv) {
				snprintf(err, errsize, "a value %ld above the "
				    "maxval %ld", v, maxv);
				free(bytes);
				return -1;
			}
			bytes[i] = (unsigned char)v;
		}
	}
	*w = (int)width;
	*h = (int)height;
	*maxval = (int)maxv;
	*pixels = (irgb_t *)bytes;
	return 0;
short_read:
	snprintf(err, errsize, "the image data is cut short (expected %ld x "
	    "%ld pixels)", width, height);
	free(bytes);
	return -1;
}

/* A netpbm file in memory, being read. */
struct pnm_buf {
	const unsigned char *p;
	size_t len, pos;
};

/* Skip white space and '#' comments in a header held in memory. */
static void
buf_skip_space(struct pnm_buf *b)
{
	while (b->pos < b->len) {
		if (b->p[b->pos] == '#') {
			while (b->pos < b->len && b->p[b->pos] != '\n')
				b->pos++;
		} else if (isspace(b->p[b->pos])) {
			b->pos++;
		} else {
			return;
		}
	}
}

/* An unsigned decimal number of a header or a text body in memory; -1 if there is none. */
static long
buf_uint(struct pnm_buf *b)
{
	long v = 0;
	int digits = 0;

	buf_skip_space(b);
	while (b->pos < b->len && isdigit(b->p[b->pos])) {
		if (v < 100000000)
			v = v * 10 + (b->p[b->pos] - '0');
		b->pos++;
		digits++;
	}
	return digits ? v : -1;
}

/*
 * Decode a netpbm picture held in memory (data, len bytes) into a new
 * array *out of *w by *h, top row first: P6, P3, P5 or P2 with a maxval
 * from 1 to 65535 (16-bit binary samples are big-endian).  Without marks,
 * 3 bytes a pixel on the 0..255 scale (grey becomes R = G = B); with
 * marks, a grey picture only and 1 byte a pixel, 1 where the sample is not
 * 0 (whatever the maxval: 1 of 65535 is 0 on the 0..255 scale, and a mark
 * all the same), else 0.  -1 with a message in err (errsize bytes).
 */
static int
pnm_decode_as(const unsigned char *data, size_t len, int *w, int *h,
    unsigned char **pixels, int marks, char *err, size_t errsize)
{
	struct pnm_buf b;
	long width, height, maxv, v;
	size_t n, i, size;
	int kind, chans, bytes;
	unsigned char *out;

	b.p = data;
	b.len = len;
	b.pos = 2;
	kind = len >= 2 && data[0] == 'P' ? data[1] : 0;
	if (kind != '2' && kind != '3' && kind != '5' && kind != '6') {
		snprintf(err, errsize, "not a PPM or PGM image (no P6, P3, P5 "
		    "or P2 header)");
		return -1;
	}
	chans = kind == '3' || kind == '6' ? 3 : 1;
	if (marks && chans == 3) {
		snprintf(err, errsize, "a colour PPM, not a grey PGM");
		return -1;
	}
	width = buf_uint(&b);
	height = buf_uint(&b);
	maxv = buf_uint(&b);
	if (width < 1 || height < 1 || maxv < 1) {
		snprintf(err, errsize, "bad %s header", chans == 3 ? "PPM" :
		    "PGM");
		return -1;
	}
	if (width > MAX_PIXELS || height > MAX_PIXELS) {
		snprintf(err, errsize, "the image is larger than the %d x %d "
		    "limit", MAX_PIXELS, MAX_PIXELS);
		return -1;
	}
	if (maxv > 65535) {
		snprintf(err, errsize, "maxval %ld is not supported (at most "
		    "65535)", maxv);
		return -1;
	}
	bytes = maxv > 255 ? 2 : 1;
	n = (size_t)width * (size_t)height * (size_t)chans;
	if (kind == '5' || kind == '6') {
		if (b.pos >= len || !isspace(data[b.pos])) {
			snprintf(err, errsize, "bad %s header", chans == 3 ?
			    "PPM" : "PGM");
			return -1;
		}
		b.pos++;
		size = n * (size_t)bytes;
	} else {
		size = 2 * n - 1;	/* a digit and a space a sample, at least */
	}
	if (len - b.pos < size) {
		snprintf(err, errsize, "the image data is cut short (expected "
		    "%ld x %ld pixels)", width, height);
		return -1;
	}
	out = malloc((size_t)width * (size_t)height * (marks ? 1 : 3));
	if (out == NULL) {
		snprintf(err, errsize, "out of memory");
		return -1;
	}
	for (i = 0; i < n; i++) {
		if (kind == '2' || kind == '3') {
			v = buf_uint(&b);
			if (v < 0) {
				snprintf(err, errsize, "the image data is cut "
				    "short or not a number (expected %ld x %ld "
				    "pixels)", width, height);
				free(out);
				return -1;
			}
		} else if (bytes == 2) {
			v = (long)data[b.pos] << 8 | data[b.pos + 1];
			b.pos += 2;
		} else {
			v = data[b.pos++];
		}
		if (v > maxv) {
			snprintf(err, errsize, "a value %ld above the maxval %ld",
			    v, maxv);
			free(out);
			return -1;
		}
		if (marks) {
			out[i] = v != 0;
			continue;
		}
		if (maxv != 255)
			v = (v * 255 + maxv / 2) / maxv;
		if (chans == 3)
			out[i] = (unsigned char)v;
		else
			out[3 * i] = out[3 * i + 1] = out[3 * i + 2] =
			    (unsigned char)v;
	}
	*w = (int)width;
	*h = (int)height;
	*pixels = out;
	return 0;
}

/*
 * Decode a netpbm picture held in memory for ppmdiff: P6, P3, P5 or P2
 * (grey becomes R = G = B) on the 0..255 scale, (v 255 + maxval / 2) /
 * maxval for a maxval other than 255, into a new array *pixels of *w by
 * *h, top row first.  -1 with a message in err (errsize bytes).  Textures
 * use ppm_read.
 */
int
pnm_decode(const unsigned char *data, size_t len, int *w, int *h,
    irgb_t **pixels, char *err, size_t errsize)
{
	unsigned char *out;

	if (pnm_decode_as(data, len, w, h, &out, 0, err, errsize) < 0)
		return -1;
	*pixels = (irgb_t *)out;
	return 0;
}

/*
 * Decode a PGM (P5 or P2, any maxval) held in memory into a new array
 * *marks of *w by *h bytes, top row first: 1 where the sample is not 0,
 * else 0 (ppmdiff's mask of knife edges).  -1 with a message in err.
 */
int
pgm_marks(const unsigned char *data, size_t len, int *w, int *h,
    unsigned char **marks, char *err, size_t errsize)
{
	return pnm_decode_as(data, len, w, h, marks, 1, err, errsize);
}
