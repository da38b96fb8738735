/*
 * image.c - making the picture: one or more rays per pixel, the quantised
 * pixels into the camera's pixel map, and the map into a file.
 */
#define _POSIX_C_SOURCE 200809L	/* mkstemp, fchmod, umask */

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <stdlib.h>

#include "ray.h"
#include "rayhdrs.h"
#include "vector.h"

/*
 * Compute pixel (x, y) and store it.  With samples > 1 the samples lie at
 * (x + u - 0.5, y + v - 0.5), u and v drawn from g in that order for each
 * sample, and the pixel is their sum times 1 / samples (RULES.md).
 */
void
make_pixel(model_t *m, int x, int y, const render_opts_t *opts, rng_t *g)
{
	camera_t *cam = m->cam;
	drgb_t pix = {0, 0, 0};
	vec_t dir;
	int i;

	if (opts->samples <= 1) {
		camera_getdir(cam, x, y, &dir);
		ray_trace(m, &cam->view_point, &dir, &pix, 0, NULL);
	} else {
		for (i = 0; i < opts->samples; i++) {
			double u = rng_next(g) / 2147483647.0;
			double v = rng_next(g) / 2147483647.0;

			camera_getdir(cam, x + u - 0.5, y + v - 0.5, &dir);
			ray_trace(m, &cam->view_point, &dir, &pix, 0, NULL);
		}
		vec_scale(1.0 / opts->samples, &pix, &pix);
	}
	camera_store_pixel(cam, x, y, &pix, opts->quant);
}

/* Render the whole picture, bottom row first; -1 when out of memory. */
int
make_image(model_t *m, const render_opts_t *opts)
{
	camera_t *cam = m->cam;
	rng_t g;
	int x, y;

	if (camera_alloc_pixmap(cam) < 0)
		return -1;
	rng_seed(&g, 1);
	for (y = 0; y < cam->pixel_dim[1]; y++)
		for (x = 0; x < cam->pixel_dim[0]; x++)
			make_pixel(m, x, y, opts, &g);
	return 0;
}

/*
 * Write the picture to out, as a PNG if png is set, else as a PPM; name
 * names it in messages.  -1 with a message in err.
 */
static int
write_stream(camera_t *cam, FILE *out, int png, const char *name, char *err)
{
	int rc = png ? png_write(out, cam->pixmap, cam->pixel_dim[0],
	    cam->pixel_dim[1]) : camera_write_image(cam, out);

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
	fd = mkstemp(tmp);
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
	if (rename(tmp, path) != 0) {
		snprintf(err, ERR_LEN, "cannot write '%s': %s", path,
		    strerror(errno));
		goto fail;
	}
	return 0;
fail:
	unlink(tmp);
	return -1;
}
