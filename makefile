# makefile for ray, the CpSc 102 ray tracer, and ppmdiff.
#
#   make            build ./ray and ./ppmdiff
#   make test       every test: the suite, then again under ASan + UBSan,
#                   then a subset under valgrind (also: make check)
#   make test-plain the suite once, natively (the quick one)
#   make refcheck   compare with the reference images in REFS=DIR (and
#                   write the report refcheck/index.html)
#   make tar        sphere.tar.gz, to hand in with sendlab.102.<section> 4
#   make bench      print speed figures
#   make fuzz       build the libFuzzer harness (see README)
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
# Where objects and programs go: empty for the top folder (the course's
# habit); the sanitizer build uses build-san/.
P =

# The renderer's modules; main.c only wires them.
LIBSRC = scan.c model.c list.c camera.c material.c object.c light.c \
         spotlight.c projector.c sphere.c plane.c tplane.c frame.c \
         fplane.c texplane.c triangle.c revsurf.c texture.c ppmread.c \
         raytrace.c random.c image.c png.c
LIBOBJ = $(LIBSRC:%.c=$(P)%.o)
HEADERS = ray.h rayhdrs.h rayfuncs.h vector.h

SANITIZE = -fsanitize=address,undefined,float-cast-overflow,float-divide-by-zero \
           -fno-sanitize-recover=all
VALGRIND = valgrind -q --error-exitcode=99 --leak-check=full \
           --errors-for-leak-kinds=definite,indirect

.PHONY: all test check test-plain test-san test-valgrind tar bench clean \
        refcheck fuzz

all: $(P)ray $(P)ppmdiff

$(P)ray: $(P)main.o $(LIBOBJ)
	$(CC) $(LDFLAGS) -o $@ $(P)main.o $(LIBOBJ) $(LDLIBS)

$(P)ppmdiff: $(P)ppmdiff.o $(P)ppmread.o $(P)png.o
	$(CC) $(LDFLAGS) -o $@ $(P)ppmdiff.o $(P)ppmread.o $(P)png.o $(LDLIBS)

$(P)tests/unit: $(P)tests/unit.o $(LIBOBJ)
	$(CC) $(LDFLAGS) -o $@ $(P)tests/unit.o $(LIBOBJ) $(LDLIBS)

# The fuzz harness as a plain program that replays files (make test).
$(P)tests/fuzz/replay: $(P)tests/fuzz/replay.o $(LIBOBJ)
	$(CC) $(LDFLAGS) -o $@ $(P)tests/fuzz/replay.o $(LIBOBJ) $(LDLIBS)

$(P)tests/fuzz/replay.o: tests/fuzz/fuzz.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -DFUZZ_REPLAY_MAIN -I. -MMD -MP -c -o $@ $<

$(P)%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -I. -MMD -MP -c -o $@ $<

# Each run adds its counts to .test-results; the last line adds them up.
test check:
	@rm -f .test-results
	-@$(MAKE) --no-print-directory test-plain RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-san RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-valgrind RESULTS_FILE=$(CURDIR)/.test-results
	@python3 tests/run.py --total .test-results

test-plain: all tests/unit tests/fuzz/replay
	RESULTS_FILE=$(RESULTS_FILE) python3 tests/run.py

# The whole suite again with ASan and UBSan: any report fails it.
test-san:
	$(MAKE) -s P=build-san/ CFLAGS="-O1 -g $(SANITIZE)" \
	    LDFLAGS="$(SANITIZE)" build-san/ray build-san/ppmdiff build-san/tests/unit \
	    build-san/tests/fuzz/replay
	RAY_BUILD=build-san ASAN_OPTIONS=detect_leaks=1 RESULTS_FILE=$(RESULTS_FILE) \
	    python3 tests/run.py

# A subset under valgrind (it is some 50 times slower): any error fails it.
test-valgrind: all tests/unit tests/fuzz/replay
	RAY_WRAP="$(VALGRIND)" CORPUS_EVERY=25 RESULTS_FILE=$(RESULTS_FILE) \
	    python3 tests/run.py unit golden errors corpus cli png fuzz

# The instructor's scenes against their reference images (tests/refcheck.py).
REFS = ../shared/course-refs/mp3
refcheck: all
	python3 tests/refcheck.py $(REFS)

# Speed figures (tests/bench.py): they print numbers, they test nothing.
bench: all
	python3 tests/bench.py

# The submission: everything needed to build, in sphere.tar.gz.
TARFILES = makefile $(HEADERS) main.c $(LIBSRC) ppmdiff.c README.md scenes
tar: sphere.tar.gz
sphere.tar.gz: $(TARFILES)
	tar -czf $@ $(TARFILES)

clean:
	rm -rf ray ppmdiff tests/unit *.o *.d tests/*.o tests/*.d sphere.tar.gz .test-results \
	    tests/fuzz/replay tests/fuzz/*.o tests/fuzz/*.d \
	    build-san build-fuzz refcheck

-include $(wildcard $(P)*.d $(P)tests/*.d $(P)tests/fuzz/*.d)
-include tests/fuzz/fuzz.mk
