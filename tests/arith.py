#!/usr/bin/env python3
"""tests/arith.py - the reference arithmetic is written in the code (ext_t).

tests/run.py (section "arith") runs both halves; docs/arithmetic.md says why.

sites:    every translation unit compiled twice with gcc's -fdump-tree-gimple,
          once with -mfpmath=387 -fexcess-precision=standard (where gcc keeps
          extended precision in every expression, as the reference machine
          did) and once in the default arithmetic (where only ext_t is
          extended).  GIMPLE shows each extended operation as an operation
          on long double; per function, the two builds must have the same
          operations, so an expression that decides pixels and is not written
          in ext_t fails here.  The files whose arithmetic decides no pixel
          (NOT_PIXELS) are left out.
pictures: the programs under test against gcc's x87 build of every
          expression (make ARITH=387, in build/387/): byte-identical pictures
          on every golden scene, every instructor scene and random scenes of
          tests/gen_scenes.py.

    python3 tests/arith.py sites [CC]   (prints the differences, if any)
"""
import collections
import concurrent.futures
import glob
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Arithmetic that decides no pixel: the hierarchy's tests are conservative
# by a margin that covers either rounding (accel/), the clocks of the
# warmers and the progress line print times (threads/), and the knife
# edges' error bounds decide only the mask, within their own safety factor
# (explain/knife.c, and the functions of other files named *knife*, which
# hold every knife-edge computation there).
NOT_PIXELS = ('accel/', 'threads/', 'explain/knife.c')
X87_FLAGS = ['-mfpmath=387', '-fexcess-precision=standard']
OPS = r'(\+|-|\*|/|<=|>=|<|>|==|!=)'


def sources():
    """The C files of ray: the makefile's LIBSRC and main.c."""
    with open(os.path.join(ROOT, 'makefile')) as f:
        text = f.read()
    m = re.search(r'^LIBSRC\s*=((?:.*\\\n)*.*)$', text, re.M)
    return ['main.c'] + m.group(1).replace('\\\n', ' ').split()


def constants(*operands):
    """The floating constants among an operation's operands, as GIMPLE prints
    them: an extended operation with 0.01L is not one with (long double)0.01."""
    c = [o for o in operands if re.match(r'-?\d+\.\d*e[-+]\d+$', o)]
    return ' with ' + ', '.join(c) if c else ''


def gimple_ops(path):
    """The extended operations of one GIMPLE dump: a Counter of
    (function, operation), the operation an arithmetic or comparison on a
    long double, a conversion of one, or a call with one as argument."""
    ops = collections.Counter()
    ld = set()
    func = None
    for line in open(path):
        m = re.match(r'^\S.*?\b(\w+) \(', line)
        if m and not line.startswith(' '):
            func, ld = m.group(1), set()
            continue
        m = re.match(r'\s*long double (\w+);', line)
        if m:
            ld.add(m.group(1))
            continue
        s = re.sub(r'\[[^\]\s]+:\d+:\d+\] ', '', line).strip().rstrip(';')
        a = re.match(r'(\S+) = (.*)$', s)
        if a:
            lhs, rhs = a.groups()
            if rhs.startswith('(long double) ') or re.search(r'(->|\.)(dd)$', rhs):
                ld.add(lhs)
                continue
            b = re.match(r'(\S+) ' + OPS + r' (\S+)$', rhs)
            if b and (b.group(1) in ld or b.group(3) in ld):
                if b.group(2) in '+-*/':
                    ld.add(lhs)
                ops[(func, 'ext ' + b.group(2) + constants(b.group(1), b.group(3)))] += 1
                continue
            c = re.match(r'-(\S+)$', rhs)
            if c and c.group(1) in ld:
                ld.add(lhs)
                continue            # a negation is exact in either
            c = re.match(r'\(([\w ]+)\) (\S+)$', rhs)
            if c and c.group(2) in ld:
                ops[(func, 'to ' + c.group(1))] += 1
                continue
            c = re.match(r'(\w+) \((.*)\)$', rhs)
            if c and any(x.strip() in ld for x in c.group(2).split(',')):
                ops[(func, 'call ' + c.group(1))] += 1
                continue
            if rhs in ld:
                ld.add(lhs)
            continue
        b = re.match(r'if \((\S+) ' + OPS + r' (\S+)\)', s)
        if b and (b.group(1) in ld or b.group(3) in ld):
            ops[(func, 'ext ' + b.group(2) + constants(b.group(1), b.group(3)))] += 1
            continue
        c = re.match(r'(\w+) \((.*)\)$', s)
        if c and any(x.strip() in ld for x in c.group(2).split(',')):
            ops[(func, 'call ' + c.group(1))] += 1
    return ops


def dump(cc, flags, src, tmp):
    """gcc's GIMPLE of one file, compiled with flags: its extended operations."""
    obj = os.path.join(tmp, src[:-2] + '.o')
    os.makedirs(os.path.dirname(obj), exist_ok=True)     # accel/, out/, ...
    p = subprocess.run([cc, '-std=c99', '-O0', '-ffp-contract=off', '-pthread', '-I', ROOT,
                        '-fdump-tree-gimple', '-c', '-o', obj] + flags + [os.path.join(ROOT, src)],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if p.returncode != 0:
        return None, p.stdout.decode(errors='replace')
    found = glob.glob(os.path.join(tmp, src + '.*.gimple'))
    if len(found) != 1:
        return None, 'no GIMPLE dump of %s' % src
    return gimple_ops(found[0]), ''


def x87_ok(cc='gcc'):
    """Does cc build the x87 arithmetic (-mfpmath=387: gcc on x86)?"""
    try:
        p = subprocess.run([cc, '-x', 'c', '-c', '-o', os.devnull, '-'] + X87_FLAGS,
                           input=b'int x;\n', stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:
        return False
    return p.returncode == 0


def site_differences(cc='gcc'):
    """For each file of ray: (file, differences, error), the differences a
    list of (function, operation, in the x87 build, in the default build)."""
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        os.mkdir(os.path.join(tmp, 'x87'))
        os.mkdir(os.path.join(tmp, 'ext'))
        files = [s for s in sources() if not s.startswith(NOT_PIXELS)]
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
            x87 = list(ex.map(lambda s: dump(cc, X87_FLAGS, s, os.path.join(tmp, 'x87')), files))
            ext = list(ex.map(lambda s: dump(cc, [], s, os.path.join(tmp, 'ext')), files))
        for src, (a, ea), (b, eb) in zip(files, x87, ext):
            if a is None or b is None:
                out.append((src, [], ea + eb))
                continue
            diff = [(k[0], k[1], a[k], b[k]) for k in sorted(set(a) | set(b))
                    if a[k] != b[k] and 'knife' not in k[0]]
            out.append((src, diff, ''))
    return out


def run_sites(t):
    """The sites half of the section."""
    if not x87_ok():
        t.skip('arith sites: no gcc that builds -mfpmath=387 here')
        return
    for src, diff, err in site_differences():
        t.result(not diff and not err, 'arith sites %s: the extended operations of the x87 '
                 'build are ext_t' % src,
                 err or '\n'.join('%s: %s %d times in the x87 build, %d in ext_t' % d for d in diff))


def run_pictures(t, ref_build, every=1):
    """The pictures half: t.ray (the build under test) against ref_build/ray."""
    ref = os.path.join(ref_build, 'ray')
    if not os.path.exists(ref):
        t.skip('arith pictures: no %s (make test-arith builds it)' % ref)
        return
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import gen_scenes
    jobs = []       # (what, scene, cwd, args)
    for name in sorted(os.listdir(os.path.join(ROOT, 'scenes'))):
        if name.endswith('.txt'):
            scene = os.path.join('scenes', name)
            jobs.append(('golden ' + scene, scene, ROOT, t.scene_args(scene)))
    mp3 = t.refs
    if os.path.isdir(mp3):
        for dirpath, dirs, files in os.walk(mp3):
            dirs.sort()
            for f in sorted(files):
                if f.endswith('.txt') and os.path.exists(os.path.join(dirpath, f[:-4] + '.ppm')):
                    jobs.append(('instructor ' + os.path.relpath(os.path.join(dirpath, f), t.refs),
                                 f, dirpath, ['-I', os.path.join(mp3, 'files', 'images')]))
    else:
        t.skip('arith pictures of the instructor scenes: no %s' % mp3)
    with tempfile.TemporaryDirectory() as tmp:
        import shutil
        shutil.copy(os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm'), tmp)
        for seed in range(1, 301, every):
            path = os.path.join(tmp, 'random%d.txt' % seed)
            with open(path, 'w') as f:
                f.write(gen_scenes.scene(seed))
            jobs.append(('tests/gen_scenes.py %d' % seed, path, tmp, []))
        for what, scene, cwd, args in jobs:
            pics = []
            for prog in (t.ray_path, ref):
                out = os.path.join(tmp, 'out%d.ppm' % len(pics))
                p = subprocess.run([prog, '-s'] + args + [scene, out], cwd=cwd,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
                with open(out, 'rb') if p.returncode == 0 else open(os.devnull, 'rb') as f:
                    pics.append((p.returncode, f.read(), p.stderr.decode(errors='replace')))
            same = pics[0] == pics[1] and pics[0][0] == 0
            t.result(same, 'arith %s: the same picture as the x87 build' % what,
                     '' if same else 'status %d and %d; %s%s' % (
                         pics[0][0], pics[1][0], 'pictures differ ' if pics[0][1] != pics[1][1]
                         else '', pics[0][2] + pics[1][2]))


if __name__ == '__main__':
    if sys.argv[1:2] != ['sites']:
        sys.exit(__doc__)
    bad = 0
    for src, diff, err in site_differences(*sys.argv[2:3]):
        for d in diff:
            print('%s: %s: %s %d times in the x87 build, %d in ext_t' % ((src,) + d))
        if err:
            print('%s: %s' % (src, err))
        bad += len(diff) + bool(err)
    sys.exit(1 if bad else 0)
