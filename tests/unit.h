/*
 * tests/unit.h - what the files of the unit tests share: the checks, which
 * tests/unit.c counts, the helpers that load a scene, and the tests that
 * tests/unit_accel.c, tests/unit_rules.c and tests/unit_build.c hold.
 */
#ifndef TESTS_UNIT_H
#define TESTS_UNIT_H

#include "ray.h"

/* A camera line for small scenes of the tests. */
#define CAM "camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 } "

void check(int ok, const char *what, const char *got, const char *want);
void check_vec(const char *what, const vec_t *v, const char *fmt,
    const char *want);
void check_num(const char *what, double x, const char *fmt, const char *want);
void check_exact(const char *what, double got, double want);
model_t *load(const char *text);
object_t *nth_object(model_t *m, int n);

/* tests/unit_accel.c */
void test_cull(void);
void test_plane_culls(void);
void test_view_constants(void);
void test_crew(void);
void test_bvh(void);
void test_lightbuf(void);
int bvh_bytes_of(const char *path);

/* tests/unit_rules.c */
void test_revsurf_height_state(void);
void test_jitter_width(void);
void test_knife_decisions(void);

/* tests/unit_build.c */
void test_arith(void);
int parse_rate(const char *path);
void test_scan_strtod(void);
void test_dump_fixed(void);
void test_dump_lines(void);
void test_png(void);

#endif /* TESTS_UNIT_H */
