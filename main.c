/*
 * main.c - the ray command: read a scene, print its model, render it,
 * write the picture.  Only wiring: the work is in the modules.
 *
 *   ray [-lsV] [-q floor255|round255|trunc256] [-a N] [-t N] [-I dir]
 *       [-M MiB] [scene.txt [image.ppm]]
 *   ray -p X,Y [-P] [options] [scene.txt]
 *
 * Without file names it reads the scene from standard input and writes the
 * image to standard output, as the 2009 labs did.  An image name ending in
 * .png gives a PNG (png.c), any other a PPM.  -p traces one pixel instead,
 * on standard output (pixtrace.c).
 */
#define _POSIX_C_SOURCE 200809L	/* sysconf, isatty */

#include <float.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ray.h"
#include "rayhdrs.h"

static const char usage[] =
    "usage: ray [-lsV] [-q floor255|round255|trunc256] [-a N] [-t N] "
    "[-I dir]\n"
    "           [-M MiB] [scene.txt [image.ppm]]\n"
    "       ray -p X,Y [-P] [options] [scene.txt]\n"
    "  Renders scene.txt (or standard input) into image.ppm (or standard\n"
    "  output) and prints the scene's model on standard error.\n"
    "  An image name ending in .png gives a PNG, any other a binary PPM.\n"
    "  -s      silent: do not print the model\n"
    "  -q RULE quantisation: floor255 (default), round255 or trunc256\n"
    "  -a N    anti-aliasing: N jittered samples per pixel (1 to 1024)\n"
    "  -t N    render with N threads (default: one per online processor)\n"
    "  -l      the course's linear scan over the objects, one thread\n"
    "  -I DIR  look for texture files not found by their path in DIR\n"
    "  -M MiB  refuse a scene file larger than MiB MiB (default 4096)\n"
    "  -p X,Y  render nothing: print the rays of pixel X,Y (y = 0 at the\n"
    "          bottom) on standard output; no image file may be named\n"
    "  -P      with -p: print every number in full (%.17g)\n"
    "  -V      print the version and the arithmetic of this build\n"
    "  -h      print this help\n";

/* What -V says of the arithmetic (docs/arithmetic.md). */
#if FLT_EVAL_METHOD == 2
static const char arithmetic[] = "x87 extended precision, rounded to double "
    "where stored (the reference machine's)";
#else
static const char arithmetic[] = "double (not the reference machine's x87: "
    "a few knife-edge pixels differ)";
#endif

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
};

/* Print a message in the program's form and return the failure status. */
static int
fail(const char *msg)
{
	fprintf(stderr, "ray: %s\n", msg);
	return 1;
}

/* Print a message and the usage; return the failure status. */
static int
fail_usage(const char *msg)
{
	fail(msg);
	fputs(usage, stderr);
	return 1;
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
		    "a folder" : opt == 'q' ? "a rule" : opt == 'p' ?
		    "a pixel X,Y" : "a number");
		return fail_usage(msg);
	}
	switch (opt) {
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
	int i, files = 0;

	memset(a, 0, sizeof(*a));
	a->opts.samples = 1;
	a->opts.threads = 0;
	a->mib = SCENE_MIB;
	for (i = 1; i < argc; i++) {
		const char *arg = argv[i];

		if (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0)
			return 2;
		if (strcmp(arg, "-V") == 0 || strcmp(arg, "--version") == 0)
			return 3;
		if (strcmp(arg, "-s") == 0) {
			a->silent = 1;
		} else if (strcmp(arg, "-l") == 0) {
			a->linear = 1;
		} else if (strcmp(arg, "-P") == 0) {
			a->full = 1;
		} else if (strcmp(arg, "-q") == 0 || strcmp(arg, "-a") == 0 ||
		    strcmp(arg, "-t") == 0 || strcmp(arg, "-I") == 0 ||
		    strcmp(arg, "-p") == 0 || strcmp(arg, "-M") == 0) {
			if (parse_value(a, arg[1], i + 1 < argc ? argv[i + 1] :
			    NULL) != 0)
				return 1;
			i++;
		} else if (arg[0] == '-' && arg[1] != '\0') {
			snprintf(msg, sizeof(msg), "unknown option '%.40s'", arg);
			return fail_usage(msg);
		} else if (files < 2) {
			*(files++ == 0 ? &a->scene : &a->image) = arg;
		} else {
			return fail_usage("too many file names");
		}
	}
	if (a->full && !a->trace)
		return fail_usage("-P goes with -p: it is how a pixel's trace "
		    "prints its numbers");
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
		model_dump(stderr, m);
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

int
main(int argc, char **argv)
{
	char err[ERR_LEN], dir[PATH_LEN + 1];
	struct args a;
	model_t *m = NULL;
	crew_t *crew = NULL;
	int rc = 1;

	switch (parse_args(argc, argv, &a)) {
	case 1:
		return 1;
	case 2:
		fputs(usage, stdout);
		return fclose(stdout) == 0 ? 0 : 1;
	case 3:
		printf("ray %s\narithmetic: %s\n", RAY_VERSION, arithmetic);
		return fclose(stdout) == 0 ? 0 : 1;
	}
	if (!a.trace && image_check_terminal(a.image, err) < 0) {
		fail(err);
		goto done;
	}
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
	m = model_load_file(a.scene, a.scene ? a.scene : "stdin", a.dirs,
	    a.mib, err);
	if (m == NULL) {
		fail(err);
		goto done;
	}
	m->linear = a.linear;
	if (image_check_inputs(a.image, a.scene, m, err) < 0) {
		fail(err);
		goto done;
	}
	if (a.trace) {
		rc = trace_pixel(&a, m);
		goto done;
	}
	if (!a.silent)
		model_dump(stderr, m);
	a.opts.progress = isatty(STDERR_FILENO);
	if (make_image(m, &a.opts, crew) < 0) {
		fail("out of memory for the image");
		goto done;
	}
	if (image_write(m->cam, a.image, err) < 0) {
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
