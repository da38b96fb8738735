/*
 * threads/progress.c - the progress of a long render, on one line of standard
 * error updated in place: the percentage, the rows, the time spent and the
 * time left.  Only when the caller says standard error is a terminal; the
 * line appears once the render has run a second, changes at most four
 * times a second and is cleared at the end.
 */
#define _POSIX_C_SOURCE 200809L	/* clock_gettime, write */

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "ray.h"
#include "rayhdrs.h"

/* The first line after this many seconds, then at most one per PROGRESS_EVERY. */
#define PROGRESS_AFTER	1.0
#define PROGRESS_EVERY	0.25

/* The longest line, and what clears it: a return, blanks (a signal's handler writes them). */
#define LINE_MAX_LEN	160
static const char blanks[LINE_MAX_LEN + 4] = "\r"
    "                                                                "
    "                                                                "
    "                                 ";
/* The length of the line on the terminal now (0: none), for the handler. */
static volatile sig_atomic_t shown_now;

/* Seconds on a clock that only goes forward. */
static double
now(void)
{
	struct timespec ts;

	if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0)
		return 0;
	return (double)ts.tv_sec + ts.tv_nsec / 1e9;
}

/* A length of time, short: "4.2 s", "3 min 05 s", "2 h 10 min". */
static void
duration(char *buf, size_t size, double s)
{
	long whole = (long)s;

	if (s < 60)
		snprintf(buf, size, "%.1f s", s);
	else if (whole < 3600)
		snprintf(buf, size, "%ld min %02ld s", whole / 60, whole % 60);
	else
		snprintf(buf, size, "%ld h %02ld min", whole / 3600,
		    whole / 60 % 60);
}

/* Begin a render of total rows; on: standard error is a terminal. */
void
progress_start(progress_t *p, int on, int total)
{
	memset(p, 0, sizeof(*p));
	p->on = on;
	p->total = total;
	if (on)
		p->start = now();
	p->last = -PROGRESS_EVERY;
}

/* done rows of the total are finished: say so, when it is time to. */
void
progress_update(progress_t *p, int done)
{
	char line[LINE_MAX_LEN], spent[32], left[32] = "";
	double t;
	int n;

	if (!p->on)
		return;
	t = now() - p->start;
	if (t < PROGRESS_AFTER || t - p->last < PROGRESS_EVERY)
		return;
	p->last = t;
	duration(spent, sizeof(spent), t);
	if (done > 0)
		duration(left, sizeof(left), t * (p->total - done) / done);
	n = snprintf(line, sizeof(line), "\rray: %3d%% done, %d of %d rows, "
	    "%s so far, %s%s", (int)(100.0 * done / p->total), done, p->total,
	    spent, done > 0 ? left : "the time left is not known yet",
	    done > 0 ? " left" : "");
	if (n < 0 || (size_t)n >= sizeof(line))
		return;
	/* Blank out what a longer line before left. */
	if (n - 1 < p->shown)
		snprintf(line + n, sizeof(line) - (size_t)n, "%*s",
		    p->shown - (n - 1), "");
	else
		p->shown = n - 1;
	shown_now = p->shown;	/* before: a signal may come as it is printed */
	fputs(line, stderr);
	fflush(stderr);
}

/* The render is over: clear the line, if one was printed. */
void
progress_end(progress_t *p)
{
	if (!p->on || p->shown == 0)
		return;
	fprintf(stderr, "\r%*s\r", p->shown, "");
	fflush(stderr);
	p->shown = 0;
	shown_now = 0;
}

/*
 * A signal ends ray: clear the progress line, if one is shown, and the
 * "^C" the terminal echoed after it.  Async-signal-safe: write(2) of
 * the blanks prepared above.
 */
void
progress_signal_clear(void)
{
	int n = shown_now + 2;
	ssize_t r;

	if (shown_now <= 0 || n > LINE_MAX_LEN)
		return;
	r = write(STDERR_FILENO, blanks, (size_t)n + 1);
	if (r > 0)
		r = write(STDERR_FILENO, "\r", 1);
	(void)r;	/* nothing to be done about a terminal gone */
}
