/*
 * tests/fuzz/fuzz.c - the fuzz harness of ray: one input is a scene text,
 * and it goes the whole way the ray command takes it: model_load, the
 * model dump, make_image and model_free.  The camera is clamped to at most
 * 4 x 3 pixels first, so that an input is cheap whatever pixeldim it asks.
 * The same input goes through ppmdiff's picture readers too (PNG, PPM and
 * PGM: picture_decode, and a mask: mask_decode), whose first bytes tell
 * them apart from a scene.
 *
 * Built with -fsanitize=fuzzer (clang's libFuzzer, or AFL++'s driver under
 * afl-clang-fast) it is a fuzz target; built with -DFUZZ_REPLAY_MAIN it is
 * a plain program that replays the files (and the files in the folders)
 * given as arguments, for gcc, valgrind and the regression inputs in
 * tests/fuzz/findings.  Texture file names are looked up from tests/fuzz,
 * which holds two small textures, so run it from the top of the tree.
 */
#define _POSIX_C_SOURCE 200809L	/* opendir, stat */

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

/* The largest picture rendered, in pixels. */
#define FUZZ_MAX_W 4
#define FUZZ_MAX_H 3

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Where texture files are looked for: the scene's folder, no -I. */
static const char *const fuzz_dirs[] = {"tests/fuzz", NULL};

/* Where the model dump goes: /dev/null, opened once; NULL if it cannot be. */
static FILE *
dump_stream(void)
{
	static FILE *null;
	static int tried;

	if (!tried) {
		tried = 1;
		null = fopen("/dev/null", "w");
	}
	return null;
}

volatile unsigned fuzz_sink;	/* not static: nothing may optimise the reads away */

/*
 * Run one input through ppmdiff's picture and mask readers; every pixel of
 * what they return is read, so that the sanitizers see a short array.
 */
static void
fuzz_picture(const uint8_t *data, size_t size)
{
	char err[ERR_LEN];
	irgb_t *px;
	unsigned char *marks;
	unsigned sum = 0;
	size_t i;
	int w, h;

	if (mask_decode(data, size, &w, &h, &marks, err, sizeof(err)) == 0) {
		for (i = 0; i < (size_t)w * (size_t)h; i++)
			sum += marks[i];
		free(marks);
	}
	if (picture_decode(data, size, &w, &h, &px, err, sizeof(err)) < 0)
		return;
	for (i = 0; i < (size_t)w * (size_t)h; i++)
		sum += px[i].r + px[i].g + px[i].b;
	fuzz_sink = sum;
	free(px);
}

/* Run one input through the picture readers, and as a scene text through the loader and the renderer; always 0. */
int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	char err[ERR_LEN], *text;
	render_opts_t opts;
	model_t *m;
	camera_t *cam;
	crew_t *crew;
	FILE *out;

	fuzz_picture(data, size);
	text = malloc(size + 1);
	if (text == NULL)
		return 0;
	if (size > 0)
		memcpy(text, data, size);
	text[size] = '\0';
	err[0] = '\0';
	m = model_load("fuzz", fuzz_dirs, text, size, err);
	if (m != NULL) {
		cam = m->cam;
		if (cam->pixel_dim[0] > FUZZ_MAX_W)
			cam->pixel_dim[0] = FUZZ_MAX_W;
		if (cam->pixel_dim[1] > FUZZ_MAX_H)
			cam->pixel_dim[1] = FUZZ_MAX_H;
		out = dump_stream();
		if (out != NULL)
			model_dump(out, m);
		memset(&opts, 0, sizeof(opts));
		opts.quant = (quant_t)(size % 3);
		opts.samples = (size & 1) ? 2 : 1;
		opts.threads = (size & 2) ? 2 : 1;
		m->linear = (size & 4) != 0;
		crew = crew_start(opts.threads, 0);
		make_image(m, &opts, crew);
		crew_stop(crew);
	}
	model_free(m);
	free(text);
	return 0;
}

#ifdef FUZZ_REPLAY_MAIN
#include <dirent.h>
#include <sys/stat.h>

/* Replay one file; 1 when it was run, 0 when it could not be read. */
static int
replay_file(const char *path)
{
	char err[ERR_LEN], *text;
	size_t len;

	if (model_read_file(path, &text, &len, err) < 0) {
		fprintf(stderr, "fuzz-replay: %s\n", err);
		return 0;
	}
	LLVMFuzzerTestOneInput((const uint8_t *)text, len);
	free(text);
	return 1;
}

/* Replay path, or every regular file in it when it is a folder; the number run. */
static int
replay_path(const char *path)
{
	char sub[PATH_LEN + 1];
	struct dirent *e;
	struct stat st;
	DIR *d;
	int n = 0;

	if (stat(path, &st) != 0) {
		perror(path);
		return 0;
	}
	if (!S_ISDIR(st.st_mode))
		return replay_file(path);
	d = opendir(path);
	if (d == NULL) {
		perror(path);
		return 0;
	}
	while ((e = readdir(d)) != NULL) {
		if (e->d_name[0] == '.')
			continue;
		if ((size_t)snprintf(sub, sizeof(sub), "%s/%s", path,
		    e->d_name) >= sizeof(sub))
			continue;
		if (stat(sub, &st) == 0 && S_ISREG(st.st_mode))
			n += replay_file(sub);
	}
	closedir(d);
	return n;
}

int
main(int argc, char **argv)
{
	int i, n = 0;

	for (i = 1; i < argc; i++)
		n += replay_path(argv[i]);
	printf("replayed %d inputs\n", n);
	if (dump_stream() != NULL)
		fclose(dump_stream());
	return 0;
}
#endif /* FUZZ_REPLAY_MAIN */
