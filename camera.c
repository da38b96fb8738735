/*
 * camera.c - the camera: pixel to ray mapping, pixel storage, PPM output.
 *
 * Pixel (x, y) is the world point (X x / (W - 1), Y y / (H - 1), 0) on the
 * screen z = 0, with no half-pixel offset (docs/rules.md, "The camera"); y = 0 is the bottom row
 * of the picture, so it is stored in image row H - 1 - y.
 */
#define _DEFAULT_SOURCE		/* MAP_ANONYMOUS and MAP_POPULATE, where there are */

#include <sys/types.h>
#include <sys/mman.h>
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"

/* Make the camera entity (there must be exactly one). */
static int
camera_make(model_t *m, const char *name, attrs_t *a, scan_t *s)
{
	camera_t *cam;
	int w, h;

	if (m->cam)
		return scan_error(s, a->startline,
		    "a second camera '%s': the scene already has camera '%s'",
		    name, m->cam->name);
	if (a->v[A_PIXELDIM].x > MAX_PIXELS || a->v[A_PIXELDIM].y > MAX_PIXELS)
		return scan_error(s, a->line[A_PIXELDIM], "pixeldim %.0f %.0f "
		    "is larger than the %d x %d limit", a->v[A_PIXELDIM].x,
		    a->v[A_PIXELDIM].y, MAX_PIXELS, MAX_PIXELS);
	w = (int)a->v[A_PIXELDIM].x;
	h = (int)a->v[A_PIXELDIM].y;
	if (w < 2 || h < 2)
		return scan_error(s, a->line[A_PIXELDIM], "pixeldim %d %d is "
		    "too small: the picture needs at least 2 x 2 pixels", w, h);
	if (!(a->v[A_VIEWPOINT].z > 0))
		return scan_error(s, a->line[A_VIEWPOINT], "the viewpoint must "
		    "lie in front of the screen (z > 0), found z = %g",
		    a->v[A_VIEWPOINT].z);
	cam = calloc(1, sizeof(*cam));
	if (cam == NULL)
		return scan_error(s, a->endline, "out of memory");
	snprintf(cam->name, sizeof(cam->name), "%s", name);
	cam->pixel_dim[0] = w;
	cam->pixel_dim[1] = h;
	cam->world_dim[0] = a->v[A_WORLDDIM].x;
	cam->world_dim[1] = a->v[A_WORLDDIM].y;
	cam->view_point = a->v[A_VIEWPOINT];
	m->cam = cam;
	return 0;
}

const entity_t camera_entity = {
	.keyword = "camera",
	.allowed = ATTR(A_PIXELDIM) | ATTR(A_WORLDDIM) | ATTR(A_VIEWPOINT),
	.required = ATTR(A_PIXELDIM) | ATTR(A_WORLDDIM) | ATTR(A_VIEWPOINT),
	.make = camera_make,
};

/* The world point of screen point (x, y), on the screen z = 0. */
static void
camera_screen(const camera_t *cam, double x, double y, vec_t *world)
{
	world->x = (ext_t)cam->world_dim[0] * x / (cam->pixel_dim[0] - 1);
	world->y = (ext_t)cam->world_dim[1] * y / (cam->pixel_dim[1] - 1);
	world->z = 0;
}

/*
 * Map the pixels in one call where the system can (camera_alloc_pixmap);
 * not under AddressSanitizer, which watches only allocated memory.
 */
#if defined(MAP_ANONYMOUS) && defined(MAP_POPULATE) && \
    !defined(__SANITIZE_ADDRESS__)
#define MAP_PIXELS	1
#else
#define MAP_PIXELS	0
#endif

/*
 * Free the pixel map.  It was mapped in one call (camera_alloc_pixmap) when
 * cam->pixmap_bytes is set, else allocated.
 */
static void
pixels_free(camera_t *cam)
{
#if MAP_PIXELS
	if (cam->pixmap && cam->pixmap_bytes > 0) {
		munmap(cam->pixmap, cam->pixmap_bytes);
		cam->pixmap = NULL;
		return;
	}
#endif
	free(cam->pixmap);
	cam->pixmap = NULL;
}

/*
 * Allocate the pixel map, n zeroed pixels; -1 when out of memory.  Where
 * the system can, its pages are mapped and filled in one call
 * (MAP_POPULATE) rather than one fault at a time as the threads first
 * write them: on a virtual machine a page fault is a trip through the
 * hypervisor, and a picture has hundreds of pages.
 */
int
camera_alloc_pixmap(camera_t *cam)
{
	size_t n = (size_t)cam->pixel_dim[0] * (size_t)cam->pixel_dim[1];

	pixels_free(cam);
	cam->pixmap_bytes = 0;
#if MAP_PIXELS
	{
		void *p = mmap(NULL, n * sizeof(irgb_t), PROT_READ |
		    PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE,
		    -1, 0);

		if (p != MAP_FAILED) {
			cam->pixmap = p;
			cam->pixmap_bytes = n * sizeof(irgb_t);
			return 0;
		}
	}
#endif
	cam->pixmap = calloc(n, sizeof(irgb_t));
	return cam->pixmap ? 0 : -1;
}

/* Keep the component d of a camera ray's direction, and its square. */
static void
aim_set(struct aim *a, double d)
{
	a->d = d;
	a->dd = (ext_t)d * d;	/* unrounded, as the x87 kept it (ext_t) */
}

/*
 * Fill the tables of the camera ray's direction, world - viewpoint, for
 * each column (its x) and each row (its y), and its z: every ray through
 * a pixel's corner (no anti-aliasing) would compute them again, and the
 * squares of its length too.  camera_pixel_dir reads them.  -1 when out
 * of memory.
 */
int
camera_screen_tables(camera_t *cam)
{
	vec_t world, d;
	int i;

	free(cam->aim_x);
	free(cam->aim_y);
	cam->aim_x = malloc((size_t)cam->pixel_dim[0] * sizeof(struct aim));
	cam->aim_y = malloc((size_t)cam->pixel_dim[1] * sizeof(struct aim));
	if (!cam->aim_x || !cam->aim_y)
		return -1;
	camera_screen(cam, 0, 0, &world);
	vec_diff(&cam->view_point, &world, &d);
	aim_set(&cam->aim_z, d.z);
	for (i = 0; i < cam->pixel_dim[0]; i++) {
		camera_screen(cam, i, 0, &world);
		vec_diff(&cam->view_point, &world, &d);
		aim_set(&cam->aim_x[i], d.x);
	}
	for (i = 0; i < cam->pixel_dim[1]; i++) {
		camera_screen(cam, 0, i, &world);
		vec_diff(&cam->view_point, &world, &d);
		aim_set(&cam->aim_y[i], d.y);
	}
	return 0;
}

/* dir = the unit direction from the viewpoint to the screen point world. */
static void
camera_aim(const camera_t *cam, const vec_t *world, vec_t *dir)
{
	vec_diff(&cam->view_point, world, dir);
	vec_unit(dir, dir);
}

/* The unit direction from the viewpoint through screen point (x, y). */
void
camera_getdir(camera_t *cam, double x, double y, vec_t *dir)
{
	vec_t world;

	camera_screen(cam, x, y, &world);
	camera_aim(cam, &world, dir);
}

/*
 * camera_getdir for the corner of pixel (x, y), from the tables of
 * camera_screen_tables: vec_unit of the same difference, its dot product
 * with itself summed from the same squares in the same order, so the same
 * numbers come out without the two divisions, the three differences and
 * the three products.
 */
void
camera_pixel_dir(const camera_t *cam, int x, int y, vec_t *dir)
{
	const struct aim *ax = &cam->aim_x[x], *ay = &cam->aim_y[y];
	double len;

	assert(cam->aim_x != NULL && cam->aim_y != NULL);
	vec_set(dir, ax->d, ay->d, cam->aim_z.d);
	len = vec_sqrt(ax->dd + ay->dd + cam->aim_z.dd);
	if (len != 0)
		vec_scale(1 / (ext_t)len, dir, dir);
}

/*
 * camera_pixel_dir for every pixel of row y, into dirs: the rays do not
 * depend on each other, so the processor overlaps their square roots and
 * divisions, which a ray computed just before it is traced waits for.
 */
void
camera_row_dirs(const camera_t *cam, int y, vec_t *dirs)
{
	int x;

	for (x = 0; x < cam->pixel_dim[0]; x++)
		camera_pixel_dir(cam, x, y, &dirs[x]);
}

/* One colour channel as a byte, by the quantisation rule q (docs/rules.md). */
unsigned char
quantise(double v, quant_t q)
{
	double x;

	if (!(v > 0))
		return 0;	/* negative or NaN */
	/*
	 * floor(x) of the course, x rounded to a double as floor's argument
	 * is: x >= 0, so floor is the truncation of the conversion, which
	 * the x87 does without the control-word loads of floor (they stall).
	 */
	switch (q) {
	case QUANT_ROUND255:
		x = 255 * (ext_t)v + 0.5;
		break;
	case QUANT_TRUNC256:
		x = 256 * (ext_t)v;
		break;
	default:
		x = 255 * (ext_t)v;
		break;
	}
	return x >= 255 ? 255 : (unsigned char)x;
}

/* Store the colour of pixel (x, y), y = 0 at the bottom. */
void
camera_store_pixel(camera_t *cam, int x, int y, drgb_t *pix, quant_t q)
{
	irgb_t *p;
	int row = cam->pixel_dim[1] - 1 - y;

	p = cam->pixmap + (size_t)row * (size_t)cam->pixel_dim[0] + (size_t)x;
	p->r = quantise(pix->x, q);
	p->g = quantise(pix->y, q);
	p->b = quantise(pix->z, q);
}

/* Write the picture as "P6 W H 255\n" and the pixels; -1 on a write error. */
int
camera_write_image(camera_t *cam, FILE *out)
{
	size_t n = (size_t)cam->pixel_dim[0] * (size_t)cam->pixel_dim[1];

	if (fprintf(out, "P6 %d %d 255\n", cam->pixel_dim[0],
	    cam->pixel_dim[1]) < 0)
		return -1;
	if (fwrite(cam->pixmap, sizeof(irgb_t), n, out) != n)
		return -1;
	return fflush(out) == 0 ? 0 : -1;
}

/* Print the camera in the log's layout. */
void
camera_dump(FILE *out, camera_t *cam)
{
	fprintf(out, "%-12s %s\n", "camera", cam->name);
	dump_line(out, "pixel_dim", 2, NULL, cam->pixel_dim, " \n");
	dump_line(out, "world_dim", 2, cam->world_dim, NULL, " \n");
	dump_xyz(out, "view_point", &cam->view_point, "\n");
}

/* Free the camera; NULL is fine. */
void
camera_free(camera_t *cam)
{
	if (cam == NULL)
		return;
	pixels_free(cam);
	free(cam->mask);
	free(cam->aim_x);
	free(cam->aim_y);
	free(cam);
}

/* Allocate the knife-edge mask, a byte a pixel, zeroed; -1 when out of memory. */
int
camera_alloc_mask(camera_t *cam)
{
	free(cam->mask);
	cam->mask = calloc((size_t)cam->pixel_dim[0], (size_t)cam->pixel_dim[1]);
	return cam->mask ? 0 : -1;
}
