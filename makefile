# makefile for ray, the CpSc 102 ray tracer, and ppmdiff.
#
#   make            build ./ray and ./ppmdiff
#   make test       the quick tests (about a minute): the suite natively and
#                   under ASan + UBSan, side by side (also: make check)
#   make test-full  every test: the whole suite natively, under the
#                   sanitizers, a subset under valgrind, the double build,
#                   ThreadSanitizer, the arithmetic against gcc's x87 build,
#                   the suite on a clang build and on an aarch64 build
#                   under qemu (CI runs it)
#   make test-arm   the aarch64 build under qemu-user: needs Debian's
#                   gcc-aarch64-linux-gnu and qemu-user (CROSS_CC, QEMU)
#   make test-plain the suite once, natively
#   make refcheck   compare with the reference images in REFS=DIR (and
#                   write the report refcheck/index.html)
#   make tar        sphere.tar.gz, to hand in with sendlab.102.<section> 4
#   make bench      print speed figures
#   make install    ray, ppmdiff and their man pages into $(DESTDIR)$(PREFIX)
#                   (PREFIX=/usr/local); make uninstall removes them
#   make fuzz       build the libFuzzer harness (docs/fuzzing.md)
#   make clean
#
# CC, CFLAGS and LDFLAGS (and LD, OBJCOPY, TWIN) may be set on the command
# line.  The flags keep the images bit-identical across machines: no
# -ffast-math, no FMA contraction.

CC      = gcc
# -O3, but without the vectorizer of straight-line code (SLP): it packs
# pairs of doubles that the x87 code has just stored one by one into one
# 16-byte load, which the processor cannot take from the two stores in
# flight, and waits for memory instead (docs/bench.md, 2026-12-25 b).
CFLAGS  = -O3 -g -fno-tree-slp-vectorize
LDFLAGS =
LDLIBS  = -lm -pthread
STRICT  = -std=c99 -Wall -Wextra -pedantic -ffp-contract=off -pthread

# The arithmetic (docs/arithmetic.md): the reference machine's x87 extended
# precision, each of the course's expressions in a 64-bit significand and
# rounded to double where it is stored.  The code says where (ext_t, ray.h),
# so ARITH=x87, the default wherever long double is the x87's format, needs
# no flag: gcc and clang alike compile everything else in their default
# arithmetic (SSE2 on x86-64).  ARITH=387 is gcc's own x87 evaluation of
# every expression (-mfpmath=387 -fexcess-precision=standard), which make
# test-arith compares the pictures with; ARITH=double builds ext_t as double,
# as on a machine without the x87.  The flags are kept out of CFLAGS so that
# setting CFLAGS does not lose them; the tests check the result, not the flags.
X87_OK := $(shell printf '\043include <float.h>\nint x[LDBL_MANT_DIG == 64 ? 1 : -1];\n' | \
            $(CC) -x c -c -o /dev/null - 2>/dev/null && echo yes)
ARITH  = $(if $(X87_OK),x87,double)
ARITH_FLAGS_x87    =
ARITH_FLAGS_387    = -mfpmath=387 -fexcess-precision=standard
ARITH_FLAGS_double = -DRAY_EXT_DOUBLE
ARITH_FLAGS = $(ARITH_FLAGS_$(ARITH))
ALL_CFLAGS = $(STRICT) $(CFLAGS) $(ARITH_FLAGS)
# The test runner expects the arithmetic the makefile chose (387 computes
# the same as x87).
export RAY_ARITH := $(if $(filter 387,$(ARITH)),x87,$(ARITH))
# The twin (docs/arithmetic.md): a build of ARITH=x87 holds the double
# arithmetic too, for ray -A double.  Every object of the renderer is
# compiled a second time with ARITH=double's flags into $(B)twin/, main.c's
# main renamed ray_double_main; ld -r joins them into one object, and
# objcopy makes every symbol of it but ray_double_main local, so that it
# links beside the x87 objects with no clash.  Not for ARITH=387, gcc's
# x87 build that the tests compare with (a twin there would be the same
# double code again, at twice the compile time), nor ARITH=double.  TWIN=
# (empty) builds an x87 ray without it; LD and OBJCOPY are binutils', for
# gcc's and clang's objects alike.
TWIN    = $(if $(filter x87,$(ARITH)),yes)
LD      = ld
OBJCOPY = objcopy
TWIN_CFLAGS = $(STRICT) $(CFLAGS) $(ARITH_FLAGS_double)
# Where the programs go: empty for the top folder, where the course and the
# grader run ./ray and ./ppmdiff; the other builds name a folder of build/
# (the sanitizer build P=build/san/).  The objects, the dependency files
# and the test programs go to B: build/, or that folder.
P =
B = $(if $(P),$(P),build/)
# (after B: a rule's target is expanded where it is read)
# Where make install puts the programs and the man pages.
PREFIX  = /usr/local
BINDIR  = $(PREFIX)/bin
MANDIR  = $(PREFIX)/share/man/man1
INSTALL = install
MANPAGES = man/ray.1 man/ppmdiff.1

# The renderer's modules; main.c only wires them.  The course's files are
# at the top; what the course never had is in folders: accel/ (the
# hierarchy, boxes, light buffers and culls, which -l bypasses), threads/
# (the threads of a render and its progress line), out/ (PNG, which file a
# name is), explain/ (ray -p, the story of one pixel), cmd/ (the command
# lines' option parser), tools/ (ppmdiff and the Python tools), man/.
LIBSRC = scan.c model.c dump.c list.c camera.c material.c object.c light.c \
         spotlight.c projector.c sphere.c plane.c tplane.c frame.c \
         fplane.c texplane.c triangle.c revsurf.c texture.c ppmread.c \
         raytrace.c random.c image.c \
         accel/box.c accel/bvh.c accel/walk.c accel/lightbuf.c accel/lbmake.c \
         accel/cull.c \
         threads/crew.c threads/progress.c out/fileid.c out/png.c \
         out/pngread.c out/imagefile.c cmd/opts.c \
         explain/pixtrace.c explain/knife.c
LIBOBJ = $(LIBSRC:%.c=$(B)%.o)
TWIN_OBJ = $(if $(TWIN),$(B)twin.o)
KNIFE_OBJ = $(B)knife.o
HEADERS = ray.h rayhdrs.h rayfuncs.h tracer.h vector.h accel/bvh.h accel/lightbuf.h

SANITIZE = -fsanitize=address,undefined,float-cast-overflow,float-divide-by-zero \
           -fno-sanitize-recover=all
VALGRIND = valgrind -q --error-exitcode=99 --leak-check=full \
           --errors-for-leak-kinds=definite,indirect

.PHONY: FORCE all test check test-full test-plain test-san test-valgrind test-double test-tsan test-o0 tar bench clean \
        test-arith test-clang test-arm \
        refcheck fuzz install uninstall

all: $(P)ray $(P)ppmdiff

PPMDIFF_OBJ = $(B)tools/ppmdiff.o $(B)ppmread.o $(B)out/fileid.o $(B)out/png.o \
              $(B)out/pngread.o $(B)cmd/opts.o

$(P)ray: $(B)main.o $(LIBOBJ) $(KNIFE_OBJ) $(TWIN_OBJ)
	$(CC) $(LDFLAGS) -o $@ $(B)main.o $(LIBOBJ) $(KNIFE_OBJ) $(TWIN_OBJ) $(LDLIBS)

# The twin: the double renderer as one object whose only global symbol is
# ray_double_main (its references to libc and libm stay undefined, for the
# final link).
$(B)twin.o: $(B)twin/main.o $(LIBSRC:%.c=$(B)twin/%.o) $(B)twinknife.o
	@$(BINUTILS)
	$(call blob,ray_double_main)

# The knife edges' copies of the renderer (ray -k, ray -p), of this
# arithmetic and of the twin's: compiled with RAY_KNIFE, main.c's main
# renamed ray_knife_main, joined as the twin is (docs/knife-edges.md).
$(B)knife.o: $(B)knife/main.o $(LIBSRC:%.c=$(B)knife/%.o)
	@$(BINUTILS)
	$(call blob,ray_knife_main)

$(B)twinknife.o: $(B)twinknife/main.o $(LIBSRC:%.c=$(B)twinknife/%.o)
	@$(BINUTILS)
	$(call blob,ray_knife_main)

$(B)knife/main.o: main.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -DRAY_KNIFE -Dmain=ray_knife_main -I. -MMD -MP -c -o $@ $<

$(B)knife/%.o: %.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -DRAY_KNIFE -I. -MMD -MP -c -o $@ $<

$(B)twinknife/main.o: main.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(TWIN_CFLAGS) -DRAY_KNIFE -Dmain=ray_knife_main -I. -MMD -MP -c -o $@ $<

$(B)twinknife/%.o: %.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(TWIN_CFLAGS) -DRAY_KNIFE -I. -MMD -MP -c -o $@ $<

# $(call blob,MAIN): join the prerequisites into the target, one object
# (ld -r) whose only global symbol is MAIN; its references to libc and libm
# stay undefined, for the final link.
BINUTILS = command -v $(LD) >/dev/null && command -v $(OBJCOPY) >/dev/null || { \
	echo "make: ray's second renderers (-A double, -k) need binutils' $(LD) and $(OBJCOPY)"; \
	exit 1; }
blob = $(LD) -r -d -o $@.tmp $^ && $(OBJCOPY) -G $(1) $@.tmp $@ && rm -f $@.tmp

$(B)twin/main.o: main.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(TWIN_CFLAGS) -DRAY_TWIN -Dmain=ray_double_main -I. -MMD -MP -c -o $@ $<

$(B)twin/%.o: %.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(TWIN_CFLAGS) -I. -MMD -MP -c -o $@ $<

# main.c of a build with the twin knows it is there (RAY_TWIN).
$(B)main.o: main.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(if $(TWIN),-DRAY_TWIN) -I. -MMD -MP -c -o $@ $<

$(P)ppmdiff: $(PPMDIFF_OBJ)
	$(CC) $(LDFLAGS) -o $@ $(PPMDIFF_OBJ) $(LDLIBS)

UNIT_OBJ = $(B)tests/unit.o $(B)tests/unit_accel.o $(B)tests/unit_rules.o $(B)tests/unit_build.o

$(B)tests/unit: $(UNIT_OBJ) $(LIBOBJ)
	$(CC) $(LDFLAGS) -o $@ $(UNIT_OBJ) $(LIBOBJ) $(LDLIBS)

# The fuzz harness as a plain program that replays files (make test).
$(B)tests/fuzz/replay: $(B)tests/fuzz/replay.o $(LIBOBJ)
	$(CC) $(LDFLAGS) -o $@ $(B)tests/fuzz/replay.o $(LIBOBJ) $(LDLIBS)

$(B)tests/fuzz/replay.o: tests/fuzz/fuzz.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -DFUZZ_REPLAY_MAIN -I. -MMD -MP -c -o $@ $<

$(B)%.o: %.c $(B).cflags
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -I. -MMD -MP -c -o $@ $<

# The compiler and flags of the last build: objects are remade when they change
# (make ARITH=double after make, for one, or TWIN=).
CFLAGS_SEEN = $(CC) $(ALL_CFLAGS) $(if $(TWIN),twin)
$(B).cflags: FORCE
	@mkdir -p $(dir $@)
	@echo '$(CFLAGS_SEEN)' | cmp -s - $@ || echo '$(CFLAGS_SEEN)' > $@
FORCE:

# The tarball holds what builds ./ray and ./ppmdiff, not the tests and the
# tools: there the test targets say so instead of failing on a missing file.
ifeq ($(wildcard tests/run.py),)
test check test-full test-plain test-san test-valgrind test-double test-tsan test-o0 \
test-arith test-clang test-arm refcheck bench:
	@echo "make $@: the tests are not part of the hand-in; run them in a clone of the project"
	@exit 1
else
# make test, the one a student runs often (about a minute): the native
# suite and the sanitizer suite side by side on two cores, with the
# generated corpus and the mode comparisons sampled.  make test-full: every
# case natively and under the sanitizers, valgrind, the double build and
# ThreadSanitizer (CI runs both).  Each run adds its counts to a results
# file; the last line adds them up.
SAN_FLAGS = P=build/san/ CFLAGS="-O1 -g $(SANITIZE)" LDFLAGS="$(SANITIZE)"
SAN_BUILD = build/san/ray build/san/ppmdiff build/san/tests/unit build/san/tests/fuzz/replay
TSAN = -fsanitize=thread
# What the quick sanitizer run needs: the malformed cases go through the
# fuzz harness (one process for all of them), the messages are checked
# natively; the pixel traces of every sixth golden scene.
SAN_QUICK = unit golden cli ppmdiff png fuzz modes pixel twin knife
# The double build, which the twin section compares ray -A double with.
DOUBLE_REF = $(MAKE) -s P=build/double/ ARITH=double build/double/ray

test check: all $(B)tests/unit $(B)tests/fuzz/replay
	@$(MAKE) -s $(SAN_FLAGS) $(SAN_BUILD)
	@$(DOUBLE_REF)
	@rm -f .test-results
	@( CORPUS_EVERY=4 MODES_EVERY=6 KNIFE_EVERY=3 RESULTS_FILE=$(CURDIR)/.test-results \
	    python3 tests/run.py > .test-native.log 2>&1 ) & \
	RAY_BUILD=build/san ASAN_OPTIONS=detect_leaks=1 MODES_EVERY=30 PIXEL_EVERY=6 KNIFE_EVERY=15 \
	    RESULTS_FILE=$(CURDIR)/.test-results python3 tests/run.py $(SAN_QUICK) \
	    > .test-san.log 2>&1; wait; \
	echo '== native (corpus and modes sampled)'; cat .test-native.log; \
	echo '== ASan + UBSan'; cat .test-san.log; rm -f .test-*.log
	@python3 tests/run.py --total .test-results 2

test-full:
	@rm -f .test-results
	-@$(MAKE) --no-print-directory test-plain RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-san RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-valgrind RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-double RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-tsan RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-o0 RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-arith RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-clang RESULTS_FILE=$(CURDIR)/.test-results
	-@$(MAKE) --no-print-directory test-arm RESULTS_FILE=$(CURDIR)/.test-results
	@python3 tests/run.py --total .test-results 9

test-plain: all $(B)tests/unit $(B)tests/fuzz/replay
	@$(DOUBLE_REF)
	RESULTS_FILE=$(RESULTS_FILE) python3 tests/run.py

# The whole suite again with ASan and UBSan: any report fails it (the
# generated corpus, 100 ms a process under ASan, one case in five).
test-san:
	$(MAKE) -s $(SAN_FLAGS) $(SAN_BUILD)
	@$(DOUBLE_REF)
	RAY_BUILD=build/san ASAN_OPTIONS=detect_leaks=1 CORPUS_EVERY=5 \
	    RESULTS_FILE=$(RESULTS_FILE) python3 tests/run.py

# A subset under valgrind (it is some 50 times slower): any error fails it.
# valgrind simulates x87 with 64-bit doubles, so the pictures are those of
# the double arithmetic: RAY_ARITH=double skips the golden images that
# depend on it (tests/arith-dependent.txt) and the unit test expects it.
# The modes run the threads under valgrind too.
test-valgrind: all $(B)tests/unit $(B)tests/fuzz/replay
	RAY_WRAP="$(VALGRIND)" RAY_ARITH=double CORPUS_EVERY=25 MODES_EVERY=50 \
	    RESULTS_FILE=$(RESULTS_FILE) \
	    python3 tests/run.py unit golden errors corpus cli png fuzz modes knife

# The suite against a build in double arithmetic, as on a machine without
# x87 (make ARITH=double): everything but the arithmetic-dependent pictures.
test-double:
	$(MAKE) -s P=build/double/ ARITH=double build/double/ray \
	    build/double/ppmdiff build/double/tests/unit build/double/tests/fuzz/replay
	RAY_BUILD=build/double RAY_ARITH=double MODES_EVERY=10 \
	    RESULTS_FILE=$(RESULTS_FILE) \
	    python3 tests/run.py unit golden errors cli ppmdiff logs modes pixel twin knife

# The reference arithmetic is in the code, not in the flags (docs/arithmetic.md):
# gcc's dump of its x87 build (every expression extended, ARITH=387, in
# build/387/) has the extended operations that the code writes in ext_t, and
# the pictures are those of that build (tests/arith.py); test-clang runs the
# suite and that comparison on a clang build.  Where gcc cannot build the x87
# arithmetic, the section says what it skips.
X87_REF = echo 'int x;' | gcc -mfpmath=387 -x c -c -o /dev/null - 2>/dev/null && \
	$(MAKE) -s P=build/387/ CC=gcc ARITH=387 CFLAGS="-O2 -g" build/387/ray;
test-arith: all
	@$(X87_REF) true
	RESULTS_FILE=$(RESULTS_FILE) python3 tests/run.py arith

test-clang:
	@$(X87_REF) true
	$(MAKE) -s P=build/clang/ CC=clang build/clang/ray build/clang/ppmdiff \
	    build/clang/tests/unit build/clang/tests/fuzz/replay
	@$(DOUBLE_REF)
	RAY_BUILD=build/clang MODES_EVERY=3 ARITH_EVERY=3 KNIFE_EVERY=3 RESULTS_FILE=$(RESULTS_FILE) \
	    python3 tests/run.py unit golden errors cli ppmdiff modes pixel twin knife arith

# The portable build where it runs: ray, ppmdiff and the test programs
# cross-built for aarch64 into build/arm/ and run under qemu-user, named
# as RAY_EMU (a container may have no binfmt entry for aarch64 binaries).
# Linked statically, so that qemu needs no aarch64 loader and libc (-L).
# long double is IEEE quad there, so ARITH is double (the X87_OK probe
# fails; ray -V and the unit test check it): IEEE double without
# contraction rounds alike everywhere, so every picture must be the native
# double build's, byte for byte: the golden ones that depend on the
# arithmetic are compared with build/double's (RAY_DOUBLE_BUILD), and the
# section double renders the instructor's scenes and random ones with
# both.  qemu is some 20 times slower: the modes and the random scenes
# are sampled.  Without the cross compiler or qemu it fails, saying so.
CROSS_CC = aarch64-linux-gnu-gcc
QEMU     = qemu-aarch64
ARM_SECTIONS = unit golden errors cli ppmdiff png fuzz modes pixel double
test-arm:
	@for p in $(CROSS_CC) $(QEMU); do command -v $$p >/dev/null || { echo "make test-arm: \
	no $$p here (Debian: apt-get install gcc-aarch64-linux-gnu qemu-user)"; exit 1; }; done
	$(MAKE) -s P=build/double/ ARITH=double build/double/ray build/double/ppmdiff
	$(MAKE) -s P=build/arm/ CC=$(CROSS_CC) LD=$(CROSS_CC:%gcc=%ld) \
	    OBJCOPY=$(CROSS_CC:%gcc=%objcopy) LDFLAGS=-static build/arm/ray \
	    build/arm/ppmdiff build/arm/tests/unit build/arm/tests/fuzz/replay
	RAY_BUILD=build/arm RAY_EMU=$(QEMU) RAY_ARITH=double RAY_DOUBLE_BUILD=build/double \
	    MODES_EVERY=30 ARITH_EVERY=5 RESULTS_FILE=$(RESULTS_FILE) \
	    python3 tests/run.py $(ARM_SECTIONS)

# The pictures do not depend on the optimisation level (C99 rounds at every
# store, and so does -fexcess-precision=standard): the golden images at -O0,
# and the twin's against the double build at the default flags.
test-o0:
	$(MAKE) -s P=build/o0/ CFLAGS="-O0 -g" build/o0/ray build/o0/ppmdiff
	@$(DOUBLE_REF)
	RAY_BUILD=build/o0 RESULTS_FILE=$(RESULTS_FILE) python3 tests/run.py golden twin

# ThreadSanitizer on the threaded renders (-t 2 in the modes section, and
# the threads counting their rows for the progress line; the twin's threads).
test-tsan:
	$(MAKE) -s P=build/tsan/ CFLAGS="-O1 -g $(TSAN)" LDFLAGS="$(TSAN)" \
	    build/tsan/ray build/tsan/ppmdiff
	@$(DOUBLE_REF)
	RAY_BUILD=build/tsan TSAN_OPTIONS="halt_on_error=1 exitcode=66" \
	    MODES_EVERY=10 KNIFE_EVERY=30 RESULTS_FILE=$(RESULTS_FILE) python3 tests/run.py modes progress twin knife

# The instructor's scenes against their reference images (tools/refcheck.py):
# REFS=DIR names the folder of the instructor's test set, for make refcheck
# and for the tests that use it (make test REFS=DIR); without it, the one
# beside the project.
REFS = ../shared/course-refs/mp3
export RAY_REFS = $(abspath $(REFS))
refcheck: all
	@test -d '$(REFS)' || { echo "make refcheck: no reference folder '$(REFS)': give the \
	instructor's test set (NAME.txt with NAME.ppm) as make refcheck REFS=DIR"; exit 2; }
	python3 tools/refcheck.py $(REFS)

# Speed figures (tools/bench.py): they print numbers, they test nothing.
bench: all
	python3 tools/bench.py
endif

# The programs and the man pages, under DESTDIR (for packaging) and PREFIX.
# grade goes with the two modules it imports into LIBDIR, and is linked
# from BINDIR by a relative link (it finds them beside its real path).
LIBDIR  = $(PREFIX)/lib/ray
GRADE   = tools/grade tools/pnm.py tools/report.py
install: all
	$(INSTALL) -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MANDIR) $(DESTDIR)$(LIBDIR)
	$(INSTALL) -m 755 ray ppmdiff $(DESTDIR)$(BINDIR)
	$(INSTALL) -m 644 $(MANPAGES) $(DESTDIR)$(MANDIR)
	$(INSTALL) -m 755 tools/grade $(DESTDIR)$(LIBDIR)
	$(INSTALL) -m 644 tools/pnm.py tools/report.py $(DESTDIR)$(LIBDIR)
	ln -sf "$$(realpath -m --relative-to=$(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR))/grade" \
	    $(DESTDIR)$(BINDIR)/grade

uninstall:
	rm -f $(DESTDIR)$(BINDIR)/ray $(DESTDIR)$(BINDIR)/ppmdiff $(DESTDIR)$(BINDIR)/grade
	rm -f $(MANPAGES:man/%=$(DESTDIR)$(MANDIR)/%)
	rm -f $(GRADE:tools/%=$(DESTDIR)$(LIBDIR)/%)
	-rmdir $(DESTDIR)$(LIBDIR) 2>/dev/null

# The submission: everything needed to build, in sphere.tar.gz.
TARFILES = makefile $(HEADERS) main.c $(LIBSRC) tools/ppmdiff.c $(MANPAGES) README.md scenes
tar: sphere.tar.gz
sphere.tar.gz: $(TARFILES)
	tar -czf $@ $(TARFILES)

clean:
	rm -rf ray ppmdiff build sphere.tar.gz .test-results .test-*.log refcheck

-include $(wildcard $(B)*.d $(B)*/*.d $(B)twin/*/*.d $(B)knife/*/*.d \
	$(B)twinknife/*/*.d $(B)tests/fuzz/*.d)
-include tests/fuzz/fuzz.mk
