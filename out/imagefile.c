/*
 * out/imagefile.c - the picture (and the knife-edge mask) into a file:
 * atomically, through a temporary file renamed at the end, but never into
 * a terminal or over one of the files the scene was read from.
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
