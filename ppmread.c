/*
 * ppmread.c - reading a netpbm PPM image, P6 (binary) or P3 (text), with
 * any valid header: comments, any white space, a maxval from 1 to 255.
 * Used by textures and by ppmdiff.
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
