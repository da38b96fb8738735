/*
 * main.c - the ray command: read a scene, print its model, render it,
 * write the picture.  Only wiring: the work is in the modules.
 *
 *   ray [-lsV] [-q floor255|round255|trunc256] [-a N] [-t N] [-I dir]
 *       [-M MiB] [-A x87|double] [scene.txt [image.ppm|image.png]]
 *   ray -p X,Y [-P] [options] [scene.txt]
 *
 * Options by getopt's conventions (cmd/opts.c), and --help, --version.
 * Without file names it reads the scene from standard input and writes the
 * image to standard output, as the 2009 labs did.  An image name ending in
 * .png gives a PNG (png.c); .ppm, .pnm or none a PPM; any other is refused
 * before the scene is read, as is an output that cannot be written.  -p
 * traces one pixel instead, on standard output (pixtrace.c).  A signal
 * that ends a render removes the temporary file of the image.  -A picks
 * the arithmetic: a build of the x87 one holds the double one too, a
 * second copy of the renderer whose main is ray_double_main (the
 * makefile's twin, docs/arithmetic.md).
 */
#define _POSIX_C_SOURCE 200809L	/* sysconf, isatty, sigaction, dup, fdopen */

#include <float.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ray.h"
#include "rayhdrs.h"

/* The first lines of the usage: plain ray on a terminal shows them. */
#define USAGE_SHORT \
    "usage: ray [-lsV] [-q floor255|round255|trunc256] [-a N] [-t N] " \
    "[-I dir]\n" \
    "           [-M MiB] [-A x87|double] [-k mask.pgm|mask.png]\n" \
    "           [scene.txt [image.ppm|image.png]]\n" \
    "       ray -p X,Y [-P] [options] [scene.txt]\n"

/* What a mistake on the command line ends with. */
static const char try_help[] = "Try 'ray -h' for more.\n";

static const char usage[] = USAGE_SHORT
    "  Renders scene.txt (or standard input) into image.ppm (or standard\n"
    "  output) and prints the scene's model on standard error.\n"
    "  An image name ending in .png gives a PNG; one ending in .ppm or\n"
    "  .pnm, or without an extension, a binary PPM; any other is refused.\n"
    "  -s      silent: do not print the model\n"
    "  -q RULE quantisation: floor255 (default), round255 or trunc256\n"
    "  -a N    anti-aliasing: N jittered samples per pixel (1 to 1024)\n"
    "  -t N    render with N threads (default: one per online processor)\n"
    "  -l      the course's linear scan over the objects, one thread\n"
    "  -I DIR  look for texture files not found by their path in DIR\n"
    "  -M MiB  refuse a scene file larger than MiB MiB (default 4096)\n"
    "  -A NAME the arithmetic: x87 (the reference machine's) or double;\n"
    "          -V lists the ones this build has, its default first\n"
    "  -k MASK write beside the picture the mask of its knife edges, the\n"
    "          pixels a rounding could change: 255 there, 0 elsewhere\n"
    "          (a PGM, or a PNG for a name ending in .png)\n"
    "  -p X,Y  render nothing: print the rays of pixel X,Y (y = 0 at the\n"
    "          bottom) on standard output, and whether it is a knife edge\n"
    "          and why; no image file may be named\n"
    "  -P      with -p: print every number in full (%.17g)\n"
    "  -V, --version  print the version and the arithmetic of this build\n"
    "  -h, --help     print this help\n"
    "  Options may be grouped, a value written on or after its letter;\n"
    "  -- ends the options.\n";

/*
 * What -V says of the arithmetic (docs/arithmetic.md): the compiler's own
 * x87 evaluation of every expression, the course's expressions in ext_t as
 * long double (the x87's format), or ext_t as double.
 */
#if FLT_EVAL_METHOD == 2
static const char arithmetic[] = "x87 extended precision in every "
    "expression, rounded to double where stored (the reference machine's)";
#elif EXT_X87
static const char arithmetic[] = "x87 extended precision via long double "
    "(ext_t) in the course's expressions, rounded to double where stored "
    "(the reference machine's)";
#else
static const char arithmetic[] = "double (ext_t is double, not the reference "
    "machine's x87: a few knife-edge pixels differ)";
#endif

/*
 * The arithmetics of -A: the one this code computes in, and the ones the
 * program has, its default first.  RAY_TWIN: the program holds both, this
 * code (x87, main) and its twin (double, ray_double_main), compiled as
 * make ARITH=double compiles the renderer.
 */
#if FLT_EVAL_METHOD == 2 || EXT_X87
#define ARITH_HERE	"x87"
#else
#define ARITH_HERE	"double"
#endif
#ifdef RAY_TWIN
#define ARITHS		"x87 double (-A picks one; the first is the default)"
#define HAS_TWIN	1
int ray_double_main(int argc, char **argv);
#else
#define ARITHS		ARITH_HERE " (the only one)"
#define HAS_TWIN	0
#endif

/*
 * The knife edges (ray -k, ray -p) are made by a copy of this program's
 * renderer compiled with them (RAY_KNIFE, explain/knife.c), whose main is
 * ray_knife_main: the copy that makes the picture alone has none of their
 * work (docs/knife-edges.md).
 */
#ifndef RAY_KNIFE
int ray_knife_main(int argc, char **argv);
#endif

/* ray's options (opts_next): pick_arith and parse_args read them alike. */
static const char optspec[] = "lsPVhq:a:t:I:p:M:A:k:";

/* The command line, as main understands it. */
struct args {
	const char *dirs[MAX_INCLUDES + 2];	/* the scene's folder, then -I */
	int ndirs;
	int silent;
	int linear;
	int trace;		/* -p: trace one pixel */
	int full;		/* -P: with every digit */
	long px, py;		/* the pixel -p names */
	render_opts_t opts;
	long mib;		/* -M: the largest scene file, in MiB */
	const char *scene;
	const char *image;
	const char *mask;	/* -k: where the knife edges go */
};

/* Print a message in the program's form and return the failure status. */
static int
fail(const char *msg)
{
	fprintf(stderr, "ray: %s\n", msg);
	return 1;
}

/* Print a message and where to find the usage; return the failure status. */
static int
fail_usage(const char *msg)
{
	fail(msg);
	fputs(try_help, stderr);
	return 1;
}

/*
 * The arithmetic -A asks for, read from argv before the other options so
 * that the whole command line can go to the twin: the last -A counts, as
 * for every option, and each is checked.  0 for this code's arithmetic,
 * 1 for the twin's; -1 with a message for a name that is not one, or one
 * that this build lacks (before anything is read or written).
 */
static int
pick_arith(int argc, char **argv)
{
	char msg[ERR_LEN];
	const char *val, *want = ARITH_HERE;
	int opt;
	opts_t s;

	opts_start(&s, argc, argv);
	while (opts_next(&s, optspec, &opt, &val) != OPTS_END) {
		if (opt != 'A' || val == NULL)
			continue;
		if (strcmp(val, "x87") != 0 && strcmp(val, "double") != 0) {
			snprintf(msg, sizeof(msg), "unknown arithmetic '%.40s' "
			    "(expected x87 or double)", val);
			fail(msg);
			return -1;
		}
		if (!HAS_TWIN && strcmp(val, ARITH_HERE) != 0) {
			snprintf(msg, sizeof(msg), "-A %s: this build has no %s "
			    "arithmetic (ray -V lists the ones it has)", val, val);
			fail(msg);
			return -1;
		}
		want = val;
	}
	return strcmp(want, ARITH_HERE) != 0;
}

/* Parse the quantisation rule name into *q; -1 when unknown. */
static int
parse_quant(const char *name, quant_t *q)
{
	if (strcmp(name, "floor255") == 0)
		*q = QUANT_FLOOR255;
	else if (strcmp(name, "round255") == 0)
		*q = QUANT_ROUND255;
	else if (strcmp(name, "trunc256") == 0)
		*q = QUANT_TRUNC256;
	else
		return -1;
	return 0;
}

/* Parse the whole number text, from lo to hi, into *n; -1 when it is not one. */
static int
parse_count(const char *text, long lo, long hi, int *n)
{
	char *end;
	long v = strtol(text, &end, 10);

	if (end == text || *end != '\0' || v < lo || v > hi)
		return -1;
	*n = (int)v;
	return 0;
}

/* Does text begin with a whole number: a digit, or a sign and a digit? */
static int
whole_start(const char *text)
{
	if (*text == '-' || *text == '+')
		text++;
	return *text >= '0' && *text <= '9';
}

/* Parse -p's "X,Y" into a->px and a->py; -1 when it is not two whole numbers. */
static int
parse_pixel(struct args *a, const char *text)
{
	char *end;

	if (!whole_start(text))
		return -1;
	a->px = strtol(text, &end, 10);
	if (*end != ',' || !whole_start(end + 1))
		return -1;
	a->py = strtol(end + 1, &end, 10);
	if (*end != '\0' || a->px < -MAX_PIXELS || a->px > MAX_PIXELS ||
	    a->py < -MAX_PIXELS || a->py > MAX_PIXELS)
		return -1;
	a->trace = 1;
	return 0;
}

/* The number of online processors: -t's default. */
static int
online_processors(void)
{
	static int n;	/* asked once: the system reads a file for it */

	if (n == 0) {
		long got = sysconf(_SC_NPROCESSORS_ONLN);

		n = got < 1 ? 1 : got > MAX_THREADS ? MAX_THREADS : (int)got;
	}
	return n;
}

/* Parse the option opt, whose value is val (NULL at the end); 0 or 1 (error). */
static int
parse_value(struct args *a, char opt, const char *val)
{
	char msg[ERR_LEN];
	int n;

	if (val == NULL) {
		snprintf(msg, sizeof(msg), "-%c needs %s", opt, opt == 'I' ?
		    "a folder" : opt == 'q' ? "a rule" : opt == 'k' ?
		    "a file name for the mask" : opt == 'p' ?
		    "a pixel X,Y" : opt == 'A' ? "an arithmetic, x87 or double" :
		    "a number");
		return fail_usage(msg);
	}
	switch (opt) {
	case 'k':
		a->mask = val;
		return 0;
	case 'p':
		if (parse_pixel(a, val) == 0)
			return 0;
		snprintf(msg, sizeof(msg), "-p needs a pixel X,Y: two whole "
		    "numbers and a comma, found '%.40s'", val);
		return fail(msg);
	case 'q':
		if (parse_quant(val, &a->opts.quant) == 0)
			return 0;
		snprintf(msg, sizeof(msg), "unknown quantisation '%.40s' "
		    "(expected floor255, round255 or trunc256)", val);
		return fail(msg);
	case 'a':
		if (parse_count(val, 1, MAX_SAMPLES, &a->opts.samples) == 0)
			return 0;
		snprintf(msg, sizeof(msg), "-a needs a number of samples from "
		    "1 to %d, found '%.40s'", MAX_SAMPLES, val);
		return fail(msg);
	case 'M':
		if (parse_count(val, 1, 1L << 20, &n) == 0) {
			a->mib = n;
			return 0;
		}
		snprintf(msg, sizeof(msg), "-M needs a size in MiB from 1 to "
		    "%ld, found '%.40s'", 1L << 20, val);
		return fail(msg);
	case 't':
		if (parse_count(val, 1, MAX_THREADS, &a->opts.threads) == 0)
			return 0;
		snprintf(msg, sizeof(msg), "-t needs a number of threads from "
		    "1 to %d, found '%.40s'", MAX_THREADS, val);
		return fail(msg);
	default:
		if (a->ndirs < MAX_INCLUDES) {
			a->dirs[1 + a->ndirs++] = val;
			return 0;
		}
		snprintf(msg, sizeof(msg), "at most %d -I folders", MAX_INCLUDES);
		return fail(msg);
	}
}

/* Parse argv into *a; returns 0, 1 on an error (message printed), 2 for -h, 3 for -V. */
static int
parse_args(int argc, char **argv, struct args *a)
{
	char msg[ERR_LEN];
	const char *val;
	int files = 0, opt;
	opts_t s;

	memset(a, 0, sizeof(*a));
	a->opts.samples = 1;
	a->opts.threads = 0;
	a->mib = SCENE_MIB;
	opts_start(&s, argc, argv);
	for (;;) {
		switch (opts_next(&s, optspec, &opt, &val)) {
		case OPTS_END:
			goto parsed;
		case OPTS_OPERAND:
			if (files >= 2)
				return fail_usage("too many file names");
			*(files++ == 0 ? &a->scene : &a->image) = val;
			break;
		case OPTS_LONG:
			if (strcmp(val, "help") == 0)
				return 2;
			if (strcmp(val, "version") == 0)
				return 3;
			snprintf(msg, sizeof(msg), "unknown option '--%.40s'", val);
			return fail_usage(msg);
		case OPTS_UNKNOWN:
			if (opt > ' ' && opt < 0x7f)
				snprintf(msg, sizeof(msg), "unknown option '-%c'",
				    opt);
			else	/* a control character, or a byte of UTF-8 */
				snprintf(msg, sizeof(msg), "unknown option "
				    "(the byte 0x%02x)", opt);
			return fail_usage(msg);
		case OPTS_MISSING:
			return parse_value(a, (char)opt, NULL);
		default:
			if (opt == 'h')
				return 2;
			if (opt == 'V')
				return 3;
			if (opt == 's')
				a->silent = 1;
			else if (opt == 'l')
				a->linear = 1;
			else if (opt == 'P')
				a->full = 1;
			else if (opt == 'A')
				;	/* read and checked by pick_arith */
			else if (parse_value(a, (char)opt, val) != 0)
				return 1;
		}
	}
parsed:
	if (a->full && !a->trace)
		return fail_usage("-P goes with -p: it is how a pixel's trace "
		    "prints its numbers");
	if (a->trace && a->mask)
		return fail_usage("-k writes a render's mask; -p tells a "
		    "pixel's knife edge in its trace without it");
	if (a->mask && strcmp(a->mask, "-") == 0)
		return fail_usage("-k needs a file name: the picture may go "
		    "to standard output, the mask may not");
	if (a->trace && a->image && strcmp(a->image, "-") != 0) {
		snprintf(msg, sizeof(msg), "-p prints a pixel's trace on "
		    "standard output and writes no image: drop '%.40s'",
		    a->image);
		return fail_usage(msg);
	}
	if (a->linear)
		a->opts.threads = 1;
	else if (a->opts.threads == 0)
		a->opts.threads = online_processors();
	if (a->scene && strcmp(a->scene, "-") == 0)
		a->scene = NULL;
	if (a->image && strcmp(a->image, "-") == 0)
		a->image = NULL;
	return 0;
}

/* The size of the model dump's buffer. */
#define DUMP_BUFFER	65536

/*
 * Print the model on standard error, as the course's programs do, through
 * a buffer of its own: standard error is unbuffered, and a scene of a
 * million objects would be some five million writes, seconds of them.
 * Written whole before anything else goes there.  Without a second handle
 * on it (standard error closed, say), unbuffered as before; a log that
 * cannot be written does not stop the picture.
 */
static void
dump_model(model_t *m)
{
	static char buf[DUMP_BUFFER];
	int fd = dup(STDERR_FILENO);
	FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;

	if (f == NULL || setvbuf(f, buf, _IOFBF, sizeof(buf)) != 0) {
		if (f)
			fclose(f);
		else if (fd >= 0)
			close(fd);
		model_dump(stderr, m);
		return;
	}
	model_dump(f, m);
	(void)fclose(f);
}

/*
 * Trace the pixel that a names (-p) on standard output; 0, or 1 with a
 * message when the pixel lies outside the picture.
 */
static int
trace_pixel(struct args *a, model_t *m)
{
	char msg[ERR_LEN];
	int w = m->cam->pixel_dim[0], h = m->cam->pixel_dim[1], rc;

	if (a->px < 0 || a->px >= w || a->py < 0 || a->py >= h) {
		snprintf(msg, sizeof(msg), "pixel %ld,%ld is outside the picture "
		    "of %d x %d pixels (x 0 to %d, y 0 to %d, 0 at the bottom)",
		    a->px, a->py, w, h, w - 1, h - 1);
		return fail(msg);
	}
	if (!a->silent)
		dump_model(m);
	if (camera_screen_tables(m->cam) < 0)
		return fail("out of memory");
	rc = image_trace_pixel(m, (int)a->px, (int)a->py, &a->opts, a->full,
	    a->scene, stdout);
	if (rc == -2)
		return fail("out of memory");
	if (rc < 0)
		return fail("cannot write to standard output");
	return 0;
}

/* The folder of path into dir (PATH_LEN + 1 bytes): "." when it has none. */
static void
folder_of(const char *path, char *dir)
{
	const char *slash = path ? strrchr(path, '/') : NULL;

	if (slash == NULL)
		strcpy(dir, ".");
	else if (slash == path)
		strcpy(dir, "/");
	else
		snprintf(dir, PATH_LEN + 1, "%.*s", (int)(slash - path), path);
}

/*
 * SIGINT, SIGTERM or SIGHUP: remove the temporary file of the picture
 * being written and clear the progress line, then die of the signal as if
 * there were no handler.  Only async-signal-safe calls: both helpers use
 * unlink and write on what was prepared before.  The signal is blocked
 * while its handler runs, so the raise takes effect when it returns.
 */
static void
on_signal(int sig)
{
	image_signal_cleanup();
	progress_signal_clear();
	signal(sig, SIG_DFL);
	raise(sig);
}

/* Install on_signal for the signals that end a render from outside. */
static void
catch_signals(void)
{
	static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
	struct sigaction sa;
	size_t i;

	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	for (i = 0; i < sizeof(sigs) / sizeof(sigs[0]); i++) {
		struct sigaction old;

		/* A signal ignored by whoever started ray (nohup) stays so. */
		if (sigaction(sigs[i], NULL, &old) == 0 &&
		    old.sa_handler != SIG_IGN)
			sigaction(sigs[i], &sa, NULL);
	}
}

/*
 * Check what can be checked of the command line before the scene is read:
 * that the output can be written, that standard output is no terminal
 * when it gets the picture; plain ray on a terminal gets the usage, and a
 * scene read from a terminal is announced.  0, or 1 with a message.
 */
static int
check_before(const struct args *a)
{
	char err[ERR_LEN];

	if (a->trace)
		goto announce;
	if (a->scene == NULL && a->image == NULL && isatty(STDIN_FILENO) &&
	    isatty(STDOUT_FILENO)) {
		fputs(USAGE_SHORT, stderr);
		fputs(try_help, stderr);
		return 1;
	}
	/* The scene before the name: "is the scene itself" says more than ".txt". */
	if (image_check_terminal(a->image, err) < 0 ||
	    image_check_scene(a->image, a->scene, err) < 0 ||
	    image_check_output(a->image, err) < 0)
		return fail(err);
	if (a->mask && (image_check_scene(a->mask, a->scene, err) < 0 ||
	    image_check_mask(a->mask, err) < 0))
		return fail(err);
	if (a->mask && a->image && strcmp(a->mask, a->image) == 0)
		return fail("-k names the picture's own file: the mask needs "
		    "a name of its own");
announce:
	if (a->scene == NULL && isatty(STDIN_FILENO))
		fputs("ray: reading the scene from standard input (end it with "
		    "Ctrl-D)\n", stderr);
	return 0;
}

int
main(int argc, char **argv)
{
	char err[ERR_LEN], dir[PATH_LEN + 1];
	struct args a;
	model_t *m = NULL;
	crew_t *crew = NULL;
	int rc = 1;

	switch (pick_arith(argc, argv)) {
	case -1:
		return 1;
#if defined(RAY_TWIN) && EXT_X87
	case 1:
		return ray_double_main(argc, argv);
#endif
	}
	switch (parse_args(argc, argv, &a)) {
	case 1:
		return 1;
	case 2:
		fputs(usage, stdout);
		return fclose(stdout) == 0 ? 0 : 1;
	case 3:
		printf("ray %s\narithmetic: %s\narithmetics: %s\n", RAY_VERSION,
		    arithmetic, ARITHS);
		return fclose(stdout) == 0 ? 0 : 1;
	}
#ifndef RAY_KNIFE
	if (a.mask || a.trace)
		return ray_knife_main(argc, argv);
#endif
	if (check_before(&a) != 0)
		goto done;
	catch_signals();
	/*
	 * The crew starts now, so that its warmers keep the processors awake
	 * while the scene loads (crew.c), when each thread has a processor of
	 * its own.
	 */
	if (!a.trace)
		crew = crew_start(a.opts.threads, a.opts.threads <=
		    online_processors());
	folder_of(a.scene, dir);
	a.dirs[0] = dir;
	/* The knife edges' bounds read the hierarchy's box, even under -l. */
	m = model_load_file(a.scene, a.scene ? a.scene : "stdin", a.dirs,
	    a.mib, a.linear && !knife_on, crew, err);
	if (m == NULL) {
		fail(err);
		goto done;
	}
	m->linear = a.linear;
	if (image_check_inputs(a.image, a.scene, m, err) < 0 ||
	    (a.mask && image_check_inputs(a.mask, a.scene, m, err) < 0)) {
		fail(err);
		goto done;
	}
	if (a.trace) {
		rc = trace_pixel(&a, m);
		goto done;
	}
	if (!a.silent)
		dump_model(m);
	a.opts.progress = isatty(STDERR_FILENO);
	if ((a.mask && camera_alloc_mask(m->cam) < 0) ||
	    make_image(m, &a.opts, crew) < 0) {
		fail("out of memory for the image");
		goto done;
	}
	/* Alone from now on: image_write blocks the signals in this thread. */
	crew_stop(crew);
	crew = NULL;
	if (image_write(m->cam, a.image, err) < 0 ||
	    (a.mask && image_write_mask(m->cam, a.mask, err) < 0)) {
		fail(err);
		goto done;
	}
	rc = 0;
done:
	crew_stop(crew);
	model_free(m);
	if (fclose(stdout) != 0 && rc == 0)
		rc = fail("cannot write to standard output");
	return rc;
}
