/*
 * out/png.c - writing a picture as a PNG file, with libc only: 8-bit RGB
 * (colour type 2), each row filtered by whichever of the five PNG filters
 * gives the smallest sum of absolute differences, compressed by our own
 * deflate (LZ77 on hash chains with lazy matching, each block in fixed or
 * dynamic Huffman codes, whichever is smaller) in a zlib stream, with our
 * own CRC-32 and Adler-32.  Used by ray (image.c) and by ppmdiff.
 */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

#define WSIZE		32768		/* the deflate window */
#define WMASK		(WSIZE - 1)
#define BUFSIZE		(2 * WSIZE)	/* input kept: the window, the lookahead */
#define MIN_MATCH	3
#define MAX_MATCH	258
#define LOOKAHEAD	(MAX_MATCH + MIN_MATCH + 1)
#define WIN_DIST	(WSIZE - LOOKAHEAD)
#define HASH_BITS	15
#define HASH_SIZE	(1 << HASH_BITS)
#define NIL		(-1)
#define MAX_CHAIN	128	/* candidates tried at each position */
#define GOOD_LEN	8	/* after a match this long, try a quarter of them */
#define NICE_LEN	128	/* a match this long is taken at once */
#define LAZY_LEN	16	/* after a match this long, look no further */
#define TOO_FAR		4096	/* a 3-byte match further away costs more */
#define NSYMS		16384	/* symbols in a block */
#define IDAT_SIZE	65536	/* bytes of compressed data in an IDAT chunk */
#define L_CODES		288	/* literal/length codes (286 used) */
#define D_CODES		30	/* distance codes */
#define BL_CODES	19	/* code length codes */
#define END_BLOCK	256
#define MAX_BITS	15	/* the longest literal/length or distance code */
#define MAX_BL_BITS	7	/* the longest code length code */

/* The compressor's state: the input window, the hash chains, a block of symbols, the output. */
struct deflate {
	FILE *out;
	int err;			/* a write failed (errno says why) */
	unsigned long adler;		/* Adler-32 of the input so far */
	unsigned char buf[BUFSIZE];	/* the input: window, then lookahead */
	int len;			/* bytes in buf */
	int pos;			/* the next byte to compress */
	int head[HASH_SIZE];		/* latest position of each hash, or NIL */
	int prev[WSIZE];		/* the position before it of the same hash */
	int prev_len, prev_dist;	/* the match found at pos - 1 */
	int pending;			/* buf[pos - 1] is not yet emitted */
	unsigned short sym_lit[NSYMS];	/* a literal byte, or a match length */
	unsigned short sym_dist[NSYMS];	/* 0 for a literal, or the distance */
	int nsyms;
	unsigned long bits;		/* bits not yet output, first lowest */
	int nbits;
	unsigned char idat[IDAT_SIZE];	/* compressed bytes of the next IDAT */
	size_t nidat;
};

/* Huffman codes: lengths and (bit-reversed) codes. */
struct code {
	unsigned char len[L_CODES];
	unsigned short code[L_CODES];
};

static const unsigned short len_base[29] = {
	3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51,
	59, 67, 83, 99, 115, 131, 163, 195, 227, 258
};
static const unsigned char len_extra[29] = {
	0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4,
	4, 5, 5, 5, 5, 0
};
static const unsigned short dist_base[D_CODES] = {
	1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385,
	513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385,
	24577
};
static const unsigned char dist_extra[D_CODES] = {
	0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10,
	10, 11, 11, 12, 12, 13, 13
};
/* The order in which the code length code lengths are sent. */
static const unsigned char bl_order[BL_CODES] = {
	16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15
};

/*
 * The CRC-32 of PNG and zlib (polynomial 0xEDB88320, reflected) of len
 * bytes, continuing crc (0 to start).
 */
unsigned long
png_crc32(unsigned long crc, const unsigned char *buf, size_t len)
{
	static unsigned long table[256];
	static int ready;
	unsigned long c;
	int n, k;

	if (!ready) {
		for (n = 0; n < 256; n++) {
			c = (unsigned long)n;
			for (k = 0; k < 8; k++)
				c = c & 1 ? 0xedb88320UL ^ (c >> 1) : c >> 1;
			table[n] = c;
		}
		ready = 1;
	}
	crc = ~crc & 0xffffffffUL;
	while (len-- > 0)
		crc = table[(crc ^ *buf++) & 0xff] ^ (crc >> 8);
	return ~crc & 0xffffffffUL;
}

/* The Adler-32 of zlib of len bytes, continuing adler (1 to start). */
unsigned long
png_adler32(unsigned long adler, const unsigned char *buf, size_t len)
{
	unsigned long a = adler & 0xffff, b = (adler >> 16) & 0xffff;
	size_t n;

	while (len > 0) {
		n = len < 5552 ? len : 5552;	/* b stays below 2^32 */
		len -= n;
		while (n-- > 0) {
			a += *buf++;
			b += a;
		}
		a %= 65521;
		b %= 65521;
	}
	return b << 16 | a;
}

/* Does path name a PNG file (it ends in ".png", in any case)? */
int
png_name(const char *path)
{
	size_t n = path ? strlen(path) : 0;
	const char *ext = "png", *s;
	int i;

	if (n < 4 || path[n - 4] != '.')
		return 0;
	s = path + n - 3;
	for (i = 0; i < 3; i++)
		if (s[i] != ext[i] && s[i] != ext[i] - 'a' + 'A')
			return 0;
	return 1;
}

/* Store v big-endian in 4 bytes at p. */
static void
put32(unsigned char *p, unsigned long v)
{
	p[0] = (unsigned char)(v >> 24);
	p[1] = (unsigned char)(v >> 16);
	p[2] = (unsigned char)(v >> 8);
	p[3] = (unsigned char)v;
}

/* Write one chunk of the given type and data to out; -1 on an error. */
static int
write_chunk(FILE *out, const char *type, const unsigned char *data,
    size_t len)
{
	unsigned char head[8], tail[4];
	unsigned long crc;

	put32(head, (unsigned long)len);
	memcpy(head + 4, type, 4);
	crc = png_crc32(0, head + 4, 4);
	crc = png_crc32(crc, data, len);
	put32(tail, crc);
	if (fwrite(head, 1, 8, out) != 8)
		return -1;
	if (len > 0 && fwrite(data, 1, len, out) != len)
		return -1;
	if (fwrite(tail, 1, 4, out) != 4)
		return -1;
	return 0;
}

/* Write the compressed bytes gathered so far as an IDAT chunk. */
static void
flush_idat(struct deflate *z)
{
	if (!z->err && z->nidat > 0 &&
	    write_chunk(z->out, "IDAT", z->idat, z->nidat) < 0)
		z->err = 1;
	z->nidat = 0;
}

/* Output one byte of the zlib stream. */
static void
put_byte(struct deflate *z, unsigned int c)
{
	z->idat[z->nidat++] = (unsigned char)c;
	if (z->nidat == IDAT_SIZE)
		flush_idat(z);
}

/* Output the n (at most 16) low bits of v, lowest first. */
static void
put_bits(struct deflate *z, unsigned long v, int n)
{
	z->bits |= v << z->nbits;
	z->nbits += n;
	while (z->nbits >= 8) {
		put_byte(z, (unsigned int)(z->bits & 0xff));
		z->bits >>= 8;
		z->nbits -= 8;
	}
}

/* Output the bits up to the next byte boundary, padded with zeros. */
static void
align_bits(struct deflate *z)
{
	if (z->nbits > 0)
		put_bits(z, 0, 8 - z->nbits);
}

/*
 * The lengths of a Huffman code for freq[0..n-1] into len, none longer
 * than limit: a Huffman tree, built again on halved frequencies while it
 * is too deep.  At least two symbols get a code, so that the code is
 * complete.
 */
static void
huff_lengths(const unsigned long *freq, int n, int limit, unsigned char *len)
{
	unsigned long w[2 * L_CODES];
	int parent[2 * L_CODES], depth[2 * L_CODES], alive[2 * L_CODES];
	int i, k, nodes, used, a, b, deepest;

	for (i = 0, used = 0; i < n; i++) {
		w[i] = freq[i];
		used += freq[i] > 0;
	}
	for (i = 0; i < n && used < 2; i++)
		if (w[i] == 0) {
			w[i] = 1;
			used++;
		}
	for (;;) {
		nodes = n;
		for (i = 0; i < n; i++) {
			alive[i] = w[i] > 0;
			parent[i] = -1;
		}
		for (k = 1; k < used; k++) {
			a = b = -1;
			for (i = 0; i < nodes; i++) {
				if (!alive[i])
					continue;
				if (a < 0 || w[i] < w[a]) {
					b = a;
					a = i;
				} else if (b < 0 || w[i] < w[b]) {
					b = i;
				}
			}
			w[nodes] = w[a] + w[b];
			alive[nodes] = 1;
			parent[nodes] = -1;
			alive[a] = alive[b] = 0;
			parent[a] = parent[b] = nodes++;
		}
		deepest = 0;
		for (i = nodes - 1; i >= 0; i--) {
			depth[i] = parent[i] < 0 ? 0 : depth[parent[i]] + 1;
			if (depth[i] > deepest)
				deepest = depth[i];
		}
		if (deepest <= limit)
			break;
		for (i = 0; i < n; i++)
			w[i] = w[i] > 0 ? (w[i] + 1) / 2 : 0;
	}
	for (i = 0; i < n; i++)
		len[i] = (unsigned char)(w[i] > 0 ? depth[i] : 0);
}

/*
 * The canonical codes of the lengths c->len[0..n-1], bit-reversed for
 * output (0 for an unused symbol).  They are made in an array of their own
 * and copied: gcc 12 for aarch64 (-O1 and above) addressed c->code[i] from
 * the pointer to c->len[i], as 288 - c + 2 * &c->len[i], then took the
 * function for one that stores nothing through c and dropped every call,
 * so that the PNGs held codes from the stack (make test-arm found it).
 */
static void
huff_codes(struct code *c, int n)
{
	unsigned short codes[L_CODES];
	int count[MAX_BITS + 1] = {0}, next[MAX_BITS + 1];
	int i, bits, code = 0, r, k;

	for (i = 0; i < n; i++)
		count[c->len[i]]++;
	count[0] = 0;
	for (bits = 1; bits <= MAX_BITS; bits++) {
		code = (code + count[bits - 1]) << 1;
		next[bits] = code;
	}
	for (i = 0; i < n; i++) {
		code = c->len[i] > 0 ? next[c->len[i]]++ : 0;
		for (r = 0, k = 0; k < c->len[i]; k++, code >>= 1)
			r = r << 1 | (code & 1);
		codes[i] = (unsigned short)r;
	}
	memcpy(c->code, codes, (size_t)n * sizeof(codes[0]));
}

/* The length code (0..28) of a match length. */
static int
len_code(int len)
{
	int i = 28;

	while (len_base[i] > len)
		i--;
	return i;
}

/* The distance code of a distance. */
static int
dist_code(int dist)
{
	int i = D_CODES - 1;

	while (dist_base[i] > dist)
		i--;
	return i;
}

/*
 * The code lengths of the literal/length code (hlit of them) then of the
 * distance code (hdist), run-length coded into sym and extra; returns the
 * number of symbols.
 */
static int
rle_lengths(const unsigned char *lens, int total, unsigned char *sym,
    unsigned char *extra)
{
	int i = 0, n = 0, run, k;

	while (i < total) {
		for (run = 1; i + run < total && lens[i + run] == lens[i]; run++)
			;
		if (lens[i] == 0 && run >= 3) {
			k = run < 138 ? run : 138;
			sym[n] = k >= 11 ? 18 : 17;
			extra[n++] = (unsigned char)(k - (k >= 11 ? 11 : 3));
			i += k;
		} else if (lens[i] != 0 && i > 0 && lens[i - 1] == lens[i] &&
		    run >= 3) {
			k = run < 6 ? run : 6;
			sym[n] = 16;
			extra[n++] = (unsigned char)(k - 3);
			i += k;
		} else {
			sym[n] = lens[i];
			extra[n++] = 0;
			i++;
		}
	}
	return n;
}

/* Output the block's symbols in the codes lit and dist, then the end of the block. */
static void
put_symbols(struct deflate *z, const struct code *lit, const struct code *dist)
{
	int i, c, len, d;

	for (i = 0; i < z->nsyms; i++) {
		d = z->sym_dist[i];
		if (d == 0) {
			c = z->sym_lit[i];
			put_bits(z, lit->code[c], lit->len[c]);
			continue;
		}
		len = z->sym_lit[i];
		c = len_code(len);
		put_bits(z, lit->code[257 + c], lit->len[257 + c]);
		put_bits(z, (unsigned long)(len - len_base[c]), len_extra[c]);
		c = dist_code(d);
		put_bits(z, dist->code[c], dist->len[c]);
		put_bits(z, (unsigned long)(d - dist_base[c]), dist_extra[c]);
	}
	put_bits(z, lit->code[END_BLOCK], lit->len[END_BLOCK]);
}

/* The bits of the symbols of frequencies freq[0..n-1] in code lengths len. */
static unsigned long
cost(const unsigned long *freq, const unsigned char *len, int n)
{
	unsigned long bits = 0;
	int i;

	for (i = 0; i < n; i++)
		bits += freq[i] * len[i];
	return bits;
}

/*
 * Output the symbols gathered as one block, last or not, in fixed or in
 * dynamic Huffman codes, whichever takes fewer bits.
 */
static void
write_block(struct deflate *z, int last)
{
	unsigned long lfreq[L_CODES] = {0}, dfreq[D_CODES] = {0};
	unsigned long blfreq[BL_CODES] = {0}, fixed_bits, dyn_bits;
	unsigned char lens[L_CODES + D_CODES], sym[L_CODES + D_CODES];
	unsigned char extra[L_CODES + D_CODES];
	static const unsigned char bl_extra[3] = {2, 3, 7};
	struct code lit, dist, bl, flit, fdist;
	int i, hlit, hdist, hclen, nrle;

	for (i = 0; i < z->nsyms; i++) {
		if (z->sym_dist[i] == 0) {
			lfreq[z->sym_lit[i]]++;
		} else {
			lfreq[257 + len_code(z->sym_lit[i])]++;
			dfreq[dist_code(z->sym_dist[i])]++;
		}
	}
	lfreq[END_BLOCK] = 1;

	/* The dynamic codes and their header. */
	huff_lengths(lfreq, 286, MAX_BITS, lit.len);
	lit.len[286] = lit.len[287] = 0;
	huff_lengths(dfreq, D_CODES, MAX_BITS, dist.len);
	for (hlit = 286; lit.len[hlit - 1] == 0; hlit--)
		;
	for (hdist = D_CODES; hdist > 1 && dist.len[hdist - 1] == 0; hdist--)
		;
	memcpy(lens, lit.len, (size_t)hlit);
	memcpy(lens + hlit, dist.len, (size_t)hdist);
	nrle = rle_lengths(lens, hlit + hdist, sym, extra);
	for (i = 0; i < nrle; i++)
		blfreq[sym[i]]++;
	huff_lengths(blfreq, BL_CODES, MAX_BL_BITS, bl.len);
	for (hclen = BL_CODES; bl.len[bl_order[hclen - 1]] == 0; hclen--)
		;
	if (hclen < 4)
		hclen = 4;
	dyn_bits = 3 + 5 + 5 + 4 + 3 * (unsigned long)hclen +
	    cost(blfreq, bl.len, BL_CODES) + 2 * blfreq[16] + 3 * blfreq[17] +
	    7 * blfreq[18] + cost(lfreq, lit.len, L_CODES) +
	    cost(dfreq, dist.len, D_CODES);

	/* The fixed codes. */
	for (i = 0; i < L_CODES; i++)
		flit.len[i] = i < 144 ? 8 : i < 256 ? 9 : i < 280 ? 7 : 8;
	for (i = 0; i < D_CODES; i++)
		fdist.len[i] = 5;
	fixed_bits = 3 + cost(lfreq, flit.len, L_CODES) +
	    cost(dfreq, fdist.len, D_CODES);

	put_bits(z, (unsigned long)last, 1);
	if (fixed_bits <= dyn_bits) {
		put_bits(z, 1, 2);
		huff_codes(&flit, L_CODES);
		huff_codes(&fdist, D_CODES);
		put_symbols(z, &flit, &fdist);
	} else {
		put_bits(z, 2, 2);
		put_bits(z, (unsigned long)(hlit - 257), 5);
		put_bits(z, (unsigned long)(hdist - 1), 5);
		put_bits(z, (unsigned long)(hclen - 4), 4);
		for (i = 0; i < hclen; i++)
			put_bits(z, bl.len[bl_order[i]], 3);
		huff_codes(&bl, BL_CODES);
		for (i = 0; i < nrle; i++) {
			put_bits(z, bl.code[sym[i]], bl.len[sym[i]]);
			if (sym[i] >= 16)
				put_bits(z, extra[i], bl_extra[sym[i] - 16]);
		}
		huff_codes(&lit, L_CODES);
		huff_codes(&dist, D_CODES);
		put_symbols(z, &lit, &dist);
	}
	z->nsyms = 0;
}

/* Add a literal (dist 0) or a match to the block; a full block is output. */
static void
emit(struct deflate *z, int lit_or_len, int dist)
{
	z->sym_lit[z->nsyms] = (unsigned short)lit_or_len;
	z->sym_dist[z->nsyms] = (unsigned short)dist;
	if (++z->nsyms == NSYMS)
		write_block(z, 0);
}

/* Enter position p in the hash chains; returns the previous position of its hash, or NIL. */
static int
insert(struct deflate *z, int p)
{
	unsigned long v;
	int h, old;

	if (p + MIN_MATCH > z->len)
		return NIL;
	v = (unsigned long)z->buf[p] << 16 | (unsigned long)z->buf[p + 1] << 8 |
	    z->buf[p + 2];
	h = (int)(((v * 2654435761UL) & 0xffffffffUL) >> (32 - HASH_BITS));
	old = z->head[h];
	z->prev[p & WMASK] = old;
	z->head[h] = p;
	return old;
}

/*
 * The longest match for the bytes at pos among the earlier positions of
 * the chain from cand, its distance in *dist; 0 when there is none worth
 * coding.
 */
static int
longest_match(struct deflate *z, int cand, int *dist)
{
	const unsigned char *s = z->buf + z->pos, *c;
	int best = 0, max = z->len - z->pos, limit = z->pos - WIN_DIST;
	int chain = z->prev_len >= GOOD_LEN ? MAX_CHAIN / 4 : MAX_CHAIN;
	int n, next;

	if (max > MAX_MATCH)
		max = MAX_MATCH;
	while (cand != NIL && cand >= limit && chain-- > 0) {
		c = z->buf + cand;
		if (c[best] == s[best]) {
			for (n = 0; n < max && c[n] == s[n]; n++)
				;
			if (n > best) {
				best = n;
				*dist = z->pos - cand;
				if (n >= NICE_LEN || n == max)
					break;
			}
		}
		next = z->prev[cand & WMASK];
		if (next >= cand)
			break;
		cand = next;
	}
	if (best < MIN_MATCH || (best == MIN_MATCH && *dist > TOO_FAR))
		return 0;
	return best;
}

/*
 * Compress the input in the buffer, keeping a lookahead of LOOKAHEAD bytes
 * unless finishing.  A match found at pos - 1 is taken only if the one at
 * pos is not longer (lazy matching).
 */
static void
compress(struct deflate *z, int finish)
{
	int cand, len, dist = 0, k;

	while (z->pos < z->len) {
		if (!finish && z->len - z->pos < LOOKAHEAD)
			return;
		cand = insert(z, z->pos);
		len = 0;
		if (cand != NIL && z->prev_len < LAZY_LEN)
			len = longest_match(z, cand, &dist);
		if (z->prev_len >= MIN_MATCH && len <= z->prev_len) {
			emit(z, z->prev_len, z->prev_dist);
			for (k = 1; k <= z->prev_len - 2; k++)
				insert(z, z->pos + k);
			z->pos += z->prev_len - 1;
			z->prev_len = 0;
			z->pending = 0;
			continue;
		}
		if (z->pending)
			emit(z, z->buf[z->pos - 1], 0);
		z->prev_len = len;
		z->prev_dist = dist;
		z->pending = 1;
		z->pos++;
	}
	if (finish && z->pending) {
		emit(z, z->buf[z->pos - 1], 0);
		z->pending = 0;
	}
}

/* Move the window down by WSIZE bytes to make room for more input. */
static void
slide(struct deflate *z)
{
	int i;

	memmove(z->buf, z->buf + WSIZE, (size_t)(z->len - WSIZE));
	z->len -= WSIZE;
	z->pos -= WSIZE;
	for (i = 0; i < HASH_SIZE; i++)
		z->head[i] = z->head[i] >= WSIZE ? z->head[i] - WSIZE : NIL;
	for (i = 0; i < WSIZE; i++)
		z->prev[i] = z->prev[i] >= WSIZE ? z->prev[i] - WSIZE : NIL;
}

/* Compress n more bytes of input. */
static void
deflate_feed(struct deflate *z, const unsigned char *data, size_t n)
{
	size_t k;

	z->adler = png_adler32(z->adler, data, n);
	while (n > 0 && !z->err) {
		if (z->len == BUFSIZE)
			slide(z);
		k = (size_t)(BUFSIZE - z->len);
		if (k > n)
			k = n;
		memcpy(z->buf + z->len, data, k);
		z->len += (int)k;
		data += k;
		n -= k;
		compress(z, 0);
	}
}

/* Start a zlib stream written as IDAT chunks to out. */
static void
deflate_start(struct deflate *z, FILE *out)
{
	int i;

	z->out = out;
	z->err = 0;
	z->adler = 1;
	z->len = z->pos = 0;
	for (i = 0; i < HASH_SIZE; i++)
		z->head[i] = NIL;
	z->prev_len = z->prev_dist = z->pending = 0;
	z->nsyms = 0;
	z->bits = 0;
	z->nbits = 0;
	z->nidat = 0;
	put_byte(z, 0x78);	/* deflate, 32 KiB window */
	put_byte(z, 0x9c);	/* default level; 0x789c is a multiple of 31 */
}

/* Compress the rest, end the stream with its Adler-32, write the last IDAT. */
static void
deflate_finish(struct deflate *z)
{
	compress(z, 1);
	write_block(z, 1);
	align_bits(z);
	put_byte(z, (unsigned int)(z->adler >> 24) & 0xff);
	put_byte(z, (unsigned int)(z->adler >> 16) & 0xff);
	put_byte(z, (unsigned int)(z->adler >> 8) & 0xff);
	put_byte(z, (unsigned int)z->adler & 0xff);
	flush_idat(z);
}

/* The Paeth predictor of PNG's filter 4 (the reader's too, out/pngread.c). */
int
png_paeth(int a, int b, int c)
{
	int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);

	if (pa <= pb && pa <= pc)
		return a;
	return pb <= pc ? b : c;
}

/*
 * Filter the row of n bytes (up: the row above, NULL for the first) with
 * each of the five filters (bpp bytes a pixel) into cand (5 rows of n + 1 bytes, each after
 * its filter type byte); returns the one whose bytes, read as signed, have
 * the smallest sum of absolute values.
 */
static const unsigned char *
filter_row(const unsigned char *row, const unsigned char *up, size_t n,
    size_t bpp, unsigned char *cand)
{
	unsigned long sum, best_sum = 0;
	unsigned char *f;
	size_t i;
	int t, best = 0, a, b, c, v;

	for (t = 0; t < 5; t++) {
		f = cand + (size_t)t * (n + 1);
		f[0] = (unsigned char)t;
		sum = 0;
		for (i = 0; i < n; i++) {
			a = i >= bpp ? row[i - bpp] : 0;
			b = up ? up[i] : 0;
			c = up && i >= bpp ? up[i - bpp] : 0;
			switch (t) {
			case 0:
				v = row[i];
				break;
			case 1:
				v = row[i] - a;
				break;
			case 2:
				v = row[i] - b;
				break;
			case 3:
				v = row[i] - (a + b) / 2;
				break;
			default:
				v = row[i] - png_paeth(a, b, c);
				break;
			}
			f[i + 1] = (unsigned char)(v & 0xff);
			sum += f[i + 1] < 128 ? f[i + 1] : 256 - f[i + 1];
		}
		if (t == 0 || sum < best_sum) {
			best = t;
			best_sum = sum;
		}
	}
	return cand + (size_t)best * (n + 1);
}

/*
 * Write the w by h picture pixels (top row first) to out as a PNG and
 * flush it; -1 on an error, with errno saying why.
 */
int
png_write(FILE *out, const irgb_t *pixels, int w, int h)
{
	return png_write_bytes(out, (const unsigned char *)pixels, w, h, 3);
}

/*
 * Write w by h pixels of bpp bytes (3: RGB, 1: grey), top row first, to
 * out as a PNG and flush it; -1 on an error, with errno saying why.
 */
int
png_write_bytes(FILE *out, const unsigned char *px, int w, int h, int bpp)
{
	static const unsigned char sig[8] = {137, 'P', 'N', 'G', '\r', '\n',
	    26, '\n'};
	const unsigned char *row;
	size_t n = (size_t)w * (size_t)bpp;
	unsigned char ihdr[13], *cand;
	struct deflate *z;
	int y, rc = -1;

	z = malloc(sizeof(*z));
	cand = malloc(5 * (n + 1));
	if (z == NULL || cand == NULL) {
		errno = ENOMEM;
		goto done;
	}
	put32(ihdr, (unsigned long)w);
	put32(ihdr + 4, (unsigned long)h);
	ihdr[8] = 8;		/* bits per channel */
	ihdr[9] = bpp == 1 ? 0 : 2;	/* grey or RGB */
	ihdr[10] = ihdr[11] = ihdr[12] = 0;	/* deflate, filters, no interlace */
	if (fwrite(sig, 1, 8, out) != 8 ||
	    write_chunk(out, "IHDR", ihdr, sizeof(ihdr)) < 0)
		goto done;
	deflate_start(z, out);
	for (y = 0; y < h && !z->err; y++) {
		row = filter_row(px + (size_t)y * n,
		    y > 0 ? px + (size_t)(y - 1) * n : NULL, n, (size_t)bpp,
		    cand);
		deflate_feed(z, row, n + 1);
	}
	if (!z->err)
		deflate_finish(z);
	if (z->err || write_chunk(out, "IEND", NULL, 0) < 0 ||
	    fflush(out) != 0)
		goto done;
	rc = 0;
done:
	free(z);
	free(cand);
	return rc;
}
