/*
 * tests/unit_rules.c - unit tests of the rules that the instructor's
 * images pinned last (docs/rules.md): what a revsurf's height rejection
 * leaves, and the anti-aliasing jitter width by sample count.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"
#include "rayfuncs.h"
#include "vector.h"
#include "tests/unit.h"

/*
 * What a height rejection leaves (docs/rules.md, "A revsurf's height
 * rejection"): the point and a NaN normal.  A reflection ray from that
 * state has a NaN direction and finds nothing, although a usable normal
 * there would send it to the plane "front"; a transmission ray, which
 * reads only the point, finds the plane "back" as before.  With the
 * linear scan and with the hierarchy (three far spheres make it more than
 * LINEAR_OBJECTS objects).
 */
void
test_revsurf_height_state(void)
{
	vec_t base = {0, 3.5, 5}, down = {0, 0, -1}, refdir, usable = {0, 0.6,
	    0.8}, at;
	model_t *m;
	object_t *obj, *front, *back, *found;
	double dist, z;
	char what[96];
	int linear;

	m = load(CAM "material d { ambient 1 1 1 specular 1 transparency 0.5 "
	    "diffuse 1 1 1 } revsurf r { material d surfer 2 base 0 0 -5 "
	    "direction 0 1 0 height 3 } plane front { material d normal 0 0 1 "
	    "point 0 0 -1 } plane back { material d normal 0 0 1 point 0 0 -10 "
	    "} sphere s1 { material d center 40 0 -5 radius 1 } sphere s2 { "
	    "material d center 40 4 -5 radius 1 } sphere s3 { material d "
	    "center 44 0 -5 radius 1 }");
	obj = nth_object(m, 0);
	front = nth_object(m, 1);
	back = nth_object(m, 2);
	for (linear = 1; linear >= 0; linear--) {
		m->linear = linear;
		check_num(linear ? "revsurf height state: rejected (-l)" :
		    "revsurf height state: rejected",
		    obj->hits(&base, &down, obj), "%.6f", "-1.000000");
		check_num("revsurf height state: point stored", obj->hitloc.y,
		    "%.3f", "3.500");
		check(isnan(obj->normal.x) && isnan(obj->normal.y) &&
		    isnan(obj->normal.z), "revsurf height state: normal",
		    "a number", "NaN");
		at = obj->hitloc;
		z = at.z;
		vec_reflect(object_normal(obj), &down, &refdir);
		found = find_closest_object(m, &obj->hitloc, &refdir, obj,
		    &dist);
		snprintf(what, sizeof(what), "revsurf height state: reflection "
		    "finds nothing%s", linear ? " (-l)" : "");
		check(found == NULL, what, found ? found->name : "NULL",
		    "NULL");
		check(isnan(refdir.x) && isnan(refdir.y) && isnan(refdir.z),
		    "revsurf height state: reflection direction", "a number",
		    "NaN");
		found = find_closest_object(m, &obj->hitloc, &down, obj, &dist);
		snprintf(what, sizeof(what), "revsurf height state: "
		    "transmission finds back%s", linear ? " (-l)" : "");
		check(found == back, what, found ? found->name : "NULL",
		    "back");
		check_exact("revsurf height state: transmission distance", dist,
		    (-10 - z) / -1.0);
		check(memcmp(&obj->hitloc, &at, sizeof(at)) == 0,
		    "revsurf height state: the scans leave the point", "moved",
		    "kept");
		/* The point with a usable normal: the mirror sees front. */
		obj->normal = usable;
		vec_reflect(object_normal(obj), &down, &refdir);
		found = find_closest_object(m, &obj->hitloc, &refdir, obj,
		    &dist);
		check(found == front, "revsurf height state: a usable normal's "
		    "reflection", found ? found->name : "NULL", "front");
		found = find_closest_object(m, &obj->hitloc, &down, obj, &dist);
		check(found == back, "revsurf height state: a usable normal's "
		    "transmission", found ? found->name : "NULL", "back");
		check_exact("revsurf height state: the same transmission "
		    "distance", dist, (-10 - z) / -1.0);
	}
	model_free(m);
}

/*
 * The jitter width by sample count (docs/rules.md, "Anti-aliasing"): 0.8
 * at 12 samples (aademo12), the course code's 1 at every other count,
 * among them 16 (aademo).
 */
void
test_jitter_width(void)
{
	static const int other[] = {1, 2, 4, 9, 11, 13, 16, 24, 1024};
	char what[64];
	size_t i;

	check_exact("jitter width at 12 samples", jitter_width(12), 0.8);
	for (i = 0; i < sizeof(other) / sizeof(other[0]); i++) {
		snprintf(what, sizeof(what), "jitter width at %d samples",
		    other[i]);
		check_exact(what, jitter_width(other[i]), 1);
	}
}

/*
 * The knife-edge tests (explain/knife.c): a decision within KNIFE_SAFETY
 * times its bound marks the pixel, one beyond it does not, a NaN margin
 * (which decides alike in every arithmetic) does not, a NaN bound does;
 * the first such decision is the one kept.  A truncation is a knife edge
 * only near an integer between lo and hi.
 */
void
test_knife_decisions(void)
{
	knife_t k;

	memset(&k, 0, sizeof(k));
	knife_edge(&k, "beyond", 4.1e-10, 1e-10);
	check(k.marked == 0, "knife: 4.1 bounds away is no knife edge", "", "");
	knife_edge(&k, "nan margin", NAN, 1);
	check(k.marked == 0, "knife: a NaN margin is no knife edge", "", "");
	knife_edge(&k, "first", -3.9e-10, 1e-10);
	knife_edge(&k, "second", 0, 1);
	check(k.marked == 2 && strcmp(k.why, "first") == 0,
	    "knife: 3.9 bounds away is one, and the first is named", k.why, "first");
	check_exact("knife: the margin kept", k.margin, -3.9e-10);
	memset(&k, 0, sizeof(k));
	knife_edge(&k, "nan bound", 1, NAN);
	check(k.marked == 1, "knife: a NaN bound knows nothing: a knife edge", "", "");
	memset(&k, 0, sizeof(k));
	knife_trunc(&k, "t", 255 - 2e-14, 1e-14, 1, 255);
	check(k.marked == 1, "knife: 255 v just below 255 is a knife edge", "", "");
	memset(&k, 0, sizeof(k));
	knife_trunc(&k, "t", 0.5, 1e-14, 1, 255);
	knife_trunc(&k, "t", 1e-17, 1e-14, 1, 255);
	knife_trunc(&k, "t", 256, 1e-14, 1, 255);
	knife_trunc(&k, "t", 17.5, 0.1, 1, 255);
	check(k.marked == 0, "knife: mid-way, 0 and 256 decide no byte", "", "");
}
