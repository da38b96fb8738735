/*
 * image.c - making the picture: one or more rays per pixel, the quantised
 * pixels into the camera's pixel map (and, with ray -k, their knife edges
 * into its mask).  out/imagefile.c writes them to files.
 */
#define _POSIX_C_SOURCE 200809L	/* posix_memalign */
#include <pthread.h>
#include <stdio.h>
#include <string.h>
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
	knife_pixel_done(m->st.knife, opts->samples, &pix, opts->quant);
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

	knife_pixel_done(k, opts->samples, pix, opts->quant);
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

/* Free a tracer made by tracer_copy (its objects too); NULL is fine. */
static void
tracer_free(model_t *t)
{
	if (t == NULL)
		return;
	object_own_free(t);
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
 * A tracer of its own for a thread: the model with copies of the objects
 * it tests, whose hit points the thread's rays change (object_adopt), on
 * cache lines of its own.
 */
static model_t *
tracer_copy(const model_t *m)
{
	model_t *t = alloc_lines(sizeof(*t));

	if (t == NULL)
		return NULL;
	*t = *m;
	memset(&t->st, 0, sizeof(t->st));
	if (object_own_begin(t) < 0) {
		tracer_free(t);
		return NULL;
	}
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
	 * This thread traces the model itself, the others copies of what
	 * they test.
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
