/*
 * image.c - making the picture: one or more rays per pixel, the quantised
 * pixels into the camera's pixel map, and the map into a file, but never
 * into a terminal or over one of the files the scene was read from.
 */
#define _POSIX_C_SOURCE 200809L	/* mkstemp, fchmod, umask, isatty, access */

#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "vector.h"

/* The cache line, as far as two threads' writes must stay apart (with room). */
#define CACHE_LINE	128

/*
 * The width of the square, centred on the pixel, that its samples are
 * jittered over, by sample count (docs/rules.md, "Anti-aliasing"): each
 * entry is pinned by an instructor's image; every other count has the
 * course code's width 1.  A table, not a formula: two images cannot tell
 * whether the width is a function of the count at all.
 */
static const struct jitter_width {
	int samples;
	double width;
} jitter_widths[] = {
	/*
	 * aademo12 (12 samples): 0 of 480 000 pixels off at 0.8; 5 and 3
	 * at 0.7998 and 0.8002, 116 at 0.79, 1028 at 0.9, 1962 at 1.
	 * aademo (16 samples) needs 1: 106 off at 0.99, 2013 at 0.8.
	 */
	{12, 0.8},
};

/* The jitter width of samples samples a pixel (1: the course code's). */
double
jitter_width(int samples)
{
	size_t i;

	for (i = 0; i < sizeof(jitter_widths) / sizeof(jitter_widths[0]); i++)
		if (jitter_widths[i].samples == samples)
			return jitter_widths[i].width;
	return 1;
}

/*
 * The colour of pixel (x, y) into *pix.  With samples > 1 the samples lie
 * at (x + w (u - 0.5), y + w (v - 0.5)), w the jitter width of the count,
 * u and v drawn from g in that order for each sample, and the pixel is
 * their sum times 1 / samples (docs/rules.md, "Anti-aliasing").  Width 1
 * is computed as x + u - 0.5, the course code's expression: the 16-sample
 * image pins its rounding.
 */
static void
pixel_colour(model_t *m, int x, int y, const render_opts_t *opts, rng_t *g,
    drgb_t *pix)
{
	camera_t *cam = m->cam;
	vec_t dir;
	double w;
	int i;

	vec_set(pix, 0, 0, 0);
	if (opts->samples <= 1) {
		camera_pixel_dir(cam, x, y, &dir);
		if (m->st.log)
			pixtrace_ray(m, 0, "camera", &cam->view_point, &dir, 0);
		ray_trace(m, &cam->view_point, &dir, pix, 0, NULL);
		return;
	}
	w = jitter_width(opts->samples);
	for (i = 0; i < opts->samples; i++) {
		double u = (ext_t)rng_next(g) / 2147483647.0;
		double v = (ext_t)rng_next(g) / 2147483647.0;
		double sx, sy;

		/* Stored as doubles, as camera_getdir's arguments are. */
		if (w == 1) {
			sx = (ext_t)x + u - 0.5;
			sy = (ext_t)y + v - 0.5;
		} else {
			sx = x + w * ((ext_t)u - 0.5);
			sy = y + w * ((ext_t)v - 0.5);
		}
		camera_getdir(cam, sx, sy, &dir);
		if (knife_on)
			knife_camera(m->st.knife);
		if (m->st.log)
			pixtrace_sample(m, i, opts->samples, sx, sy, &dir);
		ray_trace(m, &cam->view_point, &dir, pix, 0, NULL);
		if (m->st.log)
			pixtrace_sampled(m, i, pix);
	}
	vec_scale(1.0 / (ext_t)opts->samples, pix, pix);
}

/*
 * Trace pixel (x, y) of the model (inside the picture) with the options
 * opts, telling its rays on out (explain/pixtrace.c), and end with "pixel
 * X Y: R G B", the bytes the picture has there.  full: every number with
 * 17 digits.  The random generator is advanced to the pixel's place in the
 * serial order, two draws a sample, so that this costs one pixel, not a
 * render.  -1 when out cannot be written, -2 when out of memory.
 */
int
image_trace_pixel(model_t *m, int x, int y, const render_opts_t *opts,
    int full, const char *scene, FILE *out)
{
	drgb_t pix = {0, 0, 0};
	rng_t g;
	int rc;

	if (pixtrace_begin(m, x, y, opts, jitter_width(opts->samples), full,
	    scene, out) < 0)
		return -2;
	rng_seed(&g, 1);
	if (opts->samples > 1)
		rng_skip(&g, 2ULL * (unsigned long long)opts->samples *
		    ((unsigned long long)y * (unsigned long long)
		    m->cam->pixel_dim[0] + (unsigned long long)x));
	if (knife_begin(m) < 0) {
		pixtrace_end(m, x, y, opts, &pix);
		return -2;
	}
	knife_pixel(m->st.knife);
	pixel_colour(m, x, y, opts, &g, &pix);
	if (opts->samples > 1)
		m->st.knife->epix /= opts->samples;
	knife_quantise(m->st.knife, &pix, opts->quant);
	rc = pixtrace_end(m, x, y, opts, &pix);
	knife_end(m);
	return rc;
}

/*
 * The knife edge of pixel (x, y) whose colour is pix (explain/knife.c):
 * the error of the colour is that of the samples' sum, divided as the sum
 * is; the mask gets 255 where some decision lay within its error.
 */
static void
knife_pixel_end(model_t *m, int x, int y, const render_opts_t *opts,
    const drgb_t *pix)
{
	knife_t *k = m->st.knife;
	camera_t *cam = m->cam;

	if (opts->samples > 1)
		k->epix /= opts->samples;
	knife_quantise(k, pix, opts->quant);
	if (cam->mask)
		cam->mask[(size_t)(cam->pixel_dim[1] - 1 - y) *
		    (size_t)cam->pixel_dim[0] + (size_t)x] = k->marked ? 255 : 0;
}

/* Compute pixel (x, y) and store it (and its knife edge, with a mask). */
void
make_pixel(model_t *m, int x, int y, const render_opts_t *opts, rng_t *g)
{
	drgb_t pix;

	if (knife_on)
		knife_pixel(m->st.knife);
	pixel_colour(m, x, y, opts, g, &pix);
	camera_store_pixel(m->cam, x, y, &pix, opts->quant);
	if (knife_on)
		knife_pixel_end(m, x, y, opts, &pix);
}

/*
 * The state of one render: rows are handed out to the threads in turn, and
 * the threads count the rows they finish in one counter.
 */
struct render {
	model_t *m;
	const render_opts_t *opts;
	rng_t *rows;		/* the generator at the start of each row, or NULL */
	pthread_mutex_t lock;
	int next;		/* the next row to hand out */
	int done;		/* rows finished */
};

/*
 * Count finished (0 or 1) more rows done and hand out the next row, or -1
 * when all are taken; *done is the number of rows finished so far.
 */
static int
next_row(struct render *r, int finished, int *done)
{
	int y;

	pthread_mutex_lock(&r->lock);
	r->done += finished;
	*done = r->done;
	y = r->next < r->m->cam->pixel_dim[1] ? r->next++ : -1;
	pthread_mutex_unlock(&r->lock);
	return y;
}

/* A row's camera rays, made ahead of their traces (render_plain_row). */
struct row {
	vec_t *dirs;
	first_hit_t *hits;
};

/*
 * Render row y without anti-aliasing: the camera rays' directions first,
 * all of them (camera_row_dirs), then their first scans (ray_first_hits),
 * then each pixel as make_pixel would: the processor overlaps the work of
 * rays that do not depend on each other.
 */
static void
render_plain_row(model_t *m, int y, const render_opts_t *opts, struct row *row)
{
	camera_t *cam = m->cam;
	drgb_t pix;
	int x, w = cam->pixel_dim[0];

	camera_row_dirs(cam, y, row->dirs);
	ray_first_hits(m, &cam->view_point, row->dirs, w, row->hits);
	for (x = 0; x < w; x++) {
		vec_set(&pix, 0, 0, 0);
		ray_trace_first(m, &cam->view_point, &row->dirs[x], &pix,
		    &row->hits[x]);
		camera_store_pixel(cam, x, y, &pix, opts->quant);
	}
}

/*
 * Render rows until none is left, with the tracer m (the model or a copy);
 * the calling thread reports the progress (prog), the others pass NULL.
 * A row's camera rays are made ahead when row has room for them.
 */
static void
render_rows(struct render *r, model_t *m, struct row *row, progress_t *prog)
{
	rng_t g;
	int x, y, finished = 0, done;

	memset(&g, 0, sizeof(g));
	while ((y = next_row(r, finished, &done)) >= 0) {
		if (prog)
			progress_update(prog, done);
		if (r->rows)
			g = r->rows[y];
		if (row->dirs && row->hits)
			render_plain_row(m, y, r->opts, row);
		else
			for (x = 0; x < m->cam->pixel_dim[0]; x++)
				make_pixel(m, x, y, r->opts, &g);
		finished = 1;
	}
}

/*
 * Room for a row's camera rays made ahead, without anti-aliasing (and a
 * pixel's trace, and outside ray -l); else, or when out of memory, none.
 * It is allocated here, not by the threads: a thread's first malloc
 * makes it an arena of its own, three system calls and some page faults.
 */
static void
row_alloc(const model_t *m, const render_opts_t *opts, struct row *row)
{
	size_t w = (size_t)m->cam->pixel_dim[0];

	row->dirs = NULL;
	row->hits = NULL;
	if (opts->samples > 1 || m->st.log != NULL || m->linear || knife_on)
		return;
	row->dirs = malloc(w * sizeof(*row->dirs));
	row->hits = malloc(w * sizeof(*row->hits));
}

/* Free a tracer made by tracer_copy (its objects and marks too); NULL is fine. */
static void
tracer_free(model_t *t)
{
	if (t == NULL)
		return;
	free(t->objv);
	free(t->st.mark);
	free(t);
}

/*
 * A block of at least size bytes that shares no cache line with another:
 * the threads write their tracers at every ray, and a line that two of
 * them write in turn moves between the cores at each write.  NULL when out
 * of memory.
 */
static void *
alloc_lines(size_t size)
{
	size_t rounded = (size + CACHE_LINE - 1) / CACHE_LINE * CACHE_LINE;
	void *p;

	if (posix_memalign(&p, CACHE_LINE, rounded ? rounded : CACHE_LINE) != 0)
		return NULL;
	return p;
}

/*
 * A tracer of its own for a thread: the model with a copy of the objects,
 * whose hit points the thread's rays change, and marks of its own, each
 * on cache lines of its own.
 */
static model_t *
tracer_copy(const model_t *m)
{
	model_t *t = alloc_lines(sizeof(*t));

	if (t == NULL)
		return NULL;
	*t = *m;
	memset(&t->st, 0, sizeof(t->st));
	t->objv = alloc_lines((size_t)m->nobj * sizeof(object_t));
	t->st.mark = alloc_lines(((size_t)m->nobj + 1) * sizeof(unsigned));
	if (t->objv == NULL || t->st.mark == NULL) {
		tracer_free(t);
		return NULL;
	}
	memset(t->st.mark, 0, ((size_t)m->nobj + 1) * sizeof(unsigned));
	if (m->nobj > 0)	/* m->objv is NULL in a scene of no objects */
		memcpy(t->objv, m->objv, (size_t)m->nobj * sizeof(object_t));
	return t;
}

/* What each thread of a render works with: the render, its tracers, rows. */
struct job {
	struct render *r;
	model_t **tracer;	/* per thread: the model, or a copy of it */
	struct row *row;	/* per thread */
	progress_t *prog;	/* the calling thread's (k = 0) */
};

/* A thread's part of a render (a crew job): rows, with its own tracer. */
static void
render_job(void *arg, int k)
{
	struct job *j = arg;

	knife_bind(j->tracer[k]);
	render_rows(j->r, j->tracer[k], &j->row[k], k == 0 ? j->prog : NULL);
}

/*
 * The generator's state at the start of every row, so that each pixel
 * gets the numbers of the serial order (bottom row first, left to right,
 * u then v for each sample), whichever thread renders it.
 */
static rng_t *
row_states(const camera_t *cam, int samples)
{
	rng_t *rows = malloc((size_t)cam->pixel_dim[1] * sizeof(*rows));
	rng_t g;
	long i, n = 2L * samples * cam->pixel_dim[0];
	int y;

	if (rows == NULL)
		return NULL;
	rng_seed(&g, 1);
	for (y = 0; y < cam->pixel_dim[1]; y++) {
		rows[y] = g;
		for (i = 0; i < n; i++)
			rng_next(&g);
	}
	return rows;
}

/*
 * Render the whole picture with the threads of the crew (NULL: this one
 * alone); -1 when out of memory.
 */
int
make_image(model_t *m, const render_opts_t *opts, crew_t *crew)
{
	struct render r;
	progress_t prog;
	struct job job;
	model_t *tracer[MAX_THREADS];
	struct row row[MAX_THREADS];
	int i, n = crew_size(crew), rc = 0;

	if (camera_alloc_pixmap(m->cam) < 0 || camera_screen_tables(m->cam) < 0)
		return -1;
	r.m = m;
	r.opts = opts;
	r.next = 0;
	r.done = 0;
	r.rows = NULL;
	if (opts->samples > 1 && (r.rows = row_states(m->cam, opts->samples)) == NULL)
		return -1;
	if (pthread_mutex_init(&r.lock, NULL) != 0) {
		free(r.rows);
		return -1;
	}
	/*
	 * This thread traces the model itself, the others copies: a million
	 * objects cost their size once more per copy.
	 */
	for (i = 0; i < n; i++) {
		tracer[i] = i > 0 ? tracer_copy(m) : m;
		if (tracer[i] == NULL || (knife_on && knife_begin(tracer[i]) < 0))
			rc = -1;
		row_alloc(m, opts, &row[i]);
	}
	if (rc == 0) {
		job.r = &r;
		job.tracer = tracer;
		job.row = row;
		job.prog = &prog;
		progress_start(&prog, opts->progress, m->cam->pixel_dim[1]);
		crew_run(crew, render_job, &job);
		progress_end(&prog);
	}
	for (i = 0; i < n; i++) {
		if (tracer[i])
			knife_end(tracer[i]);
		if (tracer[i] != m)
			tracer_free(tracer[i]);
		free(row[i].dirs);
		free(row[i].hits);
	}
	pthread_mutex_destroy(&r.lock);
	free(r.rows);
	return rc;
}

/*
 * Whether image_write writes the knife-edge mask (image_write_mask): a
 * grey PGM or PNG of cam->mask instead of the picture.
 */
static int out_mask;

/*
 * Write the picture to out, as a PNG if png is set, else as a PPM; name
 * names it in messages.  -1 with a message in err.
 */
static int
write_stream(camera_t *cam, FILE *out, int png, const char *name, char *err)
{
	int rc;

	if (!out_mask) {
		rc = png ? png_write(out, cam->pixmap, cam->pixel_dim[0],
		    cam->pixel_dim[1]) : camera_write_image(cam, out);
	} else {
		int w = cam->pixel_dim[0], h = cam->pixel_dim[1];
		size_t n = (size_t)w * (size_t)h;

		rc = png ? png_write_bytes(out, cam->mask, w, h, 1) :
		    fprintf(out, "P5 %d %d 255\n", w, h) < 0 ||
		    fwrite(cam->mask, 1, n, out) != n || fflush(out) != 0 ?
		    -1 : 0;
	}

	if (rc < 0) {
		snprintf(err, ERR_LEN, "cannot write the image to %.300s: %s",
		    name, strerror(errno));
		return -1;
	}
	return 0;
}

/* path between single quotes, in name (PATH_LEN + 3 bytes). */
static const char *
quoted(const char *path, char *name)
{
	snprintf(name, PATH_LEN + 3, "'%s'", path);
	return name;
}

/* Write the picture to a device, a pipe or anything else that is not a regular file. */
static int
write_direct(camera_t *cam, const char *path, char *err)
{
	FILE *out = fopen(path, "wb");
	char name[PATH_LEN + 3];
	int rc;

	if (out == NULL) {
		snprintf(err, ERR_LEN, "cannot open '%s': %s", path,
		    strerror(errno));
		return -1;
	}
	rc = write_stream(cam, out, png_name(path), quoted(path, name), err);
	if (fclose(out) != 0 && rc == 0) {
		snprintf(err, ERR_LEN, "cannot write the image to '%s': %s",
		    path, strerror(errno));
		rc = -1;
	}
	return rc;
}

/*
 * The temporary file being written, for the signal handler (main.c) to
 * remove: the name is complete before tmp_set says so, and both change
 * with the signals blocked (this is the only thread then).
 */
static char tmp_name[PATH_LEN + 32];
static volatile sig_atomic_t tmp_set;

/* Block (how SIG_BLOCK) or restore (SIG_SETMASK) the signals of main.c's handler. */
static void
block_signals(int how, sigset_t *old)
{
	sigset_t set;

	sigemptyset(&set);
	sigaddset(&set, SIGINT);
	sigaddset(&set, SIGTERM);
	sigaddset(&set, SIGHUP);
	pthread_sigmask(how, how == SIG_BLOCK ? &set : old,
	    how == SIG_BLOCK ? old : NULL);
}

/* A signal ends ray: remove the temporary file, if any (async-signal-safe). */
void
image_signal_cleanup(void)
{
	if (tmp_set)
		unlink(tmp_name);
}

/* Make the temporary file of template tmp and publish its name; its fd or -1. */
static int
tmp_create(char *tmp)
{
	sigset_t old;
	int fd;

	block_signals(SIG_BLOCK, &old);
	fd = mkstemp(tmp);
	if (fd >= 0) {
		memcpy(tmp_name, tmp, strlen(tmp) + 1);
		tmp_set = 1;
	}
	block_signals(SIG_SETMASK, &old);
	return fd;
}

/* Rename the temporary file tmp to path (or remove it: path NULL); rename's result. */
static int
tmp_finish(const char *tmp, const char *path)
{
	sigset_t old;
	int rc = 0, saved;

	block_signals(SIG_BLOCK, &old);
	if (path)
		rc = rename(tmp, path);
	saved = errno;
	if (path == NULL || rc != 0)
		unlink(tmp);
	tmp_set = 0;
	block_signals(SIG_SETMASK, &old);
	errno = saved;
	return rc;
}

/*
 * Write the picture to path atomically: into a temporary file in the same
 * folder, renamed over path only once complete, so that an existing image
 * is never left half-written.  A NULL path is standard output.  A name
 * ending in .png gets a PNG, any other a PPM.
 */
int
image_write(camera_t *cam, const char *path, char *err)
{
	char tmp[PATH_LEN + 32], name[PATH_LEN + 3];
	const char *slash;
	struct stat st;
	mode_t mask;
	int fd, exists;
	FILE *out;

	if (path == NULL)
		return write_stream(cam, stdout, 0, "standard output", err);
	if (strlen(path) > PATH_LEN) {
		snprintf(err, ERR_LEN, "the output name is longer than %d "
		    "characters", PATH_LEN);
		return -1;
	}
	exists = stat(path, &st) == 0;
	if (exists && !S_ISREG(st.st_mode))
		return write_direct(cam, path, err);
	slash = strrchr(path, '/');
	if (slash)
		snprintf(tmp, sizeof(tmp), "%.*s/.ray-XXXXXX",
		    (int)(slash - path), path);
	else
		snprintf(tmp, sizeof(tmp), ".ray-XXXXXX");
	fd = tmp_create(tmp);
	if (fd < 0) {
		snprintf(err, ERR_LEN, "cannot write '%s': %s", path,
		    strerror(errno));
		return -1;
	}
	mask = umask(0);
	umask(mask);
	fchmod(fd, exists ? (st.st_mode & 07777) : (0666 & ~mask));
	out = fdopen(fd, "wb");
	if (out == NULL) {
		snprintf(err, ERR_LEN, "cannot write '%s': %s", path,
		    strerror(errno));
		close(fd);
		goto fail;
	}
	if (write_stream(cam, out, png_name(path), quoted(path, name),
	    err) < 0) {
		fclose(out);
		goto fail;
	}
	if (fclose(out) != 0) {
		snprintf(err, ERR_LEN, "cannot write the image to '%s': %s",
		    path, strerror(errno));
		goto fail;
	}
	if (tmp_finish(tmp, path) != 0) {
		snprintf(err, ERR_LEN, "cannot write '%s': %s", path,
		    strerror(errno));
		return -1;
	}
	return 0;
fail:
	tmp_finish(tmp, NULL);
	return -1;
}

/*
 * Write the knife-edge mask (cam->mask: 255 a knife edge, 0 not) to path
 * as image_write writes the picture: a grey PNG for a name ending in
 * .png, else a binary PGM; atomically.  -1 with a message in err.
 */
int
image_write_mask(camera_t *cam, const char *path, char *err)
{
	int rc;

	out_mask = 1;
	rc = image_write(cam, path, err);
	out_mask = 0;
	return rc;
}

/* image_check_output for the mask's name (image_write_mask). */
int
image_check_mask(const char *path, char *err)
{
	int rc;

	out_mask = 1;
	rc = image_check_output(path, err);
	out_mask = 0;
	return rc;
}

/*
 * The kind of picture a name asks for: 1 PNG (.png), 0 PPM (.ppm, .pnm or
 * no extension; a mask's .pgm, .pnm or none), -1 any other extension (.jpg: refused, rather than a PPM
 * named .jpg).  In any case; a leading dot is no extension.
 */
static int
image_kind(const char *path)
{
	const char *base = strrchr(path, '/'), *dot;

	base = base ? base + 1 : path;
	dot = strrchr(base, '.');
	if (dot == NULL || dot == base)
		return 0;
	if (png_name(path))
		return 1;
	if (strlen(dot) == 4 && (dot[1] == 'p' || dot[1] == 'P') &&
	    (dot[3] == 'm' || dot[3] == 'M') && strchr(out_mask ? "gGnN" :
	    "pPnN", dot[2]))
		return 0;
	return -1;
}

/*
 * Check, before the scene is read, that the picture can be written to
 * path (NULL: standard output, checked later): a name of a known kind
 * (image_kind), not a folder, in a folder that exists and may be written
 * (the temporary file goes there).  A device or a pipe is only opened when
 * written.  -1 with a message in err.
 */
int
image_check_output(const char *path, char *err)
{
	char dir[PATH_LEN + 1];
	const char *slash;
	struct stat st;

	if (path == NULL)
		return 0;
	if (strlen(path) > PATH_LEN) {
		snprintf(err, ERR_LEN, "the output name is longer than %d "
		    "characters", PATH_LEN);
		return -1;
	}
	if (stat(path, &st) == 0) {
		if (S_ISDIR(st.st_mode)) {
			snprintf(err, ERR_LEN, "cannot write '%s': %s", path,
			    strerror(EISDIR));
			return -1;
		}
		if (!S_ISREG(st.st_mode))
			return 0;
	} else if (errno != ENOENT) {
		snprintf(err, ERR_LEN, "cannot write '%s': %s", path,
		    strerror(errno));
		return -1;
	}
	if (image_kind(path) < 0) {
		snprintf(err, ERR_LEN, "cannot write '%s': ray writes %s "
		    "(.%s, .pnm or no extension) and PNG (.png), not '%.20s'",
		    path, out_mask ? "a mask as PGM" : "PPM", out_mask ?
		    "pgm" : "ppm", strrchr(path, '.'));
		return -1;
	}
	slash = strrchr(path, '/');
	if (slash == NULL)
		strcpy(dir, ".");
	else if (slash == path)
		strcpy(dir, "/");
	else
		snprintf(dir, sizeof(dir), "%.*s", (int)(slash - path), path);
	if (access(dir, W_OK | X_OK) != 0) {
		snprintf(err, ERR_LEN, "cannot write '%s': %s", path,
		    strerror(errno));
		return -1;
	}
	return 0;
}

/*
 * Refuse to send the picture to standard output (path NULL) when that is
 * a terminal, which its bytes would garble; -1 with a message in err.
 * main checks this before it reads the scene, so that nobody waits for a
 * render that cannot be written.
 */
int
image_check_terminal(const char *path, char *err)
{
	if (path != NULL || !isatty(STDOUT_FILENO))
		return 0;
	snprintf(err, ERR_LEN, "standard output is a terminal: name an image "
	    "file (ray scene.txt image.ppm) or redirect it (ray scene.txt > "
	    "image.ppm)");
	return -1;
}

/*
 * Refuse an output (standard output when path is NULL) that is the scene
 * (standard input when scene is NULL).  Files are compared by device and
 * inode, so another spelling, a hard link or a symbolic link of the scene
 * is caught too.  -1 with a message in err; main checks this before the
 * scene is read, and again with the textures (image_check_inputs).
 */
int
image_check_scene(const char *path, const char *scene, char *err)
{
	char what[300];
	file_id_t out, in;
	struct stat st;

	if (file_id_get(path, STDOUT_FILENO, &out) < 0)
		return 0;	/* not there yet: a new file is no input */
	if (file_id_get(scene, STDIN_FILENO, &in) < 0 ||
	    !file_id_same(&out, &in))
		return 0;
	/* A terminal that is both (ray -p on one) is no file to destroy. */
	if ((scene ? stat(scene, &st) : fstat(STDIN_FILENO, &st)) == 0 &&
	    S_ISCHR(st.st_mode))
		return 0;
	if (path)
		snprintf(what, sizeof(what), "the output '%.280s'", path);
	else
		snprintf(what, sizeof(what), "standard output");
	if (scene == NULL)
		snprintf(err, ERR_LEN, "%s is the scene itself (read from "
		    "standard input)", what);
	else if (path && strcmp(path, scene) == 0)
		snprintf(err, ERR_LEN, "%s is the scene itself", what);
	else
		snprintf(err, ERR_LEN, "%s is the scene '%.150s' itself", what,
		    scene);
	return -1;
}

/*
 * Refuse an output (standard output when path is NULL) that is one of the
 * files the model was read from: the scene (image_check_scene) or a
 * texture, by device and inode.  -1 with a message in err; main checks
 * this before anything is written.
 */
int
image_check_inputs(const char *path, const char *scene, model_t *m, char *err)
{
	char what[300];
	file_id_t out;
	link_t *l;

	if (image_check_scene(path, scene, err) < 0)
		return -1;
	if (file_id_get(path, STDOUT_FILENO, &out) < 0)
		return 0;	/* not there yet: a new file is no input */
	if (path)
		snprintf(what, sizeof(what), "the output '%.280s'", path);
	else
		snprintf(what, sizeof(what), "standard output");
	for (l = m->textures->head; l; l = l->next) {
		texture_t *tex = l->item;

		if (file_id_same(&out, &tex->id)) {
			snprintf(err, ERR_LEN, "%s is the texture '%s' (%.120s)",
			    what, tex->name, tex->path);
			return -1;
		}
	}
	return 0;
}
