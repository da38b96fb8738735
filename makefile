# makefile for ray, the CpSc 102 ray tracer, and ppmdiff.
#
#   make            build ./ray and ./ppmdiff
#   make test       run every test (also: make check)
#   make tar        sphere.tar.gz, to hand in with sendlab.102.<section> 4
#   make bench      print speed figures
#   make refcheck   compare with the reference images in REFS=DIR
#   make clean
#
# CC, CFLAGS and LDFLAGS may be set on the command line.  The flags keep the
# images bit-identical across machines: no -ffast-math, no FMA contraction.

CC      = gcc
CFLAGS  = -O2 -g
LDFLAGS =
LDLIBS  = -lm
STRICT  = -std=c99 -Wall -Wextra -pedantic -ffp-contract=off
ALL_CFLAGS = $(STRICT) $(CFLAGS)

# The renderer's modules; main.c only wires them.
LIBSRC = scan.c model.c list.c camera.c material.c object.c light.c \
         spotlight.c projector.c sphere.c plane.c tplane.c frame.c \
         fplane.c texplane.c triangle.c revsurf.c texture.c ppmread.c \
         raytrace.c random.c image.c
LIBOBJ = $(LIBSRC:.c=.o)
HEADERS = ray.h rayhdrs.h rayfuncs.h vector.h

.PHONY: all test check tar bench clean refcheck

all: ray ppmdiff

ray: main.o $(LIBOBJ)
	$(CC) $(LDFLAGS) -o $@ main.o $(LIBOBJ) $(LDLIBS)

ppmdiff: ppmdiff.o ppmread.o
	$(CC) $(LDFLAGS) -o $@ ppmdiff.o ppmread.o $(LDLIBS)

tests/unit: tests/unit.o $(LIBOBJ)
	$(CC) $(LDFLAGS) -o $@ tests/unit.o $(LIBOBJ) $(LDLIBS)

%.o: %.c
	$(CC) $(ALL_CFLAGS) -I. -MMD -MP -c -o $@ $<

test check: all tests/unit
	python3 tests/run.py

# The instructor's scenes against their reference images (tests/refcheck.py).
REFS = ../shared/course-refs/mp3
refcheck: all
	python3 tests/refcheck.py $(REFS)

# The submission: everything needed to build, in sphere.tar.gz.
TARFILES = makefile $(HEADERS) main.c $(LIBSRC) ppmdiff.c README.md scenes
tar: sphere.tar.gz
sphere.tar.gz: $(TARFILES)
	tar -czf $@ $(TARFILES)

clean:
	rm -f ray ppmdiff tests/unit *.o *.d tests/*.o tests/*.d sphere.tar.gz

-include $(wildcard *.d tests/*.d)
