/*
 * ray.h - the types of the ray tracer.
 *
 * The scene language (one entity after another, tokens separated by white
 * space; '#' starts a comment that runs to the end of the line):
 *
 *   camera NAME   { pixeldim W H  worlddim X Y  viewpoint x y z }
 *   material NAME { ambient r g b  diffuse r g b  specular s (or s s s)
 *                   shininess n  transparency t }
 *   light NAME    { location x y z  emissivity r g b }
 *   spotlight NAME { location ..  emissivity ..  point x y z  theta deg }
 *   projector NAME { location ..  emissivity ..  point ..  normal ..
 *                   xdir ..  dimensions w h  texname T  mode 0|1 }
 *   texture NAME  { filename path.ppm }
 *   sphere NAME   { material M  center x y z  radius r }
 *   plane NAME    { material M  normal x y z  point x y z }
 *   tiled_plane NAME { material M  normal ..  point ..  dimension dx dz
 *                   altmaterial M2 }
 *   tiled_plane NAME { material M  normal ..  point ..  xdir x y z
 *                   dimensions w h  altmaterial M2 }
 *   fplane NAME   { material M  normal ..  point ..  xdir ..  dimensions w h }
 *   texplane NAME { fplane attributes  texname T  mode 0|1 }
 *   triangle NAME { material M  vertex1 ..  vertex2 ..  vertex3 .. }
 *   revsurf NAME  { material M  surfer 1|2|3  base ..  direction ..
 *                   height h }
 *
 * The screen is the plane z = 0, the viewpoint has z > 0 and everything
 * visible lies at z < 0.  Colours are doubles, 0 black and 1 full
 * intensity; they are clamped only when a pixel is stored.
 */
#ifndef RAY_H
#define RAY_H

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>

/*
 * ext_t: the reference machine's extended precision (docs/arithmetic.md).
 * The instructor's program evaluated every expression in the x87's 64-bit
 * significand and rounded it to a double where it was stored; the
 * expressions whose pixels depend on that are written in ext_t, in the
 * course's infix shape, and assigned to doubles where the course's code
 * assigned.  Where long double is the x87's format (gcc and clang on x86
 * and x86-64) ext_t is long double and every compiler gives the reference
 * pictures, in its default arithmetic (SSE2) everywhere else.  Elsewhere
 * (64-bit Arm: IEEE binary128, a different rounding; long double ==
 * double) and in make ARITH=double, ext_t is double and a few knife-edge
 * pixels differ.  A software type with a 64-bit significand would plug in
 * here: ext_t, EXT() and the few uses of ext_t values are all it needs.
 * A floating constant in an ext_t expression is written EXT(c) when a
 * double cannot hold it exactly: the x87's compiler read it in extended
 * precision (0.01 as 0.01L).
 */
#if LDBL_MANT_DIG == 64 && !defined(RAY_EXT_DOUBLE)
typedef long double ext_t;
#define EXT_X87         1
#define EXT_(c)         c##L
#define ext_lrint(v)    lrintl(v)
#else
typedef double ext_t;
#define EXT_X87         0
#define EXT_(c)         c
#define ext_lrint(v)    lrint(v)
#endif
#define EXT(c)          EXT_(c)

/* The version -V prints. */
#define RAY_VERSION     "1.1"

/* Tracing stops once a path is longer than this (the 2015 value). */
#define MAX_DIST        20.0
/* Reflections and refractions nest at most this deep, whatever the distances;
   a shadow ray passes at most this many transparent objects. */
#define MAX_DEPTH       64
/* Planes accept hit points up to this far in front of the screen. */
#define PLANE_Z_TOL     0.01
/* A tiled plane shifts its tiles by this much so that no tile index is negative. */
#define TILE_OFFSET     10000.0
/* Longest entity name, in characters. */
#define NAME_LEN        63
/* Longest texture file name, in characters. */
#define PATH_LEN        1023
/* Largest image side, in pixels: checked before anything is allocated. */
#define MAX_PIXELS      16384
/* Largest magnitude of any number in a scene. */
#define MAX_COORD       1e6
/*
 * A glint of a material with no specular reflectivity is 0 (light.c) when
 * its shininess is a whole number up to DULL_SHININESS, the normal is at
 * most DULL_NORMAL long and no coordinate of the hit point or the base is
 * larger than DULL_COORD: the halfway vector is then at most 1.25 long (a
 * length from a subnormal square is that far off), and pow(h.n, shininess)
 * at most 2.5^500 < 1e200, finite.
 */
#define DULL_SHININESS  500
#define DULL_NORMAL     2
#define DULL_COORD      1e300
/* Lights whose directions from a hit point are made together (light.c). */
#define LIGHTS_AHEAD    4
/* Buckets of the materials' names: a scene may have thousands of materials. */
#define MAT_HASH        256
/* Smallest size (radius, dimensions, ...): keeps divisions by sizes finite. */
#define MIN_SIZE        1e-6
/*
 * Most work one camera ray may cost, in hit tests of a sphere: mirrors and
 * transparency branch, and every ray tests every object, for itself and
 * for the shadow ray to every light.
 */
#define MAX_WORK        100000L
/* ... or, in a larger scene, this many rays with their shadow rays. */
#define MAX_WORK_RAYS   64
/*
 * Scenes of at most this many objects are traced by the linear scan: there
 * the hierarchy's bookkeeping costs more than the tests it saves (the
 * instructor's scenes hold 1 to 4).
 */
#define LINEAR_OBJECTS  4
/*
 * Largest scene file, in MiB, unless -M says otherwise: a ceiling far
 * above any scene a script writes for the machines of the course (ten
 * million spheres are some 900 MiB of text), and below what would only
 * fill the memory; the scene is read in pieces, never held whole.
 */
#define SCENE_MIB       4096L
/* The pieces the scene is read in, in bytes. */
#define SCAN_CHUNK      (256 * 1024)
/* Most samples per pixel that -a accepts. */
#define MAX_SAMPLES     1024
/* Most threads that -t accepts. */
#define MAX_THREADS     256
/* Most -I folders. */
#define MAX_INCLUDES    16
/* Longest error message. */
#define ERR_LEN         512

/* A point, a direction or (as drgb_t) a colour with r, g, b in x, y, z. */
typedef struct vec_type {
	double x, y, z;
} vec_t;

/* A colour being computed: unbounded doubles. */
typedef vec_t drgb_t;

/* A stored pixel. */
typedef struct irgb_type {
	unsigned char r, g, b;
} irgb_t;

/* The quantisation rules (docs/rules.md, "Colours and quantisation"). */
typedef enum {
	QUANT_FLOOR255,		/* floor(255 v): the instructor's images */
	QUANT_ROUND255,		/* floor(255 v + 0.5): the 2014-15 notes */
	QUANT_TRUNC256		/* (int)(256 v): the 2009 instructor code */
} quant_t;

/* A singly linked list of anything, kept in insertion order. */
typedef struct link_type {
	struct link_type *next;
	void *item;
} link_t;

typedef struct list_type {
	link_t *head;
	link_t *tail;
	int count;
} list_t;

/* The camera: the screen and the eye. */
/*
 * One component d of a camera ray's direction, world - viewpoint, and its
 * square as the dot product of the direction with itself computes it
 * (ext_t: unrounded, as the x87 kept it in its register).
 */
struct aim {
	double d;
	ext_t dd;
};

typedef struct camera_type {
	char name[NAME_LEN + 1];
	int pixel_dim[2];	/* W and H in pixels */
	double world_dim[2];	/* X and Y in world units */
	vec_t view_point;
	irgb_t *pixmap;		/* W * H pixels, top row first */
	unsigned char *mask;	/* the knife edges (ray -k), as pixmap, or NULL */
	size_t pixmap_bytes;	/* its size when it is mapped, else 0 (camera.c) */
	/*
	 * Per column and per row, the camera ray's direction before it is
	 * made a unit vector (camera_screen_tables): its x, y and z.
	 */
	struct aim *aim_x, *aim_y, aim_z;
} camera_t;

/* A surface's reflectivities. */
typedef struct material_type {
	char name[NAME_LEN + 1];
	drgb_t ambient;
	drgb_t diffuse;
	drgb_t specular;	/* the one-value form sets all three */
	int spec_values;	/* 1 or 3: how the scene wrote it */
	double shininess;
	double transparency;
	int dull;		/* its glints are 0 where glint_is_zero says */
	/* The next material in its bucket of model_t.mat_hash. */
	struct material_type *next_same;
} material_t;

/* Which file a name is: its device and inode (fileid.c). */
typedef struct file_id {
	uintmax_t dev;
	uintmax_t ino;
} file_id_t;

/* The state of a command line's parse (cmd/opts.c). */
typedef struct opts_state {
	int argc;
	char **argv;
	int i;			/* the word being parsed */
	int pos;		/* the letter of a group being parsed; 0: none */
	int ended;		/* "--" was seen: the rest are operands */
} opts_t;

/* What opts_next found. */
enum {
	OPTS_END, OPTS_OPERAND, OPTS_OPTION, OPTS_LONG, OPTS_UNKNOWN,
	OPTS_MISSING
};

/* A PPM image used by texplanes and projectors. */
typedef struct texture_type {
	char name[NAME_LEN + 1];
	char filename[PATH_LEN + 1];
	char path[2 * PATH_LEN + 2];	/* where it was read from */
	file_id_t id;		/* the file it was read from */
	int size[2];		/* xdim, ydim */
	irgb_t *texels;		/* top row first, as in the file */
} texture_t;

/*
 * An axis-aligned box: its smallest and largest corners, and the radius
 * of a ball about its centre that holds the same points (0: none is
 * known tighter than the box).
 */
typedef struct box_type {
	vec_t lo, hi;
	double ball;
} box_t;

/* The object kinds, told apart by this (object_kind_t.id). */
typedef enum kind_id {
	KIND_SPHERE, KIND_PLANE, KIND_TPLANE, KIND_FPLANE, KIND_TEXPLANE,
	KIND_TRIANGLE, KIND_REVSURF
} kind_id_t;

struct object_kind;

/*
 * An object of the scene: a sphere, a plane, ...  It points to its kind,
 * whose table holds the kind's hooks and constants; it keeps the course's
 * fields (name, type, hits, the dump function, the material getters, mat,
 * priv, hitloc, normal); the culls, the cost and whether it is planar,
 * the same for every object of a kind, are read from the kind (a million
 * objects keep 24 bytes less each, and the kinds' tables stay in the
 * cache).  What a test of the object touches comes first, so that it
 * shares a cache line or two.  What tracing a ray changes, its hit state,
 * lies together, from hitloc to live: a helper thread's copy of the
 * object takes the rest from the model's while the calling thread traces
 * the model's (object_adopt).
 */
typedef struct object_type {
	/* Distance along the unit ray dir from base to the hit, or -1. */
	double (*hits)(vec_t *base, vec_t *dir, struct object_type *obj);
	void *priv;		/* the kind's own data, freed with free() */
	int index;		/* its place in the file, from 0 */
	/*
	 * The hit state, live to normal: what tracing a ray changes (a
	 * helper thread's copy starts it zeroed, object.c).  live counts the
	 * rays being traced that leave from its hit point (at most
	 * MAX_DEPTH + 2); normal_due is set by a hits function that leaves
	 * the normal to be made from hitloc when it is first read (its kind's
	 * normal, through object_normal).
	 */
	unsigned short live;
	unsigned char normal_due;
	vec_t hitloc;		/* the last hit point */
	vec_t normal;		/* the unit normal there: read it with object_normal */
	material_t *mat;
	void (*getamb)(struct object_type *obj, drgb_t *value);
	void (*getdiff)(struct object_type *obj, drgb_t *value);
	void (*dumper)(FILE *out, struct object_type *obj);
	const char *type;	/* "sphere", "plane", ... as the log prints it */
	const struct object_kind *kind;
	/*
	 * Its name, in the model's pool of names (object.c): a million
	 * objects would otherwise carry NAME_LEN + 1 bytes each, in every
	 * thread's copy.
	 */
	const char *name;
} object_t;

/*
 * The geometry of a sphere: 32 bytes, a million of them 32 MB.  (What
 * sphere_hits computes from the viewpoint alone is not kept for the camera
 * rays, as the planes keep theirs: 40 bytes more a sphere, and no faster.)
 */
typedef struct sphere_type {
	vec_t center;
	double radius;
} sphere_t;

/* The geometry of a plane; plane-like kinds keep it first in their data. */
typedef struct plane_type {
	vec_t normal;		/* unit */
	vec_t point;
	double ndotp;		/* normal . point: a constant of plane_distance */
	const vec_t *view;	/* the camera's viewpoint, and normal . view */
	double view_ndotb;
} plane_t;

/* A plane with axes: fplane, tiled_plane with xdir, texplane, projector. */
typedef struct frame_type {
	plane_t plane;		/* first, so that plane_hits works on it */
	vec_t xdir;		/* as the scene gave it */
	vec_t row[3];		/* the rotation into plane coordinates */
	double dims[2];		/* width and height of the rectangle */
} frame_t;

/*
 * What an object kind supplies: its id, its type name, its functions and
 * constants.  Every kind's table names its fields (designated
 * initialisers); a field left out is NULL or 0.
 */
typedef struct object_kind {
	kind_id_t id;
	const char *type;
	double (*hits)(vec_t *base, vec_t *dir, object_t *obj);
	void (*dumper)(FILE *out, object_t *obj);
	void (*getamb)(object_t *obj, drgb_t *value);	/* NULL: the material's */
	void (*getdiff)(object_t *obj, drgb_t *value);	/* NULL: the material's */
	long cost;		/* the work of one hits call, in sphere tests */
	/*
	 * The box that holds every point where hits can return a hit for a
	 * ray whose base lies within reach of the object, rounding included;
	 * NULL for an unbounded object (accel/bvh.c).
	 */
	void (*bounds)(object_t *obj, double reach, box_t *box);
	int planar;		/* priv begins with a plane_t (plane.c) */
	/* Does the ray surely miss, hits storing nothing?  NULL: no such test. */
	int (*misses)(const vec_t *base, const vec_t *dir, const object_t *obj);
	/* Does hits surely return no distance up to limit?  NULL: no test. */
	int (*rejects)(const vec_t *base, const vec_t *dir, const object_t *obj,
	    double limit);
	/* Keep what hits computes from the viewpoint alone; NULL: nothing. */
	void (*view)(object_t *obj, const vec_t *view);
	/* Make the normal at hitloc that hits left due (normal_due); NULL: none. */
	void (*normal)(object_t *obj);
	/*
	 * Its data comes from the model's pool (object_priv), freed with the
	 * model, not with free(): a million spheres cost no million mallocs.
	 */
	int pooled;
} object_kind_t;

struct lightbuf_type;
struct lightbuf_maker;

/* The grids of a light buffer's face: a fine one and a coarse one. */
#define LB_LEVELS 2

/*
 * The lists of objects a ray may meet, as a light buffer gives them
 * (lightbuf.c): one per grid, and the objects of every direction.
 */
typedef struct lb_lists {
	const int32_t *list[LB_LEVELS + 1];
	int n[LB_LEVELS + 1];
} lb_lists_t;

/* A light: a point light, or a spotlight or projector with a test of its own. */
typedef struct light_type {
	char name[NAME_LEN + 1];
	vec_t location;
	drgb_t emissivity;
	/* Does the light reach hit? May scale *emiss (a projector's texel). */
	int (*visible)(struct light_type *lt, vec_t *hit, drgb_t *emiss);
	void (*dumper)(FILE *out, struct light_type *lt);
	void *priv;		/* the kind's own data, freed with free() */
	struct lightbuf_type *buf;	/* its light buffer, or NULL */
	int index;		/* its place in the file among the lights */
} light_t;

struct bvh_type;
struct pixtrace_type;
struct name_pool;

/*
 * Knife edges (explain/knife.c): the bounds multiply the first-order error
 * by this much, for what a first-order bound leaves out.
 */
#define KNIFE_SAFETY    4
/*
 * With a mask, the boxes of the hierarchy are widened by this much of the
 * scene's reach (box_slack), and a ray whose error exceeds it makes its
 * pixel a knife edge: the culls stay sound for every ray they serve.
 */
#define KNIFE_SLACK     1e-7

/*
 * Whether this copy of the renderer makes knife edges (ray -k, ray -p): a
 * constant, so that the copy that makes the picture alone has no trace of
 * them (main.c hands those commands to the other, compiled with RAY_KNIFE).
 */
#ifdef RAY_KNIFE
#define knife_on        1
#else
#define knife_on        0
#endif
/* The tracer m's knife state; NULL where there is none. */
#define KNIFE(m)        (knife_on ? (m)->st.knife : NULL)

/* The error bounds of an object's last hit (explain/knife.c). */
typedef struct knife_err {
	double t, h, n;		/* its distance, hit point and normal */
} knife_err_t;

/*
 * A thread's knife state: the error bounds of the ray being traced and of
 * what it has met, and whether the pixel is a knife edge so far.
 */
typedef struct knife_type {
	double eb, ed;		/* the ray: its base (a length), its unit direction */
	double eh;		/* the point a hits function just made */
	const struct object_type *from;	/* the object the ray leaves, or NULL */
	double et;		/* the distance plane_distance just made */
	double er;		/* the plane coordinates the texel is read at */
	double reach;		/* the hierarchy's reach */
	const struct box_type *box;	/* the box of its objects, or NULL: none */
	vec_t view;		/* the camera's viewpoint, the camera rays' base */
	knife_err_t *obj;	/* per object, by index */
	double w;		/* the weight in the pixel of the colour being lit */
	double etd;		/* the error of the path's total distance */
	double epix;		/* the error of the pixel's colour so far */
	int marked;		/* decisions within their error */
	const char *why;	/* the first of them */
	double margin, bound;	/* its value and the bound it lay within */
} knife_t;

/* What a hit keeps of the knife state, to give its rays and put back. */
typedef struct knife_save {
	double eb, ed;		/* the ray that hit */
	const struct object_type *from;	/* the object it left, or NULL */
	double w;		/* the weight of its colour in the pixel */
	double etd;		/* the error of the total distance before the hit */
	double etd_hit;		/* ... and after it */
} knife_save_t;

/*
 * The state of one tracer of a scene: what tracing a ray changes besides
 * the objects' hit points.  Each thread traces with its own (image.c): the
 * helpers' start zeroed, the calling thread's is the model's.
 */
typedef struct trace_state {
	long long work_left;	/* what the camera ray being traced may still cost */
	/* The objects of the rays being traced, outermost first (raytrace.c). */
	object_t *live[MAX_DEPTH + 2];
	int nlive;
	/* Where the rays are told as they are traced (ray -p), or NULL. */
	struct pixtrace_type *log;
	/* The knife-edge bounds (ray -k, ray -p), or NULL. */
	knife_t *knife;
	/*
	 * The glint's view direction unit(hit - base), with the hit point and
	 * the base it was made from (light.c): every light of a hit point
	 * needs it, and it depends on those two alone.
	 */
	struct {
		vec_t hit, base, dir;
		int valid;
	} view;
	/*
	 * The first LIGHTS_AHEAD lights' directions from a hit point, made
	 * together before any of its shadow rays (lights_ahead, light.c),
	 * with the hit point and normal they were made from.
	 */
	struct {
		vec_t hit, normal;
		struct light_dir {
			vec_t ldir;
			double dist, cosine;
		} dir[LIGHTS_AHEAD];
		int n;
	} ahead;
} trace_state_t;

/*
 * A loaded scene and the state of one tracer of it (st).  The calling
 * thread traces it, each other thread its own copy (image.c): the scene as
 * it is, a fresh state, and copies of the objects it tests (own): they
 * hold that thread's hit points.
 */
typedef struct model_type {
	camera_t *cam;
	list_t *mats;
	material_t *mat_hash[MAT_HASH];	/* materials by name (material.c) */
	list_t *objs;		/* objv as a list, once loaded */
	list_t *lights;
	list_t *textures;
	long long ray_work;	/* the work of one ray and its shadow rays */
	object_t *objv;		/* the objects in file order: what rays change */
	link_t *objlinks;	/* the links of objs, one block (model_index) */
	struct name_pool *names;	/* the objects' names (object.c) */
	struct name_pool *privs;	/* the pooled kinds' data (object.c) */
	int nobj;
	int objcap;		/* the slots of objv while it is loaded */
	long scan_cost;		/* the work of testing every object once */
	int has_transparent;	/* some object lets light through */
	int linear;		/* trace with the course's linear scan */
	struct bvh_type *bvh;	/* the hierarchy over the bounded objects */
	struct lightbuf_type *viewbuf;	/* the viewpoint's buffer, or NULL */
	/*
	 * A helper thread's tracer: its copies of the objects it has tested,
	 * by index, as 1 + the copy's place in own_room (0: none yet; 4 bytes
	 * an object, not a pointer's 8), made as it meets them
	 * (object_adopt); NULL in the model, which traces its own.
	 */
	int32_t *own;
	object_t *own_room;
	int own_used;
	trace_state_t st;	/* the tracer's state */
} model_t;

/* What a light does at a hit point, as a pixel's trace tells it (pixtrace.c). */
typedef enum light_step {
	LIGHT_AT_HIT,		/* the light is at the hit point: no light */
	LIGHT_BEHIND,		/* the surface faces away from it */
	LIGHT_HIDDEN,		/* outside a spotlight's cone or a projector's slide */
	LIGHT_FACES		/* it may light the point: shadow rays follow */
} light_step_t;

/* Where a shadow ray ends, as a pixel's trace tells it. */
typedef enum shadow_step {
	SHADOW_LIT,		/* nothing before the light */
	SHADOW_OPAQUE,		/* an opaque object shadows the point */
	SHADOW_PASSED,		/* a transparent one lets some light through */
	SHADOW_CUT		/* more than MAX_DEPTH transparent ones */
} shadow_step_t;

/* The degree and separation of glibc's TYPE_3 random() generator. */
#define RNG_DEG 31
#define RNG_SEP 3

/* A random number generator that reproduces glibc's random(). */
typedef struct rng_type {
	uint32_t r[RNG_DEG];
	int f, b;		/* the front and back taps */
} rng_t;

/* The progress of a render on standard error (progress.c). */
typedef struct progress_type {
	int on;			/* standard error is a terminal */
	int total;		/* rows */
	double start;		/* when the render began, in seconds */
	double last;		/* when the last line was printed, after start */
	int shown;		/* the length of that line; 0: none is shown */
} progress_t;

/*
 * The first scan of a camera ray, made ahead of its trace (raytrace.c):
 * the object found (or NULL) at dist, what the scan left in it, and the
 * work budget after it.
 */
typedef struct first_hit {
	object_t *obj;
	double dist;
	vec_t hitloc, normal;
	int normal_due;
	long long work_left;
} first_hit_t;

/* The helper threads of a render (crew.c). */
typedef struct crew_type crew_t;

/* How to render: the options of the command line. */
typedef struct render_opts {
	quant_t quant;
	int samples;		/* anti-aliasing samples per pixel; 1: none */
	int threads;		/* how many threads render (main.c starts the crew) */
	int progress;		/* report the progress on standard error */
} render_opts_t;

/* The attributes of the scene language: one bit each in attrs_t.seen. */
typedef enum attr_id {
	A_PIXELDIM, A_WORLDDIM, A_VIEWPOINT,
	A_AMBIENT, A_DIFFUSE, A_SPECULAR, A_SHININESS, A_TRANSPARENCY,
	A_LOCATION, A_EMISSIVITY, A_THETA,
	A_MATERIAL, A_ALTMATERIAL, A_TEXNAME, A_FILENAME, A_MODE,
	A_CENTER, A_RADIUS, A_NORMAL, A_POINT, A_XDIR,
	A_DIMENSION, A_DIMENSIONS,
	A_VERTEX1, A_VERTEX2, A_VERTEX3,
	A_SURFER, A_BASE, A_DIRECTION, A_HEIGHT,
	A_COUNT
} attr_id_t;

#define ATTR(a) (1ULL << (a))

/* The attributes of one entity as the loader read them. */
typedef struct attrs_type {
	unsigned long long seen;	/* ATTR() bits of those given */
	int line[A_COUNT];		/* where each was given */
	vec_t v[A_COUNT];		/* numbers: the first in x, then y, z */
	int count[A_COUNT];		/* how many numbers were given */
	material_t *material;
	material_t *altmaterial;
	texture_t *texture;
	char filename[PATH_LEN + 1];
	int startline;			/* the line of the keyword */
	int endline;			/* the line of the closing brace */
} attrs_t;

/*
 * The scanner: a scene text being read token by token, from memory or, in
 * pieces of SCAN_CHUNK bytes, from a file (scan_stream).
 */
typedef struct scan_type {
	const char *fname;	/* the name messages give */
	const char *const *dirs; /* where texture files are looked for */
	const char *text;	/* the text, or the piece being read */
	size_t len;
	size_t pos;
	FILE *in;		/* the file the pieces come from, or NULL */
	char *chunk;		/* the buffer of the pieces */
	const char *inname;	/* the file's name in the limit's message */
	unsigned long long total;	/* bytes read so far */
	unsigned long long limit;	/* most bytes the file may have */
	int line;		/* line of the next character */
	char tok[256];		/* the current token, NUL-terminated */
	size_t toklen;		/* its true length (may exceed the buffer) */
	int tokline;		/* its line */
	int lastline;		/* the line of the last token: where the end
				   of the text is reported */
	int pushed;		/* scan_next returns the current token again */
	int at_eof;		/* the current "token" is the end of the text */
	char err[ERR_LEN];	/* the message of the first error */
} scan_t;

/* An entity kind of the scene language, as the loader sees it. */
typedef struct entity_type {
	const char *keyword;
	unsigned long long allowed;	/* ATTR() bits it accepts */
	unsigned long long required;	/* ATTR() bits it must have */
	/* Make the entity from its attributes and add it to the model. */
	int (*make)(model_t *model, const char *name, attrs_t *a, scan_t *s);
} entity_t;

#endif /* RAY_H */
