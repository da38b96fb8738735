#!/usr/bin/env python3
"""tests/run.py - the test runner of ray: make test runs it.  It drives the
sections, which live in tests/sec_*.py and share tests/harness.py.

Sections (all by default; name some to run only those):
  unit     the C unit tests (build/tests/unit): vectors, camera, hits, quantisation
  golden   every scenes/NAME.txt rendered and compared with tests/golden/NAME.ppm
  errors   every malformed scene in tests/bad: exact message, exit 1, no image
  corpus   the generated malformed scenes of tests/gen_bad.py, checked likewise
  cli      the command line: usage, stdin/stdout, missing files, write errors,
           outputs that are inputs, standard output on a terminal
  ppmdiff  ppmdiff's reading, report and exit codes
  png      PNG output of ray and ppmdiff -o, decoded by the test's own decoder
  refcheck tools/refcheck.py and its report on a small REFS folder made of scenes/
  fuzz     the fuzz harness replays scenes/, the malformed cases and tests/fuzz/findings
  logs     the model dump against the instructor's logs (../shared/course-refs)
  tarball  make tar, unpack in an empty folder, build, render, compare
  modes    the hierarchy and threads against the linear scan (-l): byte-identical
  man      the man pages: groff -ww and mandoc -Tlint clean, every option in them
  install  make install and make uninstall into a temporary DESTDIR
  grade    the grader on made-up submissions: exact, broken, hostile, unsafe
  pixel    ray -p X,Y: on every golden scene the trace's last line is the
           picture's pixel; the kinds of rays and cuts; bad -p values
  progress the progress line of a long render, under a pseudo-terminal and without
  knife    ray -k: every pixel where the x87 and double renders differ is on
           both masks (instructor, golden, random scenes); the masks' size
  twin     ray -A x87|double: the double arithmetic of an x87 build is build/double's
           (make ARITH=double), byte for byte, on every golden scene, with options and
           in traces; -V lists the arithmetics; an arithmetic a build lacks is refused
  arith    only when named: the extended operations of gcc's x87 build are the
           ext_t ones, and the pictures are those of the x87 build (build/387)
           on every golden, instructor and random scene (tests/arith.py)
  double   only when named: a build in double (the aarch64 one) against the
           native double build (RAY_DOUBLE_BUILD): the same bytes on every
           instructor scene and random scenes (every ARITH_EVERY-th)

Set RAY_WRAP to run every ray command under a wrapper, for example
RAY_WRAP="valgrind -q --error-exitcode=99 --leak-check=full", RAY_BUILD to
test the programs of another build folder (build/san), RAY_EMU to run all
of that build's programs under an emulator (qemu-aarch64), RAY_DOUBLE_BUILD
to compare the golden pictures that depend on the arithmetic with that
native double build's (build/double) instead of skipping them, CORPUS_EVERY=N to
run only every N-th case of the generated corpus, PIXEL_EVERY=N to trace the
pixels of every N-th golden scene and options only.
Ends with the line "N passed, M failed"; exits 1 when anything failed.
"""
import os
import sys

from harness import RESULTS, RESULTS_FILE
import sec_arith
import sec_cli
import sec_grade
import sec_knife
import sec_package
import sec_pixel
import sec_png
import sec_refcheck
import sec_scenes

SECTIONS = [('unit', sec_scenes.test_unit), ('golden', sec_scenes.test_golden),
            ('errors', sec_scenes.test_errors), ('corpus', sec_scenes.test_corpus),
            ('cli', sec_cli.test_cli), ('ppmdiff', sec_png.test_ppmdiff), ('png', sec_png.test_png),
            ('refcheck', sec_refcheck.test_refcheck), ('fuzz', sec_scenes.test_fuzz),
            ('logs', sec_scenes.test_logs), ('tarball', sec_package.test_tarball),
            ('man', sec_package.test_man), ('install', sec_package.test_install),
            ('modes', sec_scenes.test_modes), ('grade', sec_grade.test_grade),
            ('pixel', sec_pixel.test_pixel), ('progress', sec_pixel.test_progress),
            ('knife', sec_knife.test_knife), ('twin', sec_arith.test_twin),
            ('arith', sec_arith.test_arith), ('double', sec_arith.test_double)]
# Sections run only when named (make test-arith, test-clang and test-arm name them).
ON_DEMAND = ('arith', 'double')


def total(path, want):
    """Add up the counts that the want runs of make test left in path, and print them."""
    runs = [tuple(map(int, l.split())) for l in open(path) if l.strip()] if os.path.exists(path) else []
    p = sum(r[0] for r in runs)
    f = sum(r[1] for r in runs)
    if len(runs) != want:
        f += 1
        print('FAIL make test: %d of its %d runs reported' % (len(runs), want))
    print('all %d runs together:' % want)
    print('%d passed, %d failed' % (p, f))
    return 1 if f else 0


def main():
    """Run the sections named on the command line, or all; or add up make test's runs (--total)."""
    if sys.argv[1:2] == ['--total']:
        return total(sys.argv[2], int(sys.argv[3]))
    wanted = sys.argv[1:] or [name for name, _ in SECTIONS if name not in ON_DEMAND]
    for name, fn in SECTIONS:
        if name in wanted:
            before = RESULTS.passed + RESULTS.failed
            fn()
            print('%-8s %d checks' % (name, RESULTS.passed + RESULTS.failed - before))
    print('%d passed, %d failed%s' % (RESULTS.passed, RESULTS.failed,
                                       ', %d skipped' % RESULTS.skipped if RESULTS.skipped else ''))
    if RESULTS_FILE:
        with open(RESULTS_FILE, 'a') as f:
            f.write('%d %d\n' % (RESULTS.passed, RESULTS.failed))
    return 1 if RESULTS.failed else 0


if __name__ == '__main__':
    sys.exit(main())
