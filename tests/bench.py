#!/usr/bin/env python3
"""tests/bench.py - speed figures (make bench).

Renders each benchmark scene a few times with ray -s and prints the median
wall time, user CPU time and pixels per second.  The scenes: the c-ray
anchor scenes in ../shared/anchors (sphfract, spheres-100 and -1000;
spheres-10000 with BENCH_ALL=1) when that folder exists, the instructor's
test set in ../shared/course-refs/mp3 when it exists, and our own
scenes/showcase.txt.  BENCH_RUNS sets the number of runs (default 3).
Benchmarks print figures; they pass or fail nothing.
"""
import os
import resource
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RAY = os.path.join(ROOT, 'ray')
ANCHORS = os.path.join(ROOT, '..', 'shared', 'anchors')
MP3 = os.path.join(ROOT, '..', 'shared', 'course-refs', 'mp3')
RUNS = int(os.environ.get('BENCH_RUNS', '3'))


def pixels(scene):
    with open(scene) as f:
        words = f.read().split()
    i = words.index('pixeldim')
    return int(words[i + 1]) * int(words[i + 2])


def run(args, cwd):
    """Wall and user seconds of one ray run."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    start = time.perf_counter()
    subprocess.run([RAY, '-s'] + args + ['/dev/null'], cwd=cwd, check=True)
    wall = time.perf_counter() - start
    return wall, resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before


def bench(label, scene, args=()):
    cwd = os.path.dirname(os.path.abspath(scene))
    times = [run(list(args) + [os.path.basename(scene)], cwd) for _ in range(RUNS)]
    wall = statistics.median(t[0] for t in times)
    user = statistics.median(t[1] for t in times)
    px = pixels(scene)
    print('%-28s %9d px %8.3f s wall %8.3f s user %10.0f px/s' % (label, px, wall, user, px / wall))


def main():
    print('ray benchmark: median of %d runs, one thread' % RUNS)
    if os.path.isdir(ANCHORS):
        names = ['sphfract', 'spheres-100', 'spheres-1000']
        if os.environ.get('BENCH_ALL'):
            names.append('spheres-10000')
        for name in names:
            bench(name, os.path.join(ANCHORS, name + '.txt'))
    else:
        print('(no ../shared/anchors: the c-ray anchor scenes are skipped)')
    if os.path.isdir(MP3):
        start = time.perf_counter()
        n = 0
        for dirpath, _, files in sorted(os.walk(MP3)):
            for name in sorted(files):
                if name.endswith('.txt') and os.path.exists(os.path.join(dirpath, name[:-4] + '.ppm')):
                    subprocess.run([RAY, '-s', '-I', os.path.join(MP3, 'files', 'images'), name, '/dev/null'],
                                   cwd=dirpath, check=True)
                    n += 1
        print('%-28s %9d scenes %6.3f s wall' % ('mp3 reference set', n, time.perf_counter() - start))
    bench('showcase -a 4', os.path.join(ROOT, 'scenes', 'showcase.txt'), ['-a', '4'])
    return 0


if __name__ == '__main__':
    sys.exit(main())
