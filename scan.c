/*
 * scan.c - the tokenizer of the scene language.
 *
 * A scene is a stream of tokens separated by white space.  Braces are
 * tokens of their own even when written against a word, and '#' starts a
 * comment that runs to the end of the line.  The scanner reads from memory
 * or from a file in pieces (scan_stream), and keeps its whole state in a
 * scan_t, so that it can be used again and again (the fuzz harness does)
 * without leaking anything.
 */
#include <errno.h>
#include <float.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

/* Longest piece of a token quoted in a message. */
#define QUOTE_LEN 40

/* Start scanning text, of len bytes, that messages call fname. */
void
scan_init(scan_t *s, const char *fname, const char *text, size_t len)
{
	memset(s, 0, sizeof(*s));
	s->fname = fname;
	s->text = text;
	s->len = len;
	s->line = 1;
	s->lastline = 1;
}

/*
 * Read the scan's file from s->in, s->limit bytes at most, in pieces
 * (scan_next asks for the next when it reaches the end of one), with
 * s->inname the file's name in the messages of the limit and of a read
 * error.  The caller gives the buffer, SCAN_CHUNK bytes.
 */
void
scan_stream(scan_t *s, FILE *in, const char *inname, char *chunk,
    unsigned long long limit)
{
	s->in = in;
	s->inname = inname;
	s->chunk = chunk;
	s->limit = limit;
	s->text = chunk;
	s->len = 0;
	s->pos = 0;
}

/*
 * Read the next piece of the file into the buffer; 0 at its end, also
 * after a read error or past the limit, whose message becomes the scan's
 * error (model_parse reports it before any other).
 */
static int
refill(scan_t *s)
{
	size_t got;

	if (s->in == NULL)
		return 0;
	got = fread(s->chunk, 1, SCAN_CHUNK, s->in);
	s->pos = 0;
	s->len = got;
	s->total += got;
	if (s->total > s->limit) {
		snprintf(s->err, sizeof(s->err), "%.300s is larger than the "
		    "%llu MiB limit", s->inname, s->limit / (1024 * 1024));
		s->len = 0;
	} else if (got == 0 && ferror(s->in)) {
		snprintf(s->err, sizeof(s->err), "cannot read %.300s: %s",
		    s->inname, strerror(errno));
	}
	if (s->len == 0) {
		s->in = NULL;	/* the end: never read again */
		return 0;
	}
	/*
	 * At the end of the file already: this piece is the last, and a
	 * terminal's Ctrl-D is not asked for twice (a read after it waits
	 * for more typing).
	 */
	if (feof(s->in))
		s->in = NULL;
	return 1;
}

/* What a byte is to the scanner: white space, or the end of a word. */
enum { SPACE = 1, WORD_END = 2 };

/*
 * Each byte's class, looked up once per byte where five or six
 * comparisons were made: the scanner's loops run over every byte of a
 * scene of a million objects.
 */
static const unsigned char byte_class[256] = {
	['\t'] = SPACE | WORD_END, ['\n'] = SPACE | WORD_END,
	['\v'] = SPACE | WORD_END, ['\f'] = SPACE | WORD_END,
	['\r'] = SPACE | WORD_END, [' '] = SPACE | WORD_END,
	['{'] = WORD_END, ['}'] = WORD_END, ['#'] = WORD_END
};

/* Is c a byte that separates tokens? */
static int
is_space(int c)
{
	return byte_class[c] & SPACE;
}

/* Skip white space and comments, counting lines; 0 at the end of the text. */
static int
skip_blanks(scan_t *s)
{
	int comment = 0;

	for (;;) {
		while (s->pos < s->len) {
			int c = (unsigned char)s->text[s->pos];

			if (comment) {
				if (c == '\n')
					comment = 0;
				else
					s->pos++;
			} else if (c == '#') {
				comment = 1;
				s->pos++;
			} else if (is_space(c)) {
				if (c == '\n')
					s->line++;
				s->pos++;
			} else {
				return 1;
			}
		}
		if (!refill(s))
			return 0;
	}
}

/* Append n bytes at p to the current token, as much as the buffer holds. */
static void
token_add(scan_t *s, const char *p, size_t n)
{
	size_t room = sizeof(s->tok) - 1 - (s->toklen < sizeof(s->tok) - 1 ?
	    s->toklen : sizeof(s->tok) - 1);

	memcpy(s->tok + (sizeof(s->tok) - 1 - room), p, n < room ? n : room);
	s->toklen += n;
}

/*
 * Read the next token into s->tok; return 0 at the end of the text.
 * A token longer than the buffer keeps its true length in s->toklen, so
 * that the loader can refuse it by name.  The end of the text is on the
 * line of the last token, as gcc reports it: blank lines and comments after
 * it do not move an error there.  A token may span two pieces of a file.
 */
int
scan_next(scan_t *s)
{
	size_t start;

	if (s->pushed) {
		s->pushed = 0;
		return !s->at_eof;
	}
	if (!skip_blanks(s)) {
		s->tokline = s->lastline;
		s->at_eof = 1;
		s->tok[0] = '\0';
		s->toklen = 0;
		return 0;
	}
	s->tokline = s->lastline = s->line;
	s->toklen = 0;
	if (s->text[s->pos] == '{' || s->text[s->pos] == '}') {
		token_add(s, s->text + s->pos, 1);
		s->pos++;
	} else {
		do {
			start = s->pos;
			while (s->pos < s->len) {
				if (byte_class[(unsigned char)s->text[s->pos]] &
				    WORD_END)
					break;
				s->pos++;
			}
			token_add(s, s->text + start, s->pos - start);
		} while (s->pos == s->len && refill(s));
	}
	s->tok[s->toklen < sizeof(s->tok) - 1 ? s->toklen :
	    sizeof(s->tok) - 1] = '\0';
	return 1;
}

/*
 * The number that the text tok begins with, and in *end where it stops, as
 * strtod gives them; the same double, for a few times less work on the
 * numbers scripts write.  A plain decimal [+-]ddd.ddd whose digits make a
 * whole number m of at most 2^53 with f <= 22 digits after the point is m
 * / 10^f, both exact doubles, and one division, rounded as IEEE rounds,
 * is the nearest double to the decimal, which strtod (correctly rounded)
 * gives too.  That holds only where the division is rounded once, to
 * double (FLT_EVAL_METHOD 0: the makefile builds this file with SSE on
 * x86-64); with x87 excess precision it would be rounded twice, and every
 * number goes to strtod.  Anything else (exponents, hex, inf, nan, long
 * mantissas) goes to strtod as well.
 */
double
scan_strtod(const char *tok, char **end)
{
#if FLT_EVAL_METHOD == 0
	static const double tens[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6,
	    1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17,
	    1e18, 1e19, 1e20, 1e21, 1e22};
	const char *p = tok;
	uint64_t m = 0;
	int neg = 0, digits = 0, frac = 0, point = 0;
	double v;

	if (*p == '-' || *p == '+')
		neg = *p++ == '-';
	for (;; p++) {
		if (*p >= '0' && *p <= '9') {
			if (++digits > 19)
				return strtod(tok, end);
			m = m * 10 + (uint64_t)(*p - '0');
			frac += point;
		} else if (*p == '.' && !point) {
			point = 1;
		} else {
			break;
		}
	}
	if (*p != '\0' || digits == 0 || frac > 22 ||
	    m > ((uint64_t)1 << 53))
		return strtod(tok, end);
	v = (double)m / tens[frac];
	*end = (char *)p;
	return neg ? -v : v;
#else
	return strtod(tok, end);
#endif
}

/* Make the next scan_next return the current token again. */
void
scan_unget(scan_t *s)
{
	s->pushed = 1;
}

/*
 * Write the current token into buf (of size ERR_LEN or more) as a message
 * quotes it: between single quotes, shortened, and with unprintable bytes
 * shown as '?', so that a binary file cannot put garbage on the terminal.
 */
const char *
scan_quote(scan_t *s, char *buf)
{
	size_t i, n;

	if (s->at_eof)
		return strcpy(buf, "end of file");
	n = s->toklen > QUOTE_LEN ? QUOTE_LEN : s->toklen;
	buf[0] = '\'';
	for (i = 0; i < n; i++) {
		unsigned char c = (unsigned char)s->tok[i];

		buf[i + 1] = (c >= 32 && c < 127) ? (char)c : '?';
	}
	buf[n + 1] = '\0';
	if (s->toklen > QUOTE_LEN)
		strcat(buf, "...");
	strcat(buf, "'");
	return buf;
}

/* Record the message "fname:line: ..." as the scan's error; return -1. */
int
scan_error(scan_t *s, int line, const char *fmt, ...)
{
	char msg[ERR_LEN];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	if (s->err[0] == '\0')
		snprintf(s->err, sizeof(s->err), "%.200s:%d: %.300s", s->fname,
		    line, msg);
	return -1;
}
