/*
 * out/pngread.c - reading a PNG picture, with libc only: every chunk's
 * CRC-32 checked, our own inflate (stored, fixed and dynamic Huffman
 * blocks) with the zlib header and its Adler-32 checked, the five filters
 * undone; grey, RGB, palette, grey with alpha and RGBA, at every bit depth
 * PNG allows (1 to 16), not interlaced.  The picture becomes 8-bit RGB:
 * 16-bit samples by ppmdiff's rule for other maxvals, (v 255 + 32767) /
 * 65535, and alpha is ignored (ray writes none).  Used by ppmdiff, which
 * also reads a mask of knife edges here (mask_decode); the fuzz harness
 * feeds it malformed files (tests/fuzz/fuzz.c).
 */
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

#define MAXBITS		15	/* the longest code of deflate */
#define MAXLCODES	286	/* literal/length codes */
#define MAXDCODES	30	/* distance codes */
#define FIXLCODES	288	/* the fixed code's literal/length codes */

/* The inflater's state: the compressed input, its bits, the output so far. */
struct inflate {
	const unsigned char *in;
	size_t inlen, inpos;
	unsigned long bitbuf;		/* bits not yet used, first lowest */
	int bitcnt;
	unsigned char *out;
	size_t outlen, outcap;
	size_t outmax;			/* what the picture holds: no more */
	const char *err;		/* why it failed, or NULL */
};

/* A canonical Huffman code: how many codes of each length, the symbols in order. */
struct huff {
	short count[MAXBITS + 1];
	short symbol[FIXLCODES];
};

static const short len_base[29] = {
	3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51,
	59, 67, 83, 99, 115, 131, 163, 195, 227, 258
};
static const short len_extra[29] = {
	0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4,
	4, 5, 5, 5, 5, 0
};
static const unsigned short dist_base[30] = {
	1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385,
	513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385,
	24577
};
static const short dist_extra[30] = {
	0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10,
	10, 11, 11, 12, 12, 13, 13
};

/* The next n (0 to 16) bits of the input, first lowest; 0 with s->err set at its end. */
static int
bits(struct inflate *s, int n)
{
	unsigned long v;

	while (s->bitcnt < n) {
		if (s->inpos >= s->inlen) {
			s->err = "the compressed image data is cut short";
			return 0;
		}
		s->bitbuf |= (unsigned long)s->in[s->inpos++] << s->bitcnt;
		s->bitcnt += 8;
	}
	v = s->bitbuf & ((1UL << n) - 1);
	s->bitbuf >>= n;
	s->bitcnt -= n;
	return (int)v;
}

/* Append byte c to the output, which grows up to what the picture holds; -1 past it. */
static int
put(struct inflate *s, unsigned char c)
{
	unsigned char *bigger;
	size_t cap;

	if (s->outlen == s->outcap) {
		if (s->outcap == s->outmax) {
			s->err = "there is more image data than the picture "
			    "holds";
			return -1;
		}
		/* Grown as the data comes: a lying header costs nothing. */
		cap = s->outcap < 65536 ? 65536 : 2 * s->outcap;
		if (cap > s->outmax)
			cap = s->outmax;
		bigger = realloc(s->out, cap);
		if (bigger == NULL) {
			s->err = "out of memory";
			return -1;
		}
		s->out = bigger;
		s->outcap = cap;
	}
	s->out[s->outlen++] = c;
	return 0;
}

/*
 * Make the code h of the n code lengths len; -1 when the lengths are
 * over-subscribed (more codes than the lengths have room for).  An
 * incomplete code is allowed (a single distance code is one); a missing
 * code is caught when it is met.
 */
static int
huff_build(struct huff *h, const short *len, int n)
{
	short offs[MAXBITS + 1];
	int sym, i, left = 1;

	memset(h->count, 0, sizeof(h->count));
	for (sym = 0; sym < n; sym++)
		h->count[len[sym]]++;
	for (i = 1; i <= MAXBITS; i++) {
		left = 2 * left - h->count[i];
		if (left < 0)
			return -1;
	}
	offs[1] = 0;
	for (i = 1; i < MAXBITS; i++)
		offs[i + 1] = (short)(offs[i] + h->count[i]);
	for (sym = 0; sym < n; sym++)
		if (len[sym] != 0)
			h->symbol[offs[len[sym]]++] = (short)sym;
	return 0;
}

/* Decode one symbol of code h, a bit at a time; -1 with s->err set. */
static int
huff_decode(struct inflate *s, const struct huff *h)
{
	int code = 0, first = 0, index = 0, len, count;

	for (len = 1; len <= MAXBITS; len++) {
		code |= bits(s, 1);
		if (s->err)
			return -1;
		count = h->count[len];
		if (code - first < count)
			return h->symbol[index + (code - first)];
		index += count;
		first = (first + count) << 1;
		code <<= 1;
	}
	s->err = "a code that the block's Huffman code does not have";
	return -1;
}

/* A stored block: its length, checked against its complement, then the bytes. */
static int
stored(struct inflate *s)
{
	size_t len, nlen;

	s->bitbuf = 0;		/* to a byte boundary: less than 8 bits are kept */
	s->bitcnt = 0;
	if (s->inlen - s->inpos < 4) {
		s->err = "the compressed image data is cut short";
		return -1;
	}
	len = s->in[s->inpos] | (size_t)s->in[s->inpos + 1] << 8;
	nlen = s->in[s->inpos + 2] | (size_t)s->in[s->inpos + 3] << 8;
	s->inpos += 4;
	if (len != (~nlen & 0xffff)) {
		s->err = "a stored block's length does not match its complement";
		return -1;
	}
	if (s->inlen - s->inpos < len) {
		s->err = "the compressed image data is cut short";
		return -1;
	}
	while (len-- > 0)
		if (put(s, s->in[s->inpos++]) < 0)
			return -1;
	return 0;
}

/* The symbols of a compressed block, in the codes lc and dc, to its end. */
static int
codes(struct inflate *s, const struct huff *lc, const struct huff *dc)
{
	int sym, len, dist;

	for (;;) {
		sym = huff_decode(s, lc);
		if (sym < 0)
			return -1;
		if (sym < 256) {
			if (put(s, (unsigned char)sym) < 0)
				return -1;
			continue;
		}
		if (sym == 256)
			return 0;
		sym -= 257;
		if (sym >= 29) {
			s->err = "a length code out of range";
			return -1;
		}
		len = len_base[sym] + bits(s, len_extra[sym]);
		sym = huff_decode(s, dc);
		if (sym < 0 || s->err)
			return -1;
		if (sym >= 30) {
			s->err = "a distance code out of range";
			return -1;
		}
		dist = dist_base[sym] + bits(s, dist_extra[sym]);
		if (s->err)
			return -1;
		if ((size_t)dist > s->outlen) {
			s->err = "a distance back past the start of the data";
			return -1;
		}
		while (len-- > 0)
			if (put(s, s->out[s->outlen - (size_t)dist]) < 0)
				return -1;
	}
}

/* A block in the fixed codes of deflate. */
static int
fixed(struct inflate *s)
{
	struct huff lc, dc;
	short len[FIXLCODES];
	int i;

	for (i = 0; i < FIXLCODES; i++)
		len[i] = (short)(i < 144 ? 8 : i < 256 ? 9 : i < 280 ? 7 : 8);
	huff_build(&lc, len, FIXLCODES);
	for (i = 0; i < MAXDCODES; i++)
		len[i] = 5;
	huff_build(&dc, len, MAXDCODES);
	return codes(s, &lc, &dc);
}

/* A block in dynamic codes: the code lengths, in a code of their own, then the data. */
static int
dynamic(struct inflate *s)
{
	static const short order[19] = {
		16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15
	};
	struct huff lc, dc;
	short len[MAXLCODES + MAXDCODES];
	int nlen, ndist, ncode, i, sym, rep, prev;

	nlen = bits(s, 5) + 257;
	ndist = bits(s, 5) + 1;
	ncode = bits(s, 4) + 4;
	if (s->err)
		return -1;
	if (nlen > MAXLCODES || ndist > MAXDCODES) {
		s->err = "a block with too many codes";
		return -1;
	}
	memset(len, 0, sizeof(len));
	for (i = 0; i < ncode; i++)
		len[order[i]] = (short)bits(s, 3);
	if (s->err)
		return -1;
	if (huff_build(&lc, len, 19) < 0) {
		s->err = "a bad code length code";
		return -1;
	}
	for (i = 0; i < nlen + ndist;) {
		sym = huff_decode(s, &lc);
		if (sym < 0)
			return -1;
		if (sym < 16) {
			len[i++] = (short)sym;
			continue;
		}
		prev = 0;
		if (sym == 16) {
			if (i == 0) {
				s->err = "a repeated code length with none before";
				return -1;
			}
			prev = len[i - 1];
			rep = 3 + bits(s, 2);
		} else if (sym == 17) {
			rep = 3 + bits(s, 3);
		} else {
			rep = 11 + bits(s, 7);
		}
		if (s->err)
			return -1;
		if (i + rep > nlen + ndist) {
			s->err = "code lengths past the number of codes";
			return -1;
		}
		while (rep-- > 0)
			len[i++] = (short)prev;
	}
	if (len[256] == 0) {
		s->err = "a block without an end code";
		return -1;
	}
	if (huff_build(&lc, len, nlen) < 0 ||
	    huff_build(&dc, len + nlen, ndist) < 0) {
		s->err = "a bad literal/length or distance code";
		return -1;
	}
	return codes(s, &lc, &dc);
}

/*
 * Inflate the zlib stream in (inlen bytes) into a new buffer *out of
 * exactly want bytes: the header, the blocks and the Adler-32 are
 * checked.  -1 with a message in *why.
 */
static int
zlib_inflate(const unsigned char *in, size_t inlen, size_t want,
    unsigned char **out, const char **why)
{
	struct inflate s;
	unsigned long adler = 0;
	int last, type, rc = 0, i;

	memset(&s, 0, sizeof(s));
	s.in = in;
	s.inlen = inlen;
	s.outmax = want;
	if (inlen < 2 || (in[0] & 0x0f) != 8 || (in[0] >> 4) > 7 ||
	    (in[0] * 256 + in[1]) % 31 != 0 || (in[1] & 0x20)) {
		*why = "the image data is no zlib stream";
		return -1;
	}
	s.inpos = 2;
	do {
		last = bits(&s, 1);
		type = bits(&s, 2);
		if (s.err)
			break;
		if (type == 0)
			rc = stored(&s);
		else if (type == 1)
			rc = fixed(&s);
		else if (type == 2)
			rc = dynamic(&s);
		else
			s.err = "a block of the reserved type 3";
	} while (!last && rc == 0 && s.err == NULL);
	if (s.err == NULL && s.outlen != want)
		s.err = "the image data is cut short";
	if (s.err == NULL) {
		s.bitbuf = 0;	/* to a byte boundary: the Adler-32 follows */
		s.bitcnt = 0;
		if (s.inlen - s.inpos < 4)
			s.err = "the image data's checksum is missing";
	}
	if (s.err == NULL) {
		for (i = 0; i < 4; i++)
			adler = adler << 8 | s.in[s.inpos + (size_t)i];
		if (adler != png_adler32(1, s.out, s.outlen))
			s.err = "the image data's Adler-32 checksum is wrong";
	}
	if (s.err) {
		*why = s.err;
		free(s.out);
		return -1;
	}
	*out = s.out;
	return 0;
}

/* The 4-byte big-endian number at p. */
static unsigned long
get32(const unsigned char *p)
{
	return (unsigned long)p[0] << 24 | (unsigned long)p[1] << 16 |
	    (unsigned long)p[2] << 8 | p[3];
}

/* Undo the filters of the h rows of rowbytes bytes in raw, in place; -1 on a bad filter type. */
static int
unfilter(unsigned char *raw, int h, size_t rowbytes, size_t bpp)
{
	unsigned char *row, *up = NULL;
	size_t i;
	int y, a, b, c;

	for (y = 0; y < h; y++, up = row + 1) {
		row = raw + (size_t)y * (rowbytes + 1);
		if (row[0] > 4)
			return -1;
		for (i = 0; i < rowbytes; i++) {
			a = i >= bpp ? row[1 + i - bpp] : 0;
			b = up ? up[i] : 0;
			c = up && i >= bpp ? up[i - bpp] : 0;
			switch (row[0]) {
			case 1:
				row[1 + i] = (unsigned char)(row[1 + i] + a);
				break;
			case 2:
				row[1 + i] = (unsigned char)(row[1 + i] + b);
				break;
			case 3:
				row[1 + i] = (unsigned char)(row[1 + i] +
				    (a + b) / 2);
				break;
			case 4:
				row[1 + i] = (unsigned char)(row[1 + i] +
				    png_paeth(a, b, c));
				break;
			}
		}
	}
	return 0;
}

/* What IHDR says of a picture, and its palette. */
struct png_head {
	int w, h, depth, colour, channels;
	unsigned char plte[256 * 3];
	int nplte;			/* palette entries; 0: none */
};

/* Sample k (0 up) of a row at the header's bit depth, as it is in the file. */
static unsigned
sample(const struct png_head *ph, const unsigned char *row, size_t k)
{
	size_t bit;

	if (ph->depth == 8)
		return row[k];
	if (ph->depth == 16)
		return (unsigned)row[2 * k] << 8 | row[2 * k + 1];
	bit = k * (size_t)ph->depth;
	return (unsigned)(row[bit / 8] >> (8 - ph->depth - (int)(bit % 8))) &
	    ((1u << ph->depth) - 1);
}

/* A sample on the 0..255 scale: 16 bits by ppmdiff's rounding, fewer than 8 exactly. */
static unsigned char
level8(const struct png_head *ph, unsigned v)
{
	unsigned max = (1u << ph->depth) - 1;

	if (ph->depth == 8)
		return (unsigned char)v;
	return (unsigned char)((v * 255 + max / 2) / max);
}

/* The unfiltered rows into 8-bit RGB pixels; -1 with *why on a palette index out of range. */
static int
to_rgb(const struct png_head *ph, const unsigned char *raw, size_t rowbytes,
    irgb_t *px, const char **why)
{
	const unsigned char *row;
	irgb_t *p = px;
	unsigned v;
	int x, y;

	for (y = 0; y < ph->h; y++) {
		row = raw + (size_t)y * (rowbytes + 1) + 1;
		for (x = 0; x < ph->w; x++, p++) {
			size_t k = (size_t)x * (size_t)ph->channels;

			if (ph->colour == 3) {
				v = sample(ph, row, k);
				if ((int)v >= ph->nplte) {
					*why = "a palette index past the palette";
					return -1;
				}
				p->r = ph->plte[3 * v];
				p->g = ph->plte[3 * v + 1];
				p->b = ph->plte[3 * v + 2];
			} else if (ph->colour == 0 || ph->colour == 4) {
				p->r = p->g = p->b = level8(ph, sample(ph, row,
				    k));
			} else {
				p->r = level8(ph, sample(ph, row, k));
				p->g = level8(ph, sample(ph, row, k + 1));
				p->b = level8(ph, sample(ph, row, k + 2));
			}
		}
	}
	return 0;
}

/* Check and keep IHDR's 13 bytes at d; NULL, or why they are refused. */
static const char *
read_ihdr(struct png_head *ph, const unsigned char *d)
{
	unsigned long w = get32(d), h = get32(d + 4);
	int depth = d[8], colour = d[9], ok;

	if (w < 1 || h < 1 || w > MAX_PIXELS || h > MAX_PIXELS)
		return "the picture's size is 0 or beyond the 16384 x 16384 "
		    "limit";
	switch (colour) {
	case 0:
		ok = depth == 1 || depth == 2 || depth == 4 || depth == 8 ||
		    depth == 16;
		ph->channels = 1;
		break;
	case 3:
		ok = depth == 1 || depth == 2 || depth == 4 || depth == 8;
		ph->channels = 1;
		break;
	case 2: case 4: case 6:
		ok = depth == 8 || depth == 16;
		ph->channels = colour == 2 ? 3 : colour == 4 ? 2 : 4;
		break;
	default:
		return "an unknown colour type";
	}
	if (!ok)
		return "a bit depth that its colour type does not have";
	if (d[10] != 0 || d[11] != 0)
		return "an unknown compression or filter method";
	if (d[12] == 1)
		return "an interlaced PNG (Adam7), which ppmdiff does not read: "
		    "save it without interlacing";
	if (d[12] != 0)
		return "an unknown interlace method";
	ph->w = (int)w;
	ph->h = (int)h;
	ph->depth = depth;
	ph->colour = colour;
	return NULL;
}

/*
 * Walk the chunks of the PNG file data (len bytes): the CRCs, the order
 * (IHDR first, PLTE before the IDATs, the IDATs together, IEND), into *ph;
 * with idat non-NULL the IDATs' bytes are gathered there (*idatlen bytes
 * counted on the first walk).  NULL, or why the file is refused.
 */
static const char *
walk_chunks(const unsigned char *data, size_t len, struct png_head *ph,
    unsigned char *idat, size_t *idatlen)
{
	size_t pos = 8, n, gathered = 0;
	int seen_ihdr = 0, idat_state = 0;	/* 0 none yet, 1 in, 2 after */
	const unsigned char *type, *body;

	for (;;) {
		if (len - pos < 12)
			return "the file ends before its IEND chunk";
		n = get32(data + pos);
		type = data + pos + 4;
		body = data + pos + 8;
		if (n > len - pos - 12)
			return "a chunk runs past the end of the file";
		if (png_crc32(0, type, n + 4) != get32(body + n))
			return "a chunk's CRC is wrong (the file is damaged)";
		pos += 12 + n;
		if (!seen_ihdr && memcmp(type, "IHDR", 4) != 0)
			return "the first chunk is not IHDR";
		if (memcmp(type, "IHDR", 4) == 0) {
			const char *why;

			if (seen_ihdr || n != 13)
				return "a bad IHDR chunk";
			if ((why = read_ihdr(ph, body)) != NULL)
				return why;
			seen_ihdr = 1;
		} else if (memcmp(type, "PLTE", 4) == 0) {
			if (idat_state || n % 3 != 0 || n == 0 || n > 768)
				return "a bad PLTE chunk";
			memcpy(ph->plte, body, n);
			ph->nplte = (int)(n / 3);
		} else if (memcmp(type, "IDAT", 4) == 0) {
			if (idat_state == 2)
				return "IDAT chunks that do not follow each other";
			if (ph->colour == 3 && ph->nplte == 0)
				return "a palette picture without a PLTE chunk";
			idat_state = 1;
			if (idat && n > 0)
				memcpy(idat + gathered, body, n);
			gathered += n;
		} else if (memcmp(type, "IEND", 4) == 0) {
			if (idat_state == 0)
				return "no IDAT chunk";
			*idatlen = gathered;
			return NULL;
		} else {
			if (idat_state == 1)
				idat_state = 2;
			if (!(type[0] & 0x20))	/* critical: it cannot be skipped */
				return "an unknown critical chunk";
		}
	}
}

/*
 * Decode the PNG file data (len bytes) into *w by *h 8-bit RGB pixels in a
 * new array *pixels, top row first.  -1 with a message in err (errsize
 * bytes) when the file is not a PNG ppmdiff reads or is damaged.
 */
int
png_decode(const unsigned char *data, size_t len, int *w, int *h,
    irgb_t **pixels, char *err, size_t errsize)
{
	static const unsigned char sig[8] = {137, 'P', 'N', 'G', 13, 10, 26, 10};
	struct png_head ph;
	unsigned char *idat = NULL, *raw = NULL;
	const char *why;
	size_t idatlen = 0, rowbytes, bpp;
	irgb_t *px = NULL;

	memset(&ph, 0, sizeof(ph));
	if (len < 8 || memcmp(data, sig, 8) != 0) {
		snprintf(err, errsize, "not a PNG image");
		return -1;
	}
	if ((why = walk_chunks(data, len, &ph, NULL, &idatlen)) != NULL)
		goto fail;
	idat = malloc(idatlen ? idatlen : 1);
	if (idat == NULL) {
		why = "out of memory";
		goto fail;
	}
	ph.nplte = 0;
	walk_chunks(data, len, &ph, idat, &idatlen);
	rowbytes = ((size_t)ph.w * (size_t)ph.channels * (size_t)ph.depth + 7) / 8;
	bpp = (size_t)ph.channels * (size_t)ph.depth / 8;
	if (bpp == 0)
		bpp = 1;
	if (zlib_inflate(idat, idatlen, (size_t)ph.h * (rowbytes + 1), &raw,
	    &why) < 0)
		goto fail;
	if (unfilter(raw, ph.h, rowbytes, bpp) < 0) {
		why = "a row of an unknown filter type";
		goto fail;
	}
	px = malloc((size_t)ph.w * (size_t)ph.h * sizeof(*px));
	if (px == NULL) {
		why = "out of memory";
		goto fail;
	}
	if (to_rgb(&ph, raw, rowbytes, px, &why) < 0)
		goto fail;
	free(idat);
	free(raw);
	*w = ph.w;
	*h = ph.h;
	*pixels = px;
	return 0;
fail:
	snprintf(err, errsize, "bad PNG: %s", why);
	free(idat);
	free(raw);
	free(px);
	return -1;
}

/*
 * Decode a picture of any kind ppmdiff reads, by its first bytes: PNG, or
 * PPM and PGM (pnm_decode).  As png_decode.
 */
int
picture_decode(const unsigned char *data, size_t len, int *w, int *h,
    irgb_t **pixels, char *err, size_t errsize)
{
	if (len >= 4 && data[0] == 137 && memcmp(data + 1, "PNG", 3) == 0)
		return png_decode(data, len, w, h, pixels, err, errsize);
	if (len >= 2 && data[0] == 'P' && strchr("2356", data[1]) &&
	    data[1] != '\0')
		return pnm_decode(data, len, w, h, pixels, err, errsize);
	snprintf(err, errsize, "not a PPM, PGM or PNG image");
	return -1;
}

/* What a PNG of IHDR's bit depth and colour type is called, in a message. */
static const char *
png_kind(int depth, int colour)
{
	switch (colour) {
	case 0:
		return depth == 16 ? "a 16-bit grey PNG" :
		    "a grey PNG of fewer than 8 bits";
	case 2:
		return "an RGB PNG";
	case 3:
		return "a palette PNG";
	case 4:
		return "a grey and alpha PNG";
	default:
		return "an RGBA PNG";
	}
}

/*
 * Decode a mask of knife edges for ppmdiff -k: a PGM (P5 or P2, any
 * maxval) or an 8-bit grey PNG, into a new array *marks of *w by *h bytes,
 * top row first, 1 where the sample is not 0, else 0.  A picture of
 * another kind is refused, saying what it is: a mask is never colour.  -1
 * with a message in err (errsize bytes).
 */
int
mask_decode(const unsigned char *data, size_t len, int *w, int *h,
    unsigned char **marks, char *err, size_t errsize)
{
	static const char kinds[] = "a mask is a PGM (P5, P2) or an 8-bit "
	    "grey PNG";
	irgb_t *px;
	unsigned char *m;
	size_t i, n;

	if (len >= 2 && data[0] == 'P' && (data[1] == '3' || data[1] == '6')) {
		snprintf(err, errsize, "a colour PPM is not a mask: %s", kinds);
		return -1;
	}
	if (len >= 2 && data[0] == 'P' && (data[1] == '2' || data[1] == '5'))
		return pgm_marks(data, len, w, h, marks, err, errsize);
	if (len < 4 || data[0] != 137 || memcmp(data + 1, "PNG", 3) != 0) {
		snprintf(err, errsize, "not a mask: %s", kinds);
		return -1;
	}
	if (png_decode(data, len, w, h, &px, err, errsize) < 0)
		return -1;
	/* Decoded, so IHDR is the first chunk: depth and type at 24, 25. */
	if (data[24] != 8 || data[25] != 0) {
		snprintf(err, errsize, "%s is not a mask: %s",
		    png_kind(data[24], data[25]), kinds);
		free(px);
		return -1;
	}
	n = (size_t)*w * (size_t)*h;
	m = malloc(n);
	if (m == NULL) {
		snprintf(err, errsize, "out of memory");
		free(px);
		return -1;
	}
	for (i = 0; i < n; i++)
		m[i] = px[i].r != 0;
	free(px);
	*marks = m;
	return 0;
}
