"""tests/sec_arith.py - the reference arithmetic written in the code (tests/arith.py),
ray -A, the two arithmetics of one program (the twin), and a double build for another
machine against the native double build."""
import os
import re
import shutil
import subprocess
import tempfile
import types

import arith
import pnm
from harness import (ARITH, DOUBLE_BUILD, EMU, NO_REFS, OTHER_BUILD, RAY, REFS, ROOT, WRAP, result,
                     scene_args, skip)


def test_arith():
    """The extended operations of gcc's x87 build are the ext_t ones, and the
    pictures are those of gcc's x87 build (RAY_X87_BUILD, build/387)."""
    t = types.SimpleNamespace(result=result, skip=skip, scene_args=scene_args, refs=REFS, ray_path=RAY)
    arith.run_sites(t)
    if ARITH != 'x87':
        skip('arith pictures: this build computes in double')
        return
    arith.run_pictures(t, os.path.join(ROOT, os.environ.get('RAY_X87_BUILD', 'build/387')),
                       int(os.environ.get('ARITH_EVERY', '1')))


# The double build that ray -A double must equal, byte for byte: make test
# and the other targets that run the twin section build it.
TWIN_DOUBLE = os.path.join(ROOT, 'build', 'double')
DOUBLE_HOW = 'make P=build/double/ ARITH=double build/double/ray'
SCENES = os.path.join(ROOT, 'scenes')


def run(prog, args, cwd=ROOT, stdin=None):
    """Run the ray at prog with args; (status, stdout bytes, stderr text)."""
    p = subprocess.run([prog] + args, cwd=cwd, input=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    return p.returncode, p.stdout, p.stderr.decode('utf-8', 'replace')


def picture(prog, args, cwd=ROOT):
    """The bytes of the picture that prog renders with args on standard output; None (and a
    failure counted) when it fails."""
    rc, so, err = run(prog, ['-s'] + args, cwd)
    if rc != 0 or not so.startswith(b'P6'):
        result(False, 'render %s %s' % (os.path.relpath(prog, ROOT), ' '.join(args)), 'status %d: %s' % (rc, err))
        return None
    return so


def arithmetics(prog):
    """The arithmetics that prog's -V lists, its default first ([] when it lists none)."""
    rc, so, _ = run(prog, ['-V'])
    m = re.search(rb'^arithmetics: ([a-z0-9 ]*?)(?: \(|$)', so, re.M)
    return m.group(1).decode().split() if rc == 0 and m else []


def differing(a, b):
    """The pixels (x, y; y = 0 at the bottom) where two pictures of the same size differ."""
    w, h, pa = pnm.parse_ppm(a)
    _, _, pb = pnm.parse_ppm(b)
    return [(i % w, h - 1 - i // w) for i in range(w * h) if pa[3 * i:3 * i + 3] != pb[3 * i:3 * i + 3]]


def golden_scenes():
    """Every golden scene: (its name, the ray arguments of its render, the golden picture's bytes)."""
    for name in sorted(n[:-4] for n in os.listdir(SCENES) if n.endswith('.txt')):
        scene = os.path.join('scenes', name + '.txt')
        with open(os.path.join(ROOT, 'tests', 'golden', name + '.ppm'), 'rb') as f:
            yield name, scene_args(scene) + [scene], f.read()


def arith_dependent():
    """The golden scenes whose pictures depend on the arithmetic, with the number of pixels
    where the double arithmetic differs (tests/arith-dependent.txt)."""
    with open(os.path.join(ROOT, 'tests', 'arith-dependent.txt')) as f:
        return {l.split()[0]: int(l.split()[1]) for l in f if l.strip() and not l.startswith('#')}


def test_twin():
    """ray -A x87|double: a build of the x87 arithmetic holds the double one too (the makefile's
    twin), which gives the bytes of make ARITH=double on every golden scene, with options and in
    pixel traces; -V lists the arithmetics; a build without one refuses it before anything."""
    if WRAP:
        skip('twin: natively only (valgrind computes the x87 arithmetic in double)')
        return
    have = arithmetics(RAY)
    want = ['x87', 'double'] if ARITH == 'x87' else ['double']
    result(have == want, 'ray -V lists the arithmetics %s, the default first' % ' '.join(want), 'it lists %s' % have)
    double = os.path.join(TWIN_DOUBLE, 'ray')
    if ARITH == 'x87':
        if not os.path.exists(double):
            result(False, 'the double build %s is there to compare with' % double, 'build it: ' + DOUBLE_HOW)
            return
        if arithmetics(double) != ['double']:
            result(False, '%s is a double build' % double, 'it lists %s' % arithmetics(double))
            return
        twin_pictures(double)
        twin_traces(double)
        twin_options(double)
        twin_refs()
    twin_mistakes(RAY)
    if ARITH == 'x87' and not OTHER_BUILD:
        twin_off()
    if os.path.exists(double):
        only_one(double, 'build/double/ray')
    if ARITH == 'double':
        only_one(RAY, 'ray')


def twin_pictures(double):
    """Every golden scene: -A double is build/double's picture, -A x87 the default's and
    the golden one; in the arithmetic-dependent scenes the two differ in the pixels counted
    in tests/arith-dependent.txt, elsewhere -A double is the golden picture too."""
    dependent = arith_dependent()
    for name, args, golden in golden_scenes():
        a = picture(RAY, ['-A', 'double'] + args)
        d = picture(double, args)
        x = picture(RAY, ['-A', 'x87'] + args)
        plain = picture(RAY, args)
        if None in (a, d, x, plain):
            continue
        result(a == d, 'ray -A double %s is build/double/ray\'s picture' % name)
        result(x == plain == golden, 'ray -A x87 %s is the default\'s picture, the golden one' % name)
        if name in dependent:
            n = len(differing(x, a))
            result(n == dependent[name], 'ray -A double %s differs from -A x87 in %d pixels' % (name, dependent[name]),
                   'in %d' % n)
        else:
            result(a == golden, 'ray -A double %s is the golden picture (not arithmetic-dependent)' % name)
    # With the options of a render: samples, threads, the linear scan, quantisation.
    for name in ('floor', 'texplane2', 'glint2'):
        scene = os.path.join('scenes', name + '.txt')
        for opts in (['-a', '4'], ['-t', '1'], ['-t', '3'], ['-l'], ['-a', '3', '-q', 'round255', '-t', '2']):
            a = picture(RAY, opts + ['-A', 'double', scene])
            d = picture(double, opts + [scene])
            x = picture(RAY, ['-A', 'x87'] + opts + [scene])
            plain = picture(RAY, opts + [scene])
            if None in (a, d, x, plain):
                continue
            what = '%s %s' % (' '.join(opts), name)
            result(a == d, 'ray -A double %s is build/double/ray\'s picture' % what)
            result(x == plain, 'ray -A x87 %s is the default\'s picture' % what)
            # Jittered samples miss the knife edges of floor and texplane2 (not glint2's).
            if '-a' not in opts or name == 'glint2':
                result(a != x, 'ray -A double %s is not -A x87\'s picture' % what)


def twin_traces(double):
    """ray -p X,Y -A double is build/double's trace, at the pixels where the arithmetics differ
    (the first and the last of each arithmetic-dependent scene) and at a corner; -A x87 the default's."""
    scenes = {name: args for name, args, _ in golden_scenes()}
    for name in sorted(arith_dependent()):
        args = scenes[name]
        x = picture(RAY, args)
        a = picture(RAY, ['-A', 'double'] + args)
        if x is None or a is None:
            continue
        diff = differing(x, a)
        for px, py in [diff[0], diff[-1], (0, 0)] if diff else [(0, 0)]:
            for full in ([], ['-P']):
                where = ['-p', '%d,%d' % (px, py)] + full
                ta = run(RAY, ['-s', '-A', 'double'] + where + args)
                td = run(double, ['-s'] + where + args)
                tx = run(RAY, ['-s', '-Ax87'] + where + args)
                tp = run(RAY, ['-s'] + where + args)
                what = '%s %s' % (' '.join(where), name)
                result(ta[0] == 0 and ta == td, 'ray -A double %s is build/double/ray\'s trace' % what, ta[2])
                result(tx[0] == 0 and tx == tp, 'ray -A x87 %s is the default\'s trace' % what, tx[2])
                if (px, py) != (0, 0):
                    result(ta[1] != tx[1], 'the traces of %s differ in the two arithmetics' % what)


def twin_options(double):
    """-A by getopt's conventions: attached, grouped, repeated (the last counts), after the
    files, after --; standard input to standard output; -V of the double arithmetic."""
    scene = os.path.join('scenes', 'floor.txt')
    want_d = picture(double, [scene])
    want_x = picture(RAY, [scene])
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'out.ppm')
        for args, want, which in ((['-Adouble', scene, out], want_d, 'double'),
                                  (['-sAdouble', scene, out], want_d, 'double'),
                                  (['-lsA', 'double', scene, out], want_d, 'double'),
                                  (['-A', 'x87', '-A', 'double', scene, out], want_d, 'double'),
                                  (['-A', 'double', '-A', 'x87', scene, out], want_x, 'x87'),
                                  ([scene, out, '-A', 'double'], want_d, 'double'),
                                  (['-A', 'double', '--', scene, out], want_d, 'double'),
                                  (['-s', '-t2', '-Adouble', '-a', '1', scene, out], want_d, 'double')):
            if os.path.exists(out):
                os.unlink(out)
            rc, _, err = run(RAY, ['-s'] + args)
            got = open(out, 'rb').read() if os.path.exists(out) else b''
            result(rc == 0 and got == want and want is not None,
                   'ray %s: the %s picture' % (' '.join('scene.txt' if a == scene else 'out.ppm' if a == out
                                                        else a for a in args), which), err)
        with open(os.path.join(ROOT, scene), 'rb') as f:
            rc, so, err = run(RAY, ['-s', '-A', 'double'], stdin=f.read())
        result(rc == 0 and so == want_d, 'ray -A double < scene > picture: the double picture', err)
    # The model on standard error is the same in both.
    rc, _, log_d = run(RAY, ['-A', 'double', scene, '/dev/null'])
    rc2, _, log_x = run(RAY, [scene, '/dev/null'])
    result(rc == rc2 == 0 and log_d == log_x and log_d.startswith('camera'), 'ray -A double prints the same model')
    rc, so, err = run(RAY, ['-A', 'double', '-V'])
    result(rc == 0 and b'\narithmetic: double' in so and b'arithmetics: x87 double' in so,
           'ray -A double -V names the double arithmetic, and lists both', so.decode())
    rc, so, _ = run(RAY, ['-A', 'x87', '-V'])
    result(rc == 0 and so == run(RAY, ['-V'])[1] and b'\narithmetic: x87' in so, 'ray -A x87 -V is ray -V')
    rc, so, _ = run(RAY, ['-h'])
    result(rc == 0 and b'-A NAME' in so and b'[-A x87|double]' in so, 'ray -h tells -A')


def twin_mistakes(prog):
    """An -A that names no arithmetic: one line, exit 1, nothing written, an existing picture untouched."""
    scene = os.path.join(ROOT, 'scenes', 'floor.txt')
    hint = "Try 'ray -h' for more.\n"
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'out.ppm')
        for args, msg in ((['-A', 'bogus'], "ray: unknown arithmetic 'bogus' (expected x87 or double)\n"),
                          (['-A', ''], "ray: unknown arithmetic '' (expected x87 or double)\n"),
                          (['-AX87'], "ray: unknown arithmetic 'X87' (expected x87 or double)\n"),
                          (['-A', 'double', '-A', 'long'], "ray: unknown arithmetic 'long' (expected x87 or double)\n"),
                          (['-s', '-A'], 'ray: -A needs an arithmetic, x87 or double\n' + hint)):
            for existing in (False, True):
                if existing:
                    with open(out, 'wb') as f:
                        f.write(b'P6 1 1 255\n\x01\x02\x03')
                files = [out] if args[-1] == '-A' else [scene, out]
                rc, so, err = run(prog, files + args if args[-1] == '-A' else args + files, cwd=tmp)
                kept = open(out, 'rb').read() == b'P6 1 1 255\n\x01\x02\x03' if existing else not os.path.exists(out)
                result(rc == 1 and err == msg and so == b'' and kept and os.listdir(tmp) == (['out.ppm'] if existing else []),
                       '%s %s%s: refused, nothing written' % (os.path.relpath(prog, ROOT), ' '.join(args),
                                                             ' (an existing picture)' if existing else ''),
                       'status %d, %r, want %r, files %s' % (rc, err, msg, os.listdir(tmp)))
                if os.path.exists(out):
                    os.unlink(out)


def only_one(prog, what):
    """A build of the double arithmetic alone: -V lists it, -A double is the picture without -A,
    and -A x87 is refused before anything is read or written."""
    result(arithmetics(prog) == ['double'], '%s -V lists the double arithmetic alone' % what, str(arithmetics(prog)))
    scene = os.path.join('scenes', 'texplane2.txt')
    plain = picture(prog, [scene])
    result(plain is not None and picture(prog, ['-A', 'double', scene]) == plain,
           '%s -A double is its picture without -A' % what)
    msg = 'ray: -A x87: this build has no x87 arithmetic (ray -V lists the ones it has)\n'
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'out.ppm')
        with open(out, 'wb') as f:
            f.write(b'P6 1 1 255\n\x01\x02\x03')
        for args in (['-A', 'x87', os.path.join(ROOT, scene), out], [os.path.join(ROOT, scene), out, '-sAx87'],
                     ['-A', 'x87', '-p', '1,1', os.path.join(ROOT, scene)], ['-A', 'x87', '-V'],
                     ['-A', 'x87', '-', out]):
            rc, so, err = run(prog, args, cwd=tmp, stdin=b'camera')
            same = open(out, 'rb').read() == b'P6 1 1 255\n\x01\x02\x03'
            result(rc == 1 and err == msg and so == b'' and same and os.listdir(tmp) == ['out.ppm'],
                   '%s %s: refused before anything, the existing picture untouched' % (
                       what, ' '.join('scene.txt' if a.endswith('.txt') else 'out.ppm' if a == out else a
                                      for a in args)),
                   'status %d, %r, files %s' % (rc, err, os.listdir(tmp)))


def twin_refs():
    """The instructor's spec1: -A double differs from the reference in 53 pixels (its column
    x = 0), -A x87 in none."""
    spec = os.path.join(REFS, 'files', 'spec')
    if not os.path.exists(os.path.join(spec, 'spec1.ppm')):
        skip('ray -A on the instructor\'s spec1: %s' % NO_REFS)
        return
    with open(os.path.join(spec, 'spec1.ppm'), 'rb') as f:
        ref = f.read()
    for arith, n in (('double', 53), ('x87', 0)):
        got = picture(RAY, ['-A', arith, 'spec1.txt'], cwd=spec)
        if got is None:
            continue
        diff = differing(got, ref)
        ok = len(diff) == n and all(x == 0 for x, _ in diff)
        result(ok, 'ray -A %s spec1.txt differs from the reference in %d pixels' % (arith, n),
               '%d pixels, columns %s' % (len(diff), sorted({x for x, _ in diff})[:10]))


def twin_off():
    """make TWIN=: an x87 ray without the twin lists x87 alone and refuses -A double (built
    here, natively only: two runs at once would build the same folder)."""
    with tempfile.TemporaryDirectory() as tmp:
        # Not the flags of a make that runs the tests (its jobserver is not ours).
        env = {k: v for k, v in os.environ.items() if k not in ('MAKEFLAGS', 'MFLAGS', 'MAKELEVEL')}
        p = subprocess.run(['make', '-s', 'P=%s/' % tmp, 'TWIN=', '%s/ray' % tmp], cwd=ROOT, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        prog = os.path.join(tmp, 'ray')
        result(p.returncode == 0 and p.stdout == b'' and os.path.exists(prog), 'make TWIN= builds ray, no warnings',
               p.stdout.decode())
        if not os.path.exists(prog):
            return
        result(not os.path.exists(os.path.join(tmp, 'twin.o')) and arithmetics(prog) == ['x87'],
               'make TWIN=: no twin, ray -V lists x87 alone', str(arithmetics(prog)))
        scene = os.path.join('scenes', 'lab4.txt')
        rc, so, err = run(prog, ['-s', '-A', 'double', scene])
        result(rc == 1 and so == b'' and
               err == 'ray: -A double: this build has no double arithmetic (ray -V lists the ones it has)\n',
               'make TWIN=: ray -A double is refused', err)
        result(picture(prog, ['-A', 'x87', scene]) == picture(RAY, [scene]), 'make TWIN=: ray -A x87 is ray\'s picture')


def render(cmd, scene, cwd, out):
    """Render scene with the command cmd (a list) into out; (status, picture bytes, stderr text)."""
    p = subprocess.run(cmd + [scene, out], cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    data = b''
    if p.returncode == 0:
        with open(out, 'rb') as f:
            data = f.read()
    return p.returncode, data, p.stderr.decode(errors='replace')


def differing_pixels(a, b):
    """How many pixels of two PPM pictures of one size differ (None if they cannot be compared)."""
    from pnm import parse_ppm
    try:
        wa, ha, pa = parse_ppm(a)
        wb, hb, pb = parse_ppm(b)
    except ValueError:
        return None
    if (wa, ha) != (wb, hb):
        return None
    return sum(pa[i:i + 3] != pb[i:i + 3] for i in range(0, len(pa), 3))


def same_as_double(what, args, scene, cwd, tmp):
    """One scene rendered by the build under test and by the native double
    build: byte for byte the same picture.  Returns the picture, or None."""
    ours = render(EMU + [RAY, '-s'] + args, scene, cwd, os.path.join(tmp, 'ours.ppm'))
    theirs = render([os.path.join(DOUBLE_BUILD, 'ray'), '-s'] + args, scene, cwd, os.path.join(tmp, 'double.ppm'))
    same = ours[0] == 0 and ours == theirs
    detail = ''
    if not same:
        n = differing_pixels(ours[1], theirs[1])
        detail = 'status %d and %d; %s%s' % (ours[0], theirs[0], '%s pixels differ; ' % n if ours[1] != theirs[1]
                                             else '', ours[2] + theirs[2])
    result(same, 'double %s: the picture of the double build %s' % (what, DOUBLE_BUILD), detail)
    return ours[1] if same else None


def test_double():
    """A build in double arithmetic (make test-arm: aarch64 under qemu)
    against the native double build (RAY_DOUBLE_BUILD, build/double): IEEE
    double without contraction rounds alike on every machine, so the
    pictures are the same bytes on every instructor scene (as refcheck
    renders them) and on random scenes of tests/gen_scenes.py (every
    ARITH_EVERY-th).  The instructor pictures' differences from the
    references are printed: those of the double arithmetic."""
    if not DOUBLE_BUILD or not os.path.isfile(os.path.join(DOUBLE_BUILD, 'ray')):
        result(False, 'double: RAY_DOUBLE_BUILD names a build with a ray (make test-arm sets it)',
               'RAY_DOUBLE_BUILD=%r' % os.environ.get('RAY_DOUBLE_BUILD'))
        return
    if ARITH != 'double':
        skip('double: this build computes in x87, not in double')
        return
    import gen_scenes
    import refcheck
    with tempfile.TemporaryDirectory() as tmp:
        if os.path.isdir(REFS):
            includes = []
            for dirpath, dirs, _ in os.walk(REFS):
                dirs.sort()
                includes += ['-I', os.path.join(dirpath, 'images')] if 'images' in dirs else []
            exact, off = 0, []
            for image, scene, samples in refcheck.jobs(REFS):
                rel = os.path.relpath(image, REFS)
                pic = same_as_double('instructor ' + rel, ['-a', str(samples)] + includes, scene,
                                     os.path.dirname(image), tmp)
                if pic is None:
                    continue
                with open(image, 'rb') as f:
                    n = differing_pixels(pic, f.read())
                if n == 0:
                    exact += 1
                else:
                    off.append('%s %s' % (rel, n))
            print('double: the instructor pictures, %d exact; differing pixels: %s'
                  % (exact, ', '.join(off) or 'none'))
        else:
            skip('double: the instructor scenes: no %s' % REFS)
        shutil.copy(os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm'), tmp)
        for seed in range(1, 301, int(os.environ.get('ARITH_EVERY', '1'))):
            path = os.path.join(tmp, 'random%d.txt' % seed)
            with open(path, 'w') as f:
                f.write(gen_scenes.scene(seed))
            same_as_double('tests/gen_scenes.py %d' % seed, [], path, tmp, tmp)
