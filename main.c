/*
 * main.c - the ray command: read a scene, print its model, render it,
 * write the picture.  Only wiring: the work is in the modules.
 *
 *   ray [-s] [-q floor255|round255|trunc256] [-a N] [-I dir]
 *       [scene.txt [image.ppm]]
 *
 * Without file names it reads the scene from standard input and writes the
 * image to standard output, as the 2009 labs did.  An image name ending in
 * .png gives a PNG (png.c), any other a PPM.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

static const char usage[] =
    "usage: ray [-s] [-q floor255|round255|trunc256] [-a N] [-I dir] "
    "[scene.txt [image.ppm]]\n"
    "  Renders scene.txt (or standard input) into image.ppm (or standard\n"
    "  output) and prints the scene's model on standard error.\n"
    "  An image name ending in .png gives a PNG, any other a binary PPM.\n"
    "  -s      silent: do not print the model\n"
    "  -q RULE quantisation: floor255 (default), round255 or trunc256\n"
    "  -a N    anti-aliasing: N jittered samples per pixel (1 to 1024)\n"
    "  -I DIR  look for texture files not found by their path in DIR\n"
    "  -h      print this help\n";

/* The command line, as main understands it. */
struct args {
	const char *dirs[MAX_INCLUDES + 2];	/* the scene's folder, then -I */
	int ndirs;
	int silent;
	render_opts_t opts;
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

/* Parse argv into *a; returns 0, 1 on an error (message printed), 2 for -h. */
static int
parse_args(int argc, char **argv, struct args *a)
{
	char msg[ERR_LEN], *end;
	int i, files = 0;

	memset(a, 0, sizeof(*a));
	a->opts.samples = 1;
	for (i = 1; i < argc; i++) {
		const char *arg = argv[i];

		if (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0)
			return 2;
		if (strcmp(arg, "-s") == 0) {
			a->silent = 1;
		} else if (strcmp(arg, "-I") == 0) {
			if (i + 1 >= argc || a->ndirs >= MAX_INCLUDES) {
				snprintf(msg, sizeof(msg), "-I needs a folder "
				    "(at most %d of them)", MAX_INCLUDES);
				return fail(msg);
			}
			a->dirs[1 + a->ndirs++] = argv[++i];
		} else if (strcmp(arg, "-q") == 0 || strcmp(arg, "-a") == 0) {
			if (i + 1 >= argc) {
				snprintf(msg, sizeof(msg), "option %s needs a "
				    "value", arg);
				fail(msg);
				fputs(usage, stderr);
				return 1;
			}
			if (arg[1] == 'q' && parse_quant(argv[++i],
			    &a->opts.quant) < 0) {
				snprintf(msg, sizeof(msg), "unknown quantisation "
				    "'%.40s' (expected floor255, round255 or "
				    "trunc256)", argv[i]);
				return fail(msg);
			}
			if (arg[1] == 'a') {
				long n = strtol(argv[++i], &end, 10);

				if (*end != '\0' || end == argv[i] || n < 1 ||
				    n > MAX_SAMPLES) {
					snprintf(msg, sizeof(msg), "-a needs a "
					    "number of samples from 1 to %d, "
					    "found '%.40s'", MAX_SAMPLES, argv[i]);
					return fail(msg);
				}
				a->opts.samples = (int)n;
			}
		} else if (arg[0] == '-' && arg[1] != '\0') {
			snprintf(msg, sizeof(msg), "unknown option '%.40s'", arg);
			fail(msg);
			fputs(usage, stderr);
			return 1;
		} else if (files == 0) {
			a->scene = arg;
			files++;
		} else if (files == 1) {
			a->image = arg;
			files++;
		} else {
			fail("too many file names");
			fputs(usage, stderr);
			return 1;
		}
	}
	if (a->scene && strcmp(a->scene, "-") == 0)
		a->scene = NULL;
	if (a->image && strcmp(a->image, "-") == 0)
		a->image = NULL;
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
	char err[ERR_LEN], dir[PATH_LEN + 1], *text = NULL;
	struct args a;
	model_t *m = NULL;
	size_t len;
	int rc = 1;

	switch (parse_args(argc, argv, &a)) {
	case 1:
		return 1;
	case 2:
		fputs(usage, stdout);
		return fclose(stdout) == 0 ? 0 : 1;
	}
	if (model_read_file(a.scene, &text, &len, err) < 0) {
		fail(err);
		goto done;
	}
	folder_of(a.scene, dir);
	a.dirs[0] = dir;
	m = model_load(a.scene ? a.scene : "stdin", a.dirs, text, len, err);
	if (m == NULL) {
		fail(err);
		goto done;
	}
	if (!a.silent)
		model_dump(stderr, m);
	if (make_image(m, &a.opts) < 0) {
		fail("out of memory for the image");
		goto done;
	}
	if (image_write(m->cam, a.image, err) < 0) {
		fail(err);
		goto done;
	}
	rc = 0;
done:
	model_free(m);
	free(text);
	if (fclose(stdout) != 0 && rc == 0)
		rc = fail("cannot write to standard output");
	return rc;
}
