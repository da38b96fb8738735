#!/usr/bin/env python3
"""tools/bench.py - speed figures (make bench).

Renders each benchmark scene BENCH_RUNS times (default 3) with ray -s and
prints the median user CPU seconds, wall seconds and peak memory.  The
scenes: the c-ray anchor scenes in ../shared/anchors (sphfract 800x600,
spheres-100, -1000 and -10000 at 320x240) with one thread, sphfract with two
threads, the instructor's set of make refcheck (../shared/course-refs/mp3)
as a whole, and our own showcase.  When CRAY_MT and CRAY_FAST name c-ray
binaries (c-ray-mt 1.1 and c-ray-fast, built outside this project), each of
them renders the same anchor scene in turn with ray, one thread, and the
ratios are printed: ray's CPU time over c-ray's; sphfract also with
ray -A double (where the build has it), the cost of the reference
arithmetic.  CRAY_FAST_SCENES names a
folder of the anchor scenes converted for c-ray-fast (its camera reads the
fov that c-ray 1.1 ignores), default the anchors' own c-ray files.  When
RAY_BEFORE names another ray binary (an earlier release, say), it renders the
instructor's set and the anchor scenes (-t 1, as a peer) in turn with this
one.  RAY_BUILD names the folder of another build to measure (build/clang).  The scenes that scripts generate
(issue 22): tests/gen_spheres.py makes 100 000, 1 000 000 and 10 000 000
spheres of the anchors' kind in a temporary folder (BENCH_SPHERES lists the
counts, "" for none; the ten million is some 900 MB of text and is rendered
once), each rendered at 320x240 with the default threads, again with the
model printed (wall: ray's default, which -s turns off), and at 2x2 for the
load (wall); the parse alone in MB of scene text a processor second, and the
processor seconds of the hierarchy and of the light buffers, one thread
(build/tests/unit --parse); the peak memory is the child's own, and per
object it is that peak over the spheres.  The knife-edge mask: the anchor
scenes and the showcase with ray -k and without, in turn, and the ratio.
Benchmarks
print figures; they pass or fail nothing.

The runs of one thread (ray -t 1, -l, the peers, RAY_BEFORE) are pinned to
one CPU, the fastest of a short calibration (or BENCH_CPU): the vCPUs of a
virtual machine need not be equally fast, and a program that lands on the
slow one in one run and on the fast one in the next makes any ratio of runs
taken in turn a matter of luck.  Runs of more threads are not
pinned.
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RAY = os.path.join(ROOT, os.environ.get('RAY_BUILD', ''), 'ray')
UNIT = os.path.join(ROOT, 'build', 'tests', 'unit')
ANCHORS = os.path.join(ROOT, '..', 'shared', 'anchors')
MP3 = os.path.join(ROOT, '..', 'shared', 'course-refs', 'mp3')
RUNS = int(os.environ.get('BENCH_RUNS', '3'))
CRAY_MT = os.environ.get('CRAY_MT')
CRAY_FAST = os.environ.get('CRAY_FAST')
CRAY_FAST_SCENES = os.environ.get('CRAY_FAST_SCENES', os.path.join(ANCHORS, 'c-ray'))
RAY_BEFORE = os.environ.get('RAY_BEFORE')

# The anchor scenes: name, c-ray file, size.
SCENES = [('sphfract', 'sphfract', '800x600'), ('spheres-100', 'spheres-100.scn', '320x240'),
          ('spheres-1000', 'spheres-1000.scn', '320x240'),
          ('spheres-10000', 'spheres-10000.scn', '320x240')]


# The CPU that runs of one thread are pinned to (pinned()), or None.
PIN = None


def pinned(cpu=None):
    """A function that pins the child to cpu, else to PIN (subprocess's
    preexec_fn), or None."""
    cpu = PIN if cpu is None else cpu
    if cpu is None:
        return None
    return lambda: os.sched_setaffinity(0, {cpu})


def other_cpu():
    """A CPU other than PIN that this process may run on, or None."""
    if PIN is None or not hasattr(os, 'sched_getaffinity'):
        return None
    others = sorted(os.sched_getaffinity(0) - {PIN})
    return others[0] if others else None


def run(cmd, cwd=None, pin=False, cpu=None):
    """(user seconds, wall seconds, peak KiB) of one run of cmd, pinned to
    cpu, or to PIN when pin is set.  The peak is GNU time's (the child's
    own, not the forked Python's) when there is one."""
    with tempfile.NamedTemporaryFile('r') as peak:
        wrap = ['/usr/bin/time', '-f', '%M', '-o', peak.name] if os.path.exists('/usr/bin/time') else []
        start = time.perf_counter()
        p = subprocess.Popen(wrap + cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             preexec_fn=pinned(cpu) if pin or cpu is not None else None)
        _, status, usage = os.wait4(p.pid, 0)
        wall = time.perf_counter() - start
        if status != 0:
            raise SystemExit('bench: %s failed' % ' '.join(cmd))
        text = peak.read().split()
        kib = int(text[-1]) if wrap and text else usage.ru_maxrss
    return usage.ru_utime, wall, kib


def median(runs, i):
    return statistics.median(r[i] for r in runs)


def choose_cpu():
    """Set PIN to BENCH_CPU, or to the CPU where spheres-100 renders fastest
    (the best of 3 runs on each), and say so."""
    global PIN
    if not hasattr(os, 'sched_setaffinity'):
        print('(no sched_setaffinity: runs are not pinned)')
        return
    cpus = sorted(os.sched_getaffinity(0))
    if os.environ.get('BENCH_CPU'):
        PIN = int(os.environ['BENCH_CPU'])
        print('runs of one thread pinned to CPU %d (BENCH_CPU)' % PIN)
        return
    scene = os.path.join(ANCHORS, 'spheres-100.txt')
    if len(cpus) < 2 or not os.path.exists(scene):
        PIN = cpus[0]
        print('runs of one thread pinned to CPU %d' % PIN)
        return
    best = {}
    for cpu in cpus:
        PIN = cpu
        best[cpu] = min(run([RAY, '-s', '-t', '1', scene, '/dev/null'], pin=True)[0] for _ in range(3))
    PIN = min(cpus, key=lambda c: best[c])
    print('runs of one thread pinned to CPU %d, the fastest (spheres-100: %s)' %
          (PIN, ', '.join('CPU %d %.3f s' % (c, best[c]) for c in cpus)))


def hierarchy_bytes(scene):
    """Bytes of the hierarchy per object, as build/tests/unit --bvh-bytes reports them."""
    if not os.path.exists(UNIT):
        return ''
    p = subprocess.run([UNIT, '--bvh-bytes', scene], stdout=subprocess.PIPE, cwd=os.path.dirname(scene))
    return p.stdout.decode().strip()


def has_twin():
    """Does this build compute in x87 and hold the double arithmetic too
    (ray -V, read as the tests read it)?"""
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    from sec_arith import arithmetics
    return arithmetics(RAY) == ['x87', 'double']


def anchor_row(label, runs, peers, skip=()):
    """Print a row of the anchors' table: runs' medians, and each peer's
    CPU seconds with the ratio of runs' to it."""
    user = median(runs, 0)
    text = '  '.join('%s %.3f (%.2f)' % (k, median(v, 0), user / median(v, 0))
                     for k, v in peers.items() if k not in skip)
    print('%-26s %9.3f %9.3f %8.1f  %s' % (label, user, median(runs, 1), median(runs, 2) / 1024, text))


def bench_anchors():
    """Each round renders every scene with ray and the peers in turn, so
    that a change in the machine's speed during the bench touches every
    figure alike (the growth compares two scenes)."""
    print('%-26s %9s %9s %8s  %s' % ('scene, -t 1', 'user s', 'wall s', 'peak MiB', 'peers (CPU s, ray / peer)'))
    users = {}
    ours = {name: [] for name, _, _ in SCENES}
    peers = {name: {} for name, _, _ in SCENES}
    double = has_twin()
    twin = []
    for _ in range(RUNS):
        for name, cfile, size in SCENES:
            scene = os.path.join(ANCHORS, name + '.txt')
            ours[name].append(run([RAY, '-s', '-t', '1', scene, '/dev/null'], pin=True))
            if double and name == 'sphfract':
                twin.append(run([RAY, '-s', '-t', '1', '-A', 'double', scene, '/dev/null'], pin=True))
            if CRAY_MT:
                peers[name].setdefault('c-ray-mt', []).append(run(
                    [CRAY_MT, '-t', '1', '-s', size, '-i', os.path.join(ANCHORS, 'c-ray', cfile),
                     '-o', '/dev/null'], pin=True))
            fscene = os.path.join(CRAY_FAST_SCENES, cfile)
            if not os.path.exists(fscene):
                fscene += '.scn'
            # A scene without its c-ray-fast file (sphfract: c-ray-fast
            # would read the fov that c-ray 1.1 ignores) has no such peer.
            if CRAY_FAST and os.path.exists(fscene):
                peers[name].setdefault('c-ray-fast', []).append(run(
                    [CRAY_FAST, '-t', '1', '-s', size, '-i', fscene, '-o', '/dev/null'], pin=True))
            if RAY_BEFORE:
                peers[name].setdefault('RAY_BEFORE', []).append(run(
                    [RAY_BEFORE, '-s', '-t', '1', scene, '/dev/null'], pin=True))
    for name, cfile, size in SCENES:
        scene = os.path.join(ANCHORS, name + '.txt')
        users[name] = median(ours[name], 0)
        anchor_row(name, ours[name], peers[name])
        if name == 'sphfract' and twin:
            # The same code in the double arithmetic: what the reference
            # arithmetic (x87, docs/arithmetic.md) costs.
            anchor_row('sphfract -A double', twin, peers[name], skip=('RAY_BEFORE',))
        if name == 'spheres-10000':
            print('%-26s %s' % ('  hierarchy', hierarchy_bytes(scene)))
    if 'spheres-100' in users:
        print('growth: spheres-10000 costs %.2f times spheres-100' %
              (users['spheres-10000'] / users['spheres-100']))
    scene = os.path.join(ANCHORS, 'sphfract.txt')
    one, two, free, other = [], [], [], []
    cpu = other_cpu()
    for _ in range(RUNS):
        one.append(run([RAY, '-s', '-t', '1', scene, '/dev/null'], pin=True))
        two.append(run([RAY, '-s', '-t', '2', scene, '/dev/null']))
        free.append(run([RAY, '-s', '-t', '1', scene, '/dev/null']))
        if cpu is not None:
            other.append(run([RAY, '-s', '-t', '1', scene, '/dev/null'], cpu=cpu))
    print('sphfract -t 2: %.3f s wall, %.2f times faster than -t 1 on the fastest CPU (%.3f s wall), '
          '%.2f times faster than -t 1 not pinned (%.3f s wall)' %
          (median(two, 1), median(one, 1) / median(two, 1), median(one, 1),
           median(free, 1) / median(two, 1), median(free, 1)))
    if other:
        # Two threads on CPUs of speeds 1 and s can be at most 1 + s times
        # faster than one thread on the first.
        print('  -t 1 on CPU %d: %.3f s wall; the two CPUs together could be at most %.2f times '
              'faster than the fastest alone' %
              (cpu, median(other, 1), 1 + median(one, 1) / median(other, 1)))


def bench_mp3():
    jobs = []
    for dirpath, dirs, files in os.walk(MP3):
        dirs.sort()
        jobs += [(dirpath, f) for f in sorted(files)
                 if f.endswith('.txt') and os.path.exists(os.path.join(dirpath, f[:-4] + '.ppm'))]
    images = os.path.join(MP3, 'files', 'images')
    # label, binary, arguments, pinned (one thread)
    configs = [('default threads', RAY, [], False), ('-t 1', RAY, ['-t', '1'], True),
               ('-l', RAY, ['-l'], True)]
    if RAY_BEFORE:
        configs += [('RAY_BEFORE', RAY_BEFORE, [], True), ('RAY_BEFORE free', RAY_BEFORE, [], False)]
    walls = {label: [] for label, _, _, _ in configs}
    for _ in range(RUNS):
        for label, binary, args, pin in configs:
            start = time.perf_counter()
            for dirpath, f in jobs:
                run([binary, '-s', '-I', images] + args + [f, '/dev/null'], cwd=dirpath, pin=pin)
            walls[label].append(time.perf_counter() - start)
    for label, _, _, pin in configs:
        print('mp3 reference set, %d scenes, %-15s %8.3f s wall%s' %
              (len(jobs), label, statistics.median(walls[label]),
               ' (pinned)' if pin and PIN is not None else ''))


def parse_rate(scene):
    """The parse alone, in MB of scene text a processor second, and the
    processor seconds of the hierarchy and of the light buffers made over
    it, one thread each, as build/tests/unit --parse measures them ('' each
    without the unit tests)."""
    if not os.path.exists(UNIT):
        return '', '', ''
    p = subprocess.run([UNIT, '--parse', scene], stdout=subprocess.PIPE)
    words = p.stdout.decode().replace(';', ' ').split()
    if len(words) < 12:
        return '', '', ''
    return words[3], words[6], words[10]


def bench_spheres():
    """The generated scenes of N spheres: wall, user CPU, peak memory and
    bytes per sphere at 320x240 with the default threads; the wall of the
    same render with the model printed (the default: -s leaves it out);
    the load alone (2x2) and its rate."""
    counts = [int(float(c)) for c in os.environ.get('BENCH_SPHERES', '1e5,1e6,1e7').split(',') if c]
    if not counts:
        return
    gen = os.path.join(ROOT, 'tests', 'gen_spheres.py')
    print('%-22s %9s %8s %8s %9s %8s %9s %8s %9s %7s %7s' % (
        'spheres, default -t', 'file MB', 'wall s', 'user s', 'peak MB', 'B/obj', 'printed s',
        'load s', 'parse MB/s', 'hier s', 'bufs s'))
    with tempfile.TemporaryDirectory() as tmp:
        for n in counts:
            path = os.path.join(tmp, 'spheres.txt')
            tiny = os.path.join(tmp, 'tiny.txt')
            for name, size in ((path, '320x240'), (tiny, '2x2')):
                with open(name, 'w') as f:
                    subprocess.run([sys.executable, gen, str(n), '1', size], stdout=f, check=True)
            mb = os.path.getsize(path) / 1e6
            runs = RUNS if n <= 1000000 else 1
            full = [run([RAY, '-s', path, '/dev/null']) for _ in range(runs)]
            printed = [run([RAY, path, '/dev/null']) for _ in range(runs)]
            load = [run([RAY, '-s', tiny, '/dev/null']) for _ in range(runs)]
            peak = median(full, 2) * 1024
            print('%-22d %9.1f %8.3f %8.3f %9.1f %8.0f %9.3f %8.3f %9s %7s %7s' % ((
                n, mb, median(full, 1), median(full, 0), peak / 1e6, peak / n,
                median(printed, 1), median(load, 1)) + parse_rate(tiny)))
            os.unlink(path)
            os.unlink(tiny)


def bench_knife():
    """The knife-edge mask (ray -k): each anchor scene and the showcase
    rendered with and without it in turn, one thread, pinned; the ratio of
    the CPU times."""
    scenes = [(n, os.path.join(ANCHORS, n + '.txt'), []) for n, _, _ in SCENES
              if os.path.isdir(ANCHORS)]
    scenes.append(('showcase -a 4', os.path.join(ROOT, 'scenes', 'showcase.txt'), ['-a', '4']))
    print('%-26s %9s %9s  %s' % ('knife mask, -t 1', 'user s', 'with -k', 'times the render'))
    with tempfile.TemporaryDirectory() as tmp:
        mask = os.path.join(tmp, 'mask.pgm')
        for name, scene, args in scenes:
            plain, knife = [], []
            for _ in range(RUNS):
                plain.append(run([RAY, '-s', '-t', '1'] + args + [scene, '/dev/null'], pin=True))
                knife.append(run([RAY, '-s', '-t', '1', '-k', mask] + args + [scene, '/dev/null'],
                                 pin=True))
            print('%-26s %9.3f %9.3f  %.2f' % (name, median(plain, 0), median(knife, 0),
                                               median(knife, 0) / median(plain, 0)))


def main():
    print('ray benchmark: medians of %d runs (%s)' % (RUNS, os.uname().machine))
    choose_cpu()
    if os.path.isdir(ANCHORS):
        bench_anchors()
    else:
        print('(no ../shared/anchors: the c-ray anchor scenes are skipped)')
    if os.path.isdir(MP3):
        bench_mp3()
    bench_knife()
    bench_spheres()
    runs = [run([RAY, '-s', '-a', '4', os.path.join(ROOT, 'scenes', 'showcase.txt'), '/dev/null'])
            for _ in range(RUNS)]
    print('showcase 400x300 -a 4: %.3f s user, %.3f s wall' % (median(runs, 0), median(runs, 1)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
