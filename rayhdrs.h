/*
 * rayhdrs.h - the prototypes of every module, one section per file.
 */
#ifndef RAYHDRS_H
#define RAYHDRS_H

#include <stddef.h>
#include <stdio.h>
#include "ray.h"

/* scan.c */
void scan_init(scan_t *s, const char *fname, const char *text, size_t len);
void scan_stream(scan_t *s, FILE *in, const char *inname, char *chunk,
    unsigned long long limit);
int scan_next(scan_t *s);
double scan_strtod(const char *tok, char **end);
void scan_unget(scan_t *s);
const char *scan_quote(scan_t *s, char *buf);
int scan_error(scan_t *s, int line, const char *fmt, ...)
#ifdef __GNUC__
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* dump.c */
int dump_fixed(char *p, double x);
void dump_line(FILE *out, const char *label, int n, const double *v,
    const int *ints, const char *tail);
void dump_xyz(FILE *out, const char *label, const vec_t *v, const char *tail);
void dump_vec(FILE *out, const char *label, const vec_t *v);
void dump_pair(FILE *out, const char *label, double a, double b);
void dump_num(FILE *out, const char *label, double a);
void dump_head(FILE *out, const char *kind, const char *name);

/* model.c */
model_t *model_load(const char *fname, const char *const *dirs,
    const char *text, size_t len, char *err);
model_t *model_load_file(const char *path, const char *fname,
    const char *const *dirs, long mib, int linear, crew_t *crew, char *err);
model_t *model_read_scene(const char *path, const char *const *dirs,
    long mib, char *err);
int model_read_file(const char *path, char **text, size_t *len, char *err);
void model_dump(FILE *out, model_t *m);
void model_free(model_t *m);

/* list.c */
list_t *list_init(void);
int list_add(list_t *list, void *item);
void list_free(list_t *list, void (*release)(void *));

/* camera.c */
extern const entity_t camera_entity;
int camera_alloc_pixmap(camera_t *cam);
int camera_alloc_mask(camera_t *cam);
int camera_screen_tables(camera_t *cam);
void camera_getdir(camera_t *cam, double x, double y, vec_t *dir);
void camera_pixel_dir(const camera_t *cam, int x, int y, vec_t *dir);
void camera_row_dirs(const camera_t *cam, int y, vec_t *dirs);
unsigned char quantise(double v, quant_t q);
void camera_store_pixel(camera_t *cam, int x, int y, drgb_t *pix, quant_t q);
int camera_write_image(camera_t *cam, FILE *out);
void camera_dump(FILE *out, camera_t *cam);
void camera_free(camera_t *cam);

/* material.c */
extern const entity_t material_entity;
material_t *material_find(model_t *m, const char *name);
void material_dump(FILE *out, material_t *mat);

/* cull.c */
int sphere_misses(const vec_t *base, const vec_t *dir, const object_t *obj);
int plane_misses(const plane_t *p, const vec_t *base, const vec_t *dir);
int planar_misses(const vec_t *base, const vec_t *dir, const object_t *obj);
int planar_rejects(const vec_t *base, const vec_t *dir, const object_t *obj,
    double limit);
int fplane_rejects(const vec_t *base, const vec_t *dir, const object_t *obj,
    double limit);

/* object.c */
void *object_priv(model_t *m, size_t size);
void object_names_free(model_t *m);
int object_add(model_t *m, const char *name,
    const object_kind_t *kind, attrs_t *a, void *priv, scan_t *s);
void object_dump_head(FILE *out, object_t *obj);
vec_t *object_normal(object_t *obj);
int object_own_begin(model_t *t);
object_t *object_adopt(model_t *t, int i);
void object_own_free(model_t *t);

/* sphere.c */
extern const entity_t sphere_entity;
double sphere_hits(vec_t *base, vec_t *dir, object_t *obj);

/* plane.c */
extern const entity_t plane_entity;
double plane_distance(const plane_t *p, const vec_t *base, const vec_t *dir);
double plane_hits(vec_t *base, vec_t *dir, object_t *obj);
void plane_set(plane_t *p, const vec_t *normal, const vec_t *point);
void plane_init(plane_t *p, attrs_t *a);
void plane_view(object_t *obj, const vec_t *view);
void plane_dump_geometry(FILE *out, object_t *obj);

/* tplane.c */
extern const entity_t tplane_entity;

/* frame.c */
int frame_init(frame_t *f, attrs_t *a, scan_t *s);
void frame_local(const frame_t *f, const vec_t *v, vec_t *r);
void frame_coords(const frame_t *f, const vec_t *h, vec_t *r);
int frame_inside(const frame_t *f, const vec_t *h, vec_t *r);
double frame_knife_error(const knife_t *k, const frame_t *f, const vec_t *h,
    const vec_t *d);
void frame_dump(FILE *out, const frame_t *f, int matrix);

/* fplane.c */
extern const entity_t fplane_entity;
double fplane_hits(vec_t *base, vec_t *dir, object_t *obj);
void fplane_bounds(object_t *obj, double reach, box_t *box);
frame_t *fplane_frame(attrs_t *a, size_t size, scan_t *s);

/* texplane.c */
extern const entity_t texplane_entity;

/* triangle.c */
extern const entity_t triangle_entity;
double triangle_hits(vec_t *base, vec_t *dir, object_t *obj);

/* revsurf.c */
extern const entity_t revsurf_entity;
double revsurf_hits(vec_t *base, vec_t *dir, object_t *obj);

/* texture.c */
extern const entity_t texture_entity;
texture_t *texture_find(model_t *m, const char *name);
void texture_texel(texture_t *tex, int mode, const frame_t *f,
    const camera_t *cam, const vec_t *r, drgb_t *texel);
void texture_free(void *item);

/* opts.c */
void opts_start(opts_t *s, int argc, char **argv);
int opts_next(opts_t *s, const char *spec, int *opt, const char **arg);

/* fileid.c */
int file_id_get(const char *path, int fd, file_id_t *id);
int file_id_same(const file_id_t *a, const file_id_t *b);

/* ppmread.c */
int ppm_read(FILE *in, int *w, int *h, int *maxval, irgb_t **pixels,
    char *err, size_t errsize);
int pnm_decode(const unsigned char *data, size_t len, int *w, int *h,
    irgb_t **pixels, char *err, size_t errsize);
int pgm_marks(const unsigned char *data, size_t len, int *w, int *h,
    unsigned char **marks, char *err, size_t errsize);

/* pngread.c */
int png_decode(const unsigned char *data, size_t len, int *w, int *h,
    irgb_t **pixels, char *err, size_t errsize);
int picture_decode(const unsigned char *data, size_t len, int *w, int *h,
    irgb_t **pixels, char *err, size_t errsize);
int mask_decode(const unsigned char *data, size_t len, int *w, int *h,
    unsigned char **marks, char *err, size_t errsize);

/* png.c */
int png_paeth(int a, int b, int c);
unsigned long png_crc32(unsigned long crc, const unsigned char *buf,
    size_t len);
unsigned long png_adler32(unsigned long adler, const unsigned char *buf,
    size_t len);
int png_name(const char *path);
int png_write(FILE *out, const irgb_t *pixels, int w, int h);
int png_write_bytes(FILE *out, const unsigned char *px, int w, int h,
    int bpp);

/* light.c */
extern const entity_t light_entity;
light_t *light_add(model_t *m, const char *name, attrs_t *a, void *priv,
    scan_t *s);
void light_dump_head(FILE *out, light_t *lt);
void light_free(void *item);
void object_tint(object_t *obj, drgb_t *tint);
void lights_ahead(model_t *m, object_t *obj);
void illuminate(model_t *m, light_t *lt, vec_t *base, object_t *obj,
    drgb_t *pix);

/* spotlight.c */
extern const entity_t spotlight_entity;

/* projector.c */
extern const entity_t projector_entity;

/* accel/box.c */
void box_empty(box_t *b);
void box_grow(box_t *b, double by);
double box_area(const box_t *b);
double box_slack(double reach, const box_t *b);
float box_float_out(double v, int up);

/* accel/bvh.c */
int bvh_build(model_t *m, crew_t *crew);
int bvh_same(const struct bvh_type *a, const struct bvh_type *b);
void bvh_buffers(model_t *m, crew_t *crew);
struct lightbuf_type *bvh_light_buffer(const model_t *m, const vec_t *at,
    size_t left, crew_t *crew);
int bvh_covers(const struct bvh_type *bvh, const vec_t *base);
void bvh_free(struct bvh_type *bvh);
size_t bvh_bytes(const struct bvh_type *bvh);
int bvh_check(const model_t *m);
int bvh_root_split(const model_t *m, box_t kids[2]);
int bvh_depth(const model_t *m);
double bvh_reach(const struct bvh_type *bvh);
const box_t *bvh_bounds(const struct bvh_type *bvh);

/* accel/walk.c */
int bvh_box_test(const box_t *b, const vec_t *base, const vec_t *dir,
    double far);
int bvh_stores_nothing(const model_t *m, const object_t *obj,
    const vec_t *base, const vec_t *dir);
object_t *bvh_closest(model_t *m, vec_t *base, vec_t *dir, object_t *skip,
    double *dist);
object_t *bvh_any(model_t *m, const struct lightbuf_type *lb, vec_t *base,
    vec_t *dir, object_t *skip, double maxdist, double *dist);

/* accel/lbmake.c */
struct lightbuf_maker *lightbuf_maker_new(const object_t *objv, int nobj,
    const float (*balls)[4], double reach);
void lightbuf_maker_free(struct lightbuf_maker *mk);
int lightbuf_maker_check(const struct lightbuf_maker *mk);
struct lightbuf_type *lightbuf_make(struct lightbuf_maker *mk,
    const vec_t *at, size_t left, crew_t *crew);

/* accel/lightbuf.c */
void lightbuf_free(struct lightbuf_type *lb);
int lightbuf_lists(const struct lightbuf_type *lb, const vec_t *p,
    lb_lists_t *out);
int lightbuf_ray_lists(const struct lightbuf_type *lb, const vec_t *base,
    const vec_t *dir, lb_lists_t *out);
const vec_t *lightbuf_point(const struct lightbuf_type *lb);
size_t lightbuf_bytes(const struct lightbuf_type *lb);

/* raytrace.c */
object_t *find_closest_object(model_t *m, vec_t *base, vec_t *dir,
    object_t *last_hit, double *dist);
object_t *find_nearer_object(model_t *m, vec_t *base, vec_t *dir,
    object_t *last_hit, double far, double *dist);
void ray_trace(model_t *m, vec_t *base, vec_t *dir, drgb_t *pix,
    double total_dist, object_t *last_hit);
void ray_first_hits(model_t *m, vec_t *base, const vec_t *dirs, int n,
    first_hit_t *hits);
void ray_trace_first(model_t *m, vec_t *base, vec_t *dir, drgb_t *pix,
    const first_hit_t *h);

/* random.c */
void rng_seed(rng_t *g, unsigned int seed);
long rng_next(rng_t *g);
void rng_skip(rng_t *g, unsigned long long n);

/* crew.c */
crew_t *crew_start(int threads, int spin);
int crew_size(const crew_t *c);
void crew_run(crew_t *c, void (*job)(void *arg, int k), void *arg);
void crew_stop(crew_t *c);

/* image.c */
double jitter_width(int samples);
void make_pixel(model_t *m, int x, int y, const render_opts_t *opts,
    rng_t *g);
int make_image(model_t *m, const render_opts_t *opts, crew_t *crew);
int image_trace_pixel(model_t *m, int x, int y, const render_opts_t *opts,
    int full, const char *scene, FILE *out);

/* imagefile.c */
int image_write(camera_t *cam, const char *path, char *err);
int image_write_mask(camera_t *cam, const char *path, char *err);
int image_check_mask(const char *path, char *err);
int image_check_terminal(const char *path, char *err);
int image_check_output(const char *path, char *err);
int image_check_scene(const char *path, const char *scene, char *err);
void image_signal_cleanup(void);
int image_check_inputs(const char *path, const char *scene, model_t *m,
    char *err);

/* knife.c */
int knife_begin(model_t *m);
void knife_end(model_t *m);
void knife_bind(model_t *m);
void knife_camera(knife_t *k);
knife_t *knife_here(void);
void knife_edge(knife_t *k, const char *what, double margin, double bound);
void knife_trunc(knife_t *k, const char *what, double x, double bound,
    double lo, double hi);
double knife_mag(const vec_t *v);
void knife_pixel(knife_t *k);
void knife_ray(knife_t *k, const vec_t *base, double eb, double ed);
void knife_hit(knife_t *k, const object_t *obj, double et, double eh,
    double en);
double knife_point(const knife_t *k, const vec_t *h, double t, double et);
void knife_nearer(knife_t *k, const object_t *obj, double t,
    const object_t *near, double t0);
void knife_quantise(knife_t *k, const drgb_t *pix, quant_t q);
void knife_enter(knife_t *k, const object_t *obj, double total_dist,
    knife_save_t *ks);
void knife_scaled(knife_t *k, const drgb_t *unscaled, double total_dist);
void knife_child(knife_t *k, const object_t *obj, const knife_save_t *ks,
    double weight, double ed);
void knife_reflect(knife_t *k, const object_t *obj, const knife_save_t *ks);
void knife_pixel_done(knife_t *k, int samples, const drgb_t *pix, quant_t q);
void knife_leave(knife_t *k, const knife_save_t *ks);

/* progress.c */
void progress_start(progress_t *p, int on, int total);
void progress_update(progress_t *p, int done);
void progress_end(progress_t *p);
void progress_signal_clear(void);

/*
 * pixtrace.c.  The tracer calls these only when a pixel is traced (ray -p):
 * cold, so that the compiler keeps them out of the way of the render.
 */
#ifdef __GNUC__
#define COLD __attribute__((cold))
#else
#define COLD
#endif
int pixtrace_begin(model_t *m, int x, int y, const render_opts_t *opts,
    double jitter, int full, const char *scene, FILE *out);
int pixtrace_end(model_t *m, int x, int y, const render_opts_t *opts,
    const drgb_t *pix);
void pixtrace_sample(model_t *m, int i, int n, double sx, double sy,
    const vec_t *dir) COLD;
void pixtrace_sampled(model_t *m, int i, const drgb_t *sum) COLD;
void pixtrace_ray(model_t *m, int depth, const char *kind, const vec_t *base,
    const vec_t *dir, double total_dist) COLD;
void pixtrace_normal(model_t *m, int depth, const object_t *obj,
    const vec_t *n) COLD;
void pixtrace_cut(model_t *m, int depth, double total_dist) COLD;
void pixtrace_nothing(model_t *m, int depth) COLD;
void pixtrace_hit(model_t *m, int depth, object_t *obj, double dist,
    const drgb_t *ambient) COLD;
void pixtrace_light(model_t *m, const light_t *lt, double dist, double cosine,
    light_step_t step) COLD;
void pixtrace_shadow(model_t *m, const vec_t *start, const vec_t *ldir,
    double remaining, const object_t *occ, double close, shadow_step_t step,
    const drgb_t *emiss) COLD;
void pixtrace_note(model_t *m, const char *what, double value) COLD;
void pixtrace_lit(model_t *m, const drgb_t *diff, const drgb_t *emiss,
    double dist, const drgb_t *term, const drgb_t *glint, double spec,
    const drgb_t *pix) COLD;
void pixtrace_scaled(model_t *m, int depth, const drgb_t *unscaled,
    double total_dist, const drgb_t *scaled) COLD;
void pixtrace_mixed(model_t *m, int depth, double t, const drgb_t *tint,
    const drgb_t *mixed) COLD;
void pixtrace_reflected(model_t *m, int depth, const drgb_t *specular,
    const drgb_t *sum) COLD;
void pixtrace_gives(model_t *m, int depth, const drgb_t *colour) COLD;

#endif /* RAYHDRS_H */
