/*
 * texture.c - textures: PPM images named in the scene and looked up by
 * texplanes and projectors.  A texel's colour is byte / 256 (docs/rules.md, "Textures"),
 * and texel (i, j) counts j from the bottom row.
 */
#define _POSIX_C_SOURCE 200809L	/* fileno, fstat */

#include <errno.h>
#include <float.h>
#include <math.h>
#include <sys/stat.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"

/* The last part of a path: its file name. */
static const char *
file_name(const char *path)
{
	const char *slash = strrchr(path, '/');

	return slash ? slash + 1 : path;
}

/*
 * Open the texture file name: relative to the scene's folder (dirs[0]),
 * else by its file name in the folders of -I (dirs[1], ...).  *path gets
 * the place it was opened at, or the first place tried, for the message
 * when none works.
 */
static FILE *
open_texture(const char *name, const char *const *dirs, char *path,
    size_t size)
{
	char other[2 * PATH_LEN + 2];
	FILE *in;
	int i, err;

	if (name[0] == '/' || dirs == NULL || dirs[0] == NULL ||
	    strcmp(dirs[0], ".") == 0)
		snprintf(path, size, "%s", name);
	else
		snprintf(path, size, "%s/%s", dirs[0], name);
	in = fopen(path, "rb");
	if (in || dirs == NULL || dirs[0] == NULL)
		return in;
	err = errno;
	for (i = 1; dirs[i]; i++) {
		snprintf(other, sizeof(other), "%s/%s", dirs[i], file_name(name));
		in = fopen(other, "rb");
		if (in) {
			snprintf(path, size, "%s", other);
			return in;
		}
	}
	errno = err;
	return NULL;
}

/* Make a texture entity: load its PPM file. */
static int
texture_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	char path[2 * PATH_LEN + 2], msg[ERR_LEN];
	texture_t *tex;
	struct stat st;
	FILE *in;
	int rc, maxval;
	size_t i, n;
	unsigned char *b;

	if (m->cam == NULL)
		return scan_error(s, a->startline, "texture '%s' comes before "
		    "the camera (a texture needs the camera's pixel size)",
		    name);
	if (texture_find(m, name))
		return scan_error(s, a->startline, "texture '%s' is defined "
		    "twice", name);
	in = open_texture(a->filename, s->dirs, path, sizeof(path));
	if (in == NULL)
		return scan_error(s, a->line[A_FILENAME], "cannot open texture "
		    "'%s': %s", path, strerror(errno));
	if (fstat(fileno(in), &st) != 0 || !S_ISREG(st.st_mode)) {
		fclose(in);
		return scan_error(s, a->line[A_FILENAME], "texture '%s' is not "
		    "a regular file", path);
	}
	tex = calloc(1, sizeof(*tex));
	if (tex == NULL) {
		fclose(in);
		return scan_error(s, a->endline, "out of memory");
	}
	snprintf(tex->name, sizeof(tex->name), "%s", name);
	snprintf(tex->filename, sizeof(tex->filename), "%s", a->filename);
	snprintf(tex->path, sizeof(tex->path), "%s", path);
	tex->id.dev = (uintmax_t)st.st_dev;
	tex->id.ino = (uintmax_t)st.st_ino;
	rc = ppm_read(in, &tex->size[0], &tex->size[1], &maxval,
	    &tex->texels, msg, sizeof(msg));
	fclose(in);
	if (rc < 0) {
		free(tex);
		return scan_error(s, a->line[A_FILENAME], "texture '%s': %s",
		    path, msg);
	}
	/* Texels are bytes / 256: rescale an image of another maxval to 255. */
	n = (size_t)tex->size[0] * (size_t)tex->size[1] * 3;
	b = (unsigned char *)tex->texels;
	for (i = 0; maxval != 255 && i < n; i++)
		b[i] = (unsigned char)((b[i] * 255 + maxval / 2) / maxval);
	if (list_add(m->textures, tex) < 0) {
		texture_free(tex);
		return scan_error(s, a->endline, "out of memory");
	}
	return 0;
}

const entity_t texture_entity = {
	.keyword = "texture",
	.allowed = ATTR(A_FILENAME),
	.required = ATTR(A_FILENAME),
	.make = texture_make,
};

/* The texture called name, or NULL. */
texture_t *
texture_find(model_t *m, const char *name)
{
	link_t *l;

	for (l = m->textures->head; l; l = l->next) {
		texture_t *tex = l->item;

		if (strcmp(tex->name, name) == 0)
			return tex;
	}
	return NULL;
}

/*
 * The knife edges of texture_texel: the truncations of the texel
 * coordinates, within the bound of r's error, k->er (knife_texel_error),
 * and of their own rounding.  In mode 0 the clamps make the first and the
 * last texel's outer edges decide nothing.
 */
static void
texture_knife(knife_t *k, const texture_t *tex, int mode, const frame_t *f,
    const camera_t *cam, const vec_t *r)
{
	double E = DBL_EPSILON, c[2] = {r->x, r->y}, x, s;
	int i;

	for (i = 0; i < 2; i++) {
		if (mode == 0) {
			s = tex->size[i] / f->dims[i];
			x = c[i] / f->dims[i] * tex->size[i];
			knife_trunc(k, "a texel's edge", x, k->er * s +
			    3 * E * fabs(x), 1, tex->size[i] - 1);
		} else {
			s = (double)cam->pixel_dim[i] / cam->world_dim[i];
			x = c[i] * s;
			knife_trunc(k, "a texel's edge", x, k->er * s +
			    4 * E * fabs(x), -1e9, 1e9);
		}
	}
}

/*
 * The texel at r, a point in the frame f's coordinates.  Mode 0 fits the
 * texture to the rectangle; mode 1 tiles it with one texel per camera pixel.
 */
void
texture_texel(texture_t *tex, int mode, const frame_t *f, const camera_t *cam,
    const vec_t *r, drgb_t *texel)
{
	int xdim = tex->size[0], ydim = tex->size[1], i, j;
	double pw, ph;		/* stored: rounded to double (docs/rules.md) */
	irgb_t *p;

	if (knife_on)
		texture_knife(knife_here(), tex, mode, f, cam, r);
	if (mode == 0) {
		i = trunc_int((ext_t)r->x / f->dims[0] * xdim);
		j = trunc_int((ext_t)r->y / f->dims[1] * ydim);
		i = i < 0 ? 0 : i >= xdim ? xdim - 1 : i;
		j = j < 0 ? 0 : j >= ydim ? ydim - 1 : j;
	} else {
		pw = (ext_t)cam->world_dim[0] / cam->pixel_dim[0];
		ph = (ext_t)cam->world_dim[1] / cam->pixel_dim[1];
		i = pos_mod(trunc_int((ext_t)r->x / pw), xdim);
		j = pos_mod(trunc_int((ext_t)r->y / ph), ydim);
	}
	p = tex->texels + (size_t)(ydim - 1 - j) * (size_t)xdim + (size_t)i;
	texel->x = (ext_t)p->r / 256.0;
	texel->y = (ext_t)p->g / 256.0;
	texel->z = (ext_t)p->b / 256.0;
}

/* Free a texture (a list_free callback). */
void
texture_free(void *item)
{
	texture_t *tex = item;

	free(tex->texels);
	free(tex);
}
