/*
 * threads/crew.c - the threads of a render.  On a virtual machine a thread
 * started while the other processor sleeps may reach it milliseconds
 * later, often after a scheduler tick on the processor of the thread that
 * started it: a good part of the time of one of the instructor's
 * pictures.  So the program starts "warmers" first, which spin while the
 * scene loads (for at most CREW_WARM_MS) and keep the other processors
 * awake; when the first job begins (the hierarchy's build of a large
 * scene, or the render) they stop, and the helpers it starts find the
 * processors awake.  Each job starts helpers of its own.  (Helpers
 * started first that spin until the render do not do as well: they share
 * the first processor until a tick moves them.)
 */
#define _POSIX_C_SOURCE 200809L	/* clock_gettime, sched_yield */
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <time.h>

#include "ray.h"
#include "rayhdrs.h"

/* How long a warmer spins at most, in milliseconds: a scene's loading. */
#define CREW_WARM_MS	20

struct crew_type {
	int threads;		/* the render's threads, the caller's included */
	pthread_mutex_t lock;	/* guards stop */
	int stop;		/* the warmers stop: the render begins */
	int nwarm;		/* warmers started */
	pthread_t warm[MAX_THREADS];
};

/* What a helper of a render is given: the job, and its number from 1. */
struct helper {
	void (*job)(void *arg, int k);
	void *arg;
	int k;
	pthread_t tid;
};

/* Milliseconds since t0. */
static double
since(const struct timespec *t0)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return (double)(t.tv_sec - t0->tv_sec) * 1e3 +
	    (double)(t.tv_nsec - t0->tv_nsec) / 1e6;
}

/*
 * A warmer: spin until the render begins, or for CREW_WARM_MS.  It yields
 * at every turn: alone on its processor it goes on at once, and on the
 * loading thread's it lets that run.
 */
static void *
warmer_main(void *arg)
{
	crew_t *c = arg;
	struct timespec t0;
	int stop = 0;

	clock_gettime(CLOCK_MONOTONIC, &t0);
	while (!stop && since(&t0) < CREW_WARM_MS) {
		pthread_mutex_lock(&c->lock);
		stop = c->stop;
		pthread_mutex_unlock(&c->lock);
		sched_yield();
	}
	return NULL;
}

/* Tell the warmers to stop. */
static void
warmers_stop(crew_t *c)
{
	pthread_mutex_lock(&c->lock);
	c->stop = 1;
	pthread_mutex_unlock(&c->lock);
}

/*
 * A crew for a render with the given number of threads, the caller's
 * included; with warm set, start threads - 1 warmers (when each thread
 * has a processor of its own).  NULL when out of memory, or for one
 * thread: the caller works alone.
 */
crew_t *
crew_start(int threads, int warm)
{
	crew_t *c;
	int i;

	if (threads < 2 || (c = calloc(1, sizeof(*c))) == NULL)
		return NULL;
	if (pthread_mutex_init(&c->lock, NULL) != 0) {
		free(c);
		return NULL;
	}
	c->threads = threads < MAX_THREADS ? threads : MAX_THREADS;
	for (i = 1; warm && i < c->threads; i++) {
		if (pthread_create(&c->warm[c->nwarm], NULL, warmer_main, c) != 0)
			break;
		c->nwarm++;
	}
	return c;
}

/* The number of threads a crew works with, the caller's included. */
int
crew_size(const crew_t *c)
{
	return c ? c->threads : 1;
}

/* A helper: its part of the job. */
static void *
helper_main(void *arg)
{
	struct helper *h = arg;

	h->job(h->arg, h->k);
	return NULL;
}

/*
 * Run job(arg, k) in every thread of the crew, k = 0 in the caller and
 * 1 .. n - 1 in the helpers, and return when all have finished; a helper
 * that cannot be started leaves its part to the others (the job must
 * allow that).  NULL: the caller alone.
 */
void
crew_run(crew_t *c, void (*job)(void *arg, int k), void *arg)
{
	struct helper h[MAX_THREADS];
	int i, n = 0;

	if (c == NULL) {
		job(arg, 0);
		return;
	}
	warmers_stop(c);
	for (i = 1; i < c->threads; i++) {
		h[n].job = job;
		h[n].arg = arg;
		h[n].k = i;
		if (pthread_create(&h[n].tid, NULL, helper_main, &h[n]) != 0)
			break;
		n++;
	}
	job(arg, 0);
	for (i = 0; i < n; i++)
		pthread_join(h[i].tid, NULL);
}

/* Stop the warmers, wait for them, and free the crew; NULL is fine. */
void
crew_stop(crew_t *c)
{
	int i;

	if (c == NULL)
		return;
	warmers_stop(c);
	for (i = 0; i < c->nwarm; i++)
		pthread_join(c->warm[i], NULL);
	pthread_mutex_destroy(&c->lock);
	free(c);
}
