/*
 * dump.c - the lines of the model dump (the log the course's program
 * prints before it renders): "label" in 12 columns, then numbers in "%6.1f"
 * or "%6d".  A scene of ten thousand spheres prints some forty thousand
 * numbers, and printf's general conversion of a double (exact decimal
 * expansion, locale, padding rules) costs more than parsing them did; so
 * the numbers are written here, digit by digit, with the bytes printf
 * would give.  Anything out of the quick path's range goes to snprintf.
 */
#include <assert.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

/* The room of a line: a label or name longer than this goes to fprintf. */
#define DUMP_LINE	160
/* The most numbers a line has (a vector's three). */
#define DUMP_NUMS	3

/*
 * Write the decimal digits of u at p, most significant first; return
 * their number.
 */
static int
put_digits(char *p, uint64_t u)
{
	char tmp[24];
	int n = 0, k;

	do {
		tmp[n++] = (char)('0' + u % 10);
		u /= 10;
	} while (u > 0);
	for (k = 0; k < n; k++)
		p[k] = tmp[n - 1 - k];
	return n;
}

/* Pad the n characters at p on the left with spaces to width w; the new length. */
static int
pad_left(char *p, int n, int w)
{
	if (n >= w)
		return n;
	memmove(p + (w - n), p, (size_t)n);
	memset(p, ' ', (size_t)(w - n));
	return w;
}

/*
 * x in tenths, rounded as printf rounds: to nearest, a tie to even (the
 * default rounding mode, which the renderer never changes); into *tenths,
 * with 0 returned; -1 when |x| >= 2^52 or x is not finite (no quick path).
 * x = m 2^-s exactly, m < 2^53, so 10 m < 2^57 fits in 64 bits, and its
 * integer part and remainder below 2^s are exact.
 */
static int
tenths_of(double x, uint64_t *tenths)
{
	uint64_t bits, m, q, r, half;
	int e, s;

	memcpy(&bits, &x, sizeof(bits));
	e = (int)((bits >> 52) & 0x7ff);
	m = bits & (((uint64_t)1 << 52) - 1);
	if (e == 0x7ff)
		return -1;
	if (e == 0)
		e = 1;		/* subnormal: no hidden bit */
	else
		m |= (uint64_t)1 << 52;
	s = 1075 - e;
	if (s <= 0)
		return -1;
	if (s >= 58) {		/* 10 m < 2^57 <= half: it rounds to 0 */
		*tenths = 0;
		return 0;
	}
	m *= 10;
	q = m >> s;
	r = m & (((uint64_t)1 << s) - 1);
	half = (uint64_t)1 << (s - 1);
	if (r > half || (r == half && (q & 1)))
		q++;
	*tenths = q;
	return 0;
}

/*
 * Write x at p as printf's "%6.1f" writes it (a minus sign for every x
 * with the sign bit, -0.0 included); return the length (no NUL), at most
 * 20.  -1, with nothing written, when |x| >= 2^52 or x is not finite:
 * printf then (1e300 takes 302 characters).
 */
int
dump_fixed(char *p, double x)
{
	uint64_t t;
	int n = 0;

	if (tenths_of(x, &t) < 0)
		return -1;
	if (signbit(x))
		p[n++] = '-';
	n += put_digits(p + n, t / 10);
	p[n++] = '.';
	p[n++] = (char)('0' + t % 10);
	return pad_left(p, n, 6);
}

/* Write i at p as printf's "%6d" writes it; return the length. */
static int
dump_int(char *p, int i)
{
	int n = 0;
	uint64_t u = i < 0 ? (uint64_t)-(int64_t)i : (uint64_t)i;

	if (i < 0)
		p[n++] = '-';
	n += put_digits(p + n, u);
	return pad_left(p, n, 6);
}

/*
 * Write s, n bytes, at p, padded on the right to width w ("%-12s"); return
 * the length.
 */
static int
put_label(char *p, const char *s, int n, int w)
{
	memcpy(p, s, (size_t)n);
	for (; n < w; n++)
		p[n] = ' ';
	return n;
}

/* dump_line with printf, for what the quick path does not take. */
static void
dump_line_printf(FILE *out, const char *label, int n, const double *v,
    const int *ints, const char *tail)
{
	int k;

	fprintf(out, "%-12s", label);
	for (k = 0; k < n; k++)
		if (ints)
			fprintf(out, "%6d", ints[k]);
		else
			fprintf(out, "%6.1f", v[k]);
	fputs(tail, out);
}

/*
 * Print "label" in 12 columns, the n (at most DUMP_NUMS) numbers v in
 * "%6.1f" (or, with ints != NULL, the n ints in "%6d"), then tail: the
 * lines of the dump.
 */
void
dump_line(FILE *out, const char *label, int n, const double *v,
    const int *ints, const char *tail)
{
	char buf[DUMP_LINE + DUMP_NUMS * 24];
	size_t tl = strlen(tail), ll = strlen(label);
	int len, k, w;

	assert(n <= DUMP_NUMS);
	if (ll + tl > DUMP_LINE) {
		dump_line_printf(out, label, n, v, ints, tail);
		return;
	}
	len = put_label(buf, label, (int)ll, 12);
	for (k = 0; k < n; k++) {
		w = ints ? dump_int(buf + len, ints[k]) : dump_fixed(buf + len,
		    v[k]);
		if (w < 0) {
			dump_line_printf(out, label, n, v, ints, tail);
			return;
		}
		len += w;
	}
	memcpy(buf + len, tail, tl);
	fwrite(buf, 1, (size_t)len + tl, out);
}

/* Print "label  x  y  z" and then tail. */
void
dump_xyz(FILE *out, const char *label, const vec_t *v, const char *tail)
{
	double xyz[3];

	xyz[0] = v->x;
	xyz[1] = v->y;
	xyz[2] = v->z;
	dump_line(out, label, 3, xyz, NULL, tail);
}

/* Print "label  x  y  z" in the log's layout (%-12s, then %6.1f each). */
void
dump_vec(FILE *out, const char *label, const vec_t *v)
{
	dump_xyz(out, label, v, " \n");
}

/* Print "label  a  b" in the log's layout. */
void
dump_pair(FILE *out, const char *label, double a, double b)
{
	double ab[2];

	ab[0] = a;
	ab[1] = b;
	dump_line(out, label, 2, ab, NULL, "\n");
}

/* Print "label  a" in the log's layout. */
void
dump_num(FILE *out, const char *label, double a)
{
	dump_line(out, label, 1, &a, NULL, " \n");
}

/* Print the heading line of an entity: "kind  name" ("%-12s %s \n"). */
void
dump_head(FILE *out, const char *kind, const char *name)
{
	char buf[2 * DUMP_LINE + 16];
	size_t nl = strlen(name), kl = strlen(kind);
	int len;

	if (kl + nl > 2 * DUMP_LINE) {
		fprintf(out, "%-12s %s \n", kind, name);
		return;
	}
	len = put_label(buf, kind, (int)kl, 12);
	buf[len++] = ' ';
	memcpy(buf + len, name, nl);
	len += (int)nl;
	buf[len++] = ' ';
	buf[len++] = '\n';
	fwrite(buf, 1, (size_t)len, out);
}
