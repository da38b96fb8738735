"""tests/sec_scenes.py - the renderer against its expectations: the unit tests, the golden
pictures, the malformed scenes (hand-written and generated), the logs, the
fuzz harness's replay, and the modes against the linear scan.
"""
import os
import re
import shutil
import subprocess
import tempfile

from harness import DOUBLE_BUILD, EMU, ROOT, OTHER_BUILD, TESTBIN, UNIT, REFS, NO_REFS, WRAP, ARITH, CORPUS_EVERY, MODES_EVERY, RESULTS, result, skip, ray, ppmdiff, scene_args, normalise_log


def test_unit():
    p = subprocess.run(EMU + WRAP + [UNIT], cwd=ROOT, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT)
    out = p.stdout.decode()
    m = re.search(r'unit: (\d+) passed, (\d+) failed', out)
    if not m:
        result(False, 'unit tests ran', out)
        return
    n_pass, n_fail = int(m.group(1)), int(m.group(2))
    RESULTS.passed += n_pass
    for line in out.splitlines():
        if line.startswith('FAIL'):
            result(False, line[5:])
    result(p.returncode == (1 if n_fail else 0), 'unit exit status')


def arith_dependent():
    """The golden scenes whose pictures depend on the arithmetic."""
    with open(os.path.join(ROOT, 'tests', 'arith-dependent.txt')) as f:
        return {line.split()[0] for line in f if line.strip() and not line.startswith('#')}


def double_golden(scene, out, tmp):
    """A golden scene whose pixels depend on the arithmetic, rendered in double
    as out: byte for byte the picture of the native double build
    (RAY_DOUBLE_BUILD, make test-arm), or skipped without one (IEEE double
    without contraction rounds alike on every machine)."""
    if not DOUBLE_BUILD:
        skip('golden %s: its pixels depend on the arithmetic '
             '(tests/arith-dependent.txt), and this build computes in double' % scene)
        return
    ref, prog = os.path.join(tmp, 'double.ppm'), os.path.join(DOUBLE_BUILD, 'ray')
    if not os.path.isfile(prog):
        result(False, 'golden %s: the double build %s has a ray (make test-arm builds it)' % (scene, DOUBLE_BUILD))
        return
    p = subprocess.run([prog, '-s'] + scene_args(scene) + [scene, ref],
                       cwd=ROOT, stderr=subprocess.PIPE)
    if p.returncode != 0:
        result(False, 'golden %s: rendered by %s' % (scene, DOUBLE_BUILD), p.stderr.decode(errors='replace'))
        return
    with open(out, 'rb') as f, open(ref, 'rb') as g:
        same = f.read() == g.read()
    result(same, 'golden %s: the picture of the double build %s (its pixels depend on the arithmetic)'
           % (scene, DOUBLE_BUILD), '' if same else ppmdiff(out, ref)[1])


def test_golden():
    golden = os.path.join(ROOT, 'tests', 'golden')
    with tempfile.TemporaryDirectory() as tmp:
        for name in sorted(os.listdir(os.path.join(ROOT, 'scenes'))):
            if not name.endswith('.txt'):
                continue
            base = name[:-4]
            ref = os.path.join(golden, base + '.ppm')
            scene = os.path.join('scenes', name)
            if not os.path.exists(ref):
                result(False, 'golden image for %s' % scene, 'missing ' + ref)
                continue
            out = os.path.join(tmp, base + '.ppm')
            rc, _, err = ray(['-s'] + scene_args(scene) + [scene, out])
            if rc != 0:
                result(False, 'render %s' % scene, err)
                continue
            if ARITH == 'double' and base in arith_dependent():
                double_golden(scene, out, tmp)
                continue
            rc, diff = ppmdiff(out, ref)
            result(rc == 0, 'golden %s' % scene, diff)


def expected_message(path):
    with open(path, 'rb') as f:
        first = f.readline().decode('utf-8', 'replace')
    m = re.match(r'# expect: (.*)', first)
    return m.group(1).rstrip('\n') if m else None


def check_bad_scene(case_dir, name, want, args=(), keep_dir=False):
    """One malformed scene: exit 1, the message, nothing on stdout, no image."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'out.ppm')
        rc, so, err = ray(list(args) + [name, out], cwd=case_dir)
        ok = (rc == 1 and err == want + '\n' and so == b'' and not os.path.exists(out)
              and os.listdir(tmp) == [])
        result(ok, 'error case %s' % name,
               'status %d, stderr %r, want %r, stdout %d bytes, files %s'
               % (rc, err, want + '\n', len(so), os.listdir(tmp)) if not ok else '')
        if WRAP:
            return      # under valgrind, once is enough: the second run is the same code path
        # An existing image must be left exactly as it was.
        with open(out, 'wb') as f:
            f.write(b'P6 1 1 255\n\x01\x02\x03')
        rc, _, err = ray(list(args) + [name, out], cwd=case_dir)
        with open(out, 'rb') as f:
            same = f.read() == b'P6 1 1 255\n\x01\x02\x03'
        ok = rc == 1 and same and sorted(os.listdir(tmp)) == ['out.ppm']
        result(ok, 'error case %s keeps an existing image' % name,
               'status %d, unchanged %s, files %s' % (rc, same, os.listdir(tmp)))


def test_errors():
    case_dir = os.path.join(ROOT, 'tests', 'bad')
    for name in sorted(os.listdir(case_dir)):
        if not name.endswith('.txt'):
            continue
        want = expected_message(os.path.join(case_dir, name))
        if want is None:
            result(False, 'error case %s has an "# expect:" line' % name)
            continue
        check_bad_scene(case_dir, name, want)
    # The end of a file is on the line of its last token (gcc's rule), not
    # on the line after the last newline: a one-line file reports line 1.
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in (('eof-no-newline.txt', b'camera'), ('eof-newline.txt', b'camera\n'),
                           ('eof-blank-lines.txt', b'camera\n\n \n'), ('eof-comment.txt', b'camera\n# the end\n'),
                           ('eof-cr-lf.txt', b'camera\r\n\r\n')):
            with open(os.path.join(tmp, name), 'wb') as f:
                f.write(text)
            check_bad_scene(tmp, name, "ray: %s:1: expected a name after 'camera', found end of file" % name)


def test_corpus():
    """The generated corpus (tests/gen_bad.py): every case as the hand-written ones."""
    import gen_bad
    texture = os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm')
    every = CORPUS_EVERY
    with tempfile.TemporaryDirectory() as tmp:
        for n, (name, data, want) in enumerate(gen_bad.cases(texture)):
            if n % every:
                continue
            with open(os.path.join(tmp, name), 'wb') as f:
                f.write(data)
            check_bad_scene(tmp, name, 'ray: %s:%s' % (name, want), keep_dir=True)
            os.unlink(os.path.join(tmp, name))
        # A scene larger than the limit: -M 64 as the old fixed 64 MiB.
        big = os.path.join(tmp, 'huge.txt')
        with open(big, 'wb') as f:
            f.write(b'camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 }\n')
            f.write((b'#' + b'x' * 1023 + b'\n') * (64 * 1024 + 1))
        check_bad_scene(tmp, 'huge.txt', 'ray: huge.txt is larger than the 64 MiB limit',
                        args=('-M', '64'), keep_dir=True)
        # A scene of exactly 64 MiB is read (a scene of its own, padded with a comment).
        head = b'camera c { pixeldim 4 2 worlddim 8 6 viewpoint 4 3 5 }\n#'
        with open(big, 'wb') as f:
            f.write(head + b'x' * (64 * 1024 * 1024 - len(head) - 1) + b'\n')
        out = os.path.join(tmp, 'exact.ppm')
        rc, _, err = ray(['-s', '-M', '64', 'huge.txt', out], cwd=tmp)
        size = os.path.getsize(big)
        result(rc == 0 and os.path.exists(out) and size == 64 * 1024 * 1024,
               'a scene of exactly the 64 MiB limit (-M 64) is read',
               'status %d, %d bytes, %s' % (rc, size, err))
        # ... and by default (a ceiling far above it).
        os.unlink(out)
        rc, _, err = ray(['-s', 'huge.txt', out], cwd=tmp)
        result(rc == 0 and os.path.exists(out), 'a scene of 64 MiB is read by default',
               'status %d, %s' % (rc, err))
        os.unlink(big)
        test_streamed(tmp)


def test_streamed(tmp):
    """The scene is read in pieces (scan.c, SCAN_CHUNK bytes): a token, a
    comment or a line split between two pieces reads as in one, and the
    limit holds for standard input, whose size is not known ahead."""
    chunk = 256 * 1024
    scene = (b'camera c { pixeldim 4 2 worlddim 8 6 viewpoint 4 3 5 }\n'
             b'material m { diffuse 1 1 1 }\nlight l { location 1 2 3 emissivity 1 1 1 }\n'
             b'sphere s { material m center 1.25 2.5 -3.125 radius 0.75 }\n')
    with open(os.path.join(tmp, 'plain.txt'), 'wb') as f:
        f.write(scene)
    _, _, want = ray(['plain.txt', 'plain.ppm'], cwd=tmp)
    # A comment that ends a few bytes before or after a piece's end, at every
    # place of the text's first tokens.
    for cut in range(0, 64, 3):
        pad = b'#' + b'x' * (chunk - cut - 2) + b'\n'
        with open(os.path.join(tmp, 'split.txt'), 'wb') as f:
            f.write(pad + scene)
        rc, _, log = ray(['split.txt', 'split.ppm'], cwd=tmp)
        ok = rc == 0 and log == want
        if ok:
            with open(os.path.join(tmp, 'split.ppm'), 'rb') as f, open(os.path.join(tmp, 'plain.ppm'), 'rb') as g:
                ok = f.read() == g.read()
        result(ok, 'a scene split %d bytes into a piece reads whole' % cut, log[-300:])
    # A line number past a piece, in an error.
    with open(os.path.join(tmp, 'late.txt'), 'wb') as f:
        f.write(b'\n' * (3 * chunk + 7) + b'camera c { pixeldim 4 two }\n')
    rc, _, err = ray(['late.txt', 'late.ppm'], cwd=tmp)
    want = "ray: late.txt:%d: expected a whole number after 'pixeldim', found 'two'\n" % (3 * chunk + 8)
    result(rc == 1 and err == want, 'a line number three pieces in', '%r, want %r' % (err, want))
    # Standard input past -M 1: refused once the pieces pass it.
    data = scene + b'#' + b'x' * (1024 * 1024) + b'\n'
    rc, _, err = ray(['-s', '-M', '1', '-', 'in.ppm'], cwd=tmp, stdin=data)
    want = 'ray: standard input is larger than the 1 MiB limit\n'
    result(rc == 1 and err == want and not os.path.exists(os.path.join(tmp, 'in.ppm')),
           'standard input past -M 1 is refused', '%d %r' % (rc, err))
    rc, _, err = ray(['-M', '0', 'plain.txt', 'x.ppm'], cwd=tmp)
    result(rc == 1 and '-M needs a size in MiB from 1 to 1048576' in err, '-M 0 is refused', err)


def test_logs():
    mp3 = REFS
    if not os.path.isdir(mp3):
        skip('logs: %s' % NO_REFS)
        return
    for dirpath, _, files in sorted(os.walk(mp3)):
        for name in sorted(files):
            if not name.endswith('.log'):
                continue
            scene = name[:-4] + '.txt'
            if not os.path.exists(os.path.join(dirpath, scene)):
                continue
            rc, _, log = ray([scene, '/dev/null'], cwd=dirpath)
            want = normalise_log(open(os.path.join(dirpath, name), errors='replace').read())
            if want and not want[0].startswith('camera'):
                # fplane0.log comes from a version of the instructor's program
                # that printed no camera: compare the rest.
                camera_lines = 4
            else:
                camera_lines = 0
            got = normalise_log(log)[camera_lines:]
            rel = os.path.relpath(os.path.join(dirpath, name), mp3)
            if rc != 0 and 'cannot open texture' in log:
                # files/proj names ../../images/mike.ppm, a folder the reference
                # set does not have: look for the texture in files/images (-I).
                rc, _, log = ray(['-I', os.path.join(mp3, 'files', 'images'), scene, '/dev/null'], cwd=dirpath)
                got = normalise_log(log)[camera_lines:]
            diff = ''
            if got != want:
                for i, (g, w) in enumerate(zip(got + [''] * len(want), want + [''] * len(got))):
                    if g != w:
                        diff = 'line %d: got %r, want %r' % (i + 1, g, w)
                        break
            result(rc == 0 and got == want, 'log of %s' % rel, diff)


def test_fuzz():
    """The fuzz harness replays the seed corpus and every saved finding cleanly."""
    replay = os.path.join(TESTBIN, 'tests', 'fuzz', 'replay')
    import gen_bad
    import gen_pictures
    with tempfile.TemporaryDirectory() as tmp:
        for name, data, _ in gen_bad.cases('../scenes/textures/checker.ppm'):
            if len(data) < 100000:
                with open(os.path.join(tmp, name), 'wb') as f:
                    f.write(data)
        # ppmdiff's picture readers: malformed PNG, PPM and PGM files, and valid ones of every kind.
        pictures = os.path.join(tmp, 'pictures')
        os.mkdir(pictures)
        for name, data in gen_pictures.malformed() + [(v[0], v[1]) for v in gen_pictures.valid_pngs()]:
            with open(os.path.join(pictures, name), 'wb') as f:
                f.write(data)
        groups = [('scenes', ['scenes']), ('the malformed cases', ['tests/bad', tmp]),
                  ('the malformed and valid pictures', [pictures, 'scenes/textures', 'tests/golden']),
                  ('the fuzz seeds and findings', ['tests/fuzz/seeds', 'tests/fuzz/findings'])]
        for what, paths in groups:
            if WRAP and what == 'the malformed cases':
                paths = ['tests/bad']      # valgrind: the hand-written ones
            count = sum(len([f for f in os.listdir(os.path.join(ROOT, p)) if not f.startswith('.')
                             and os.path.isfile(os.path.join(ROOT, p, f))]) for p in paths)
            try:
                # A finding that hangs again must fail here, not stall the suite.
                p = subprocess.run(EMU + WRAP + [replay] + paths, cwd=ROOT, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, timeout=900)
            except subprocess.TimeoutExpired:
                result(False, 'fuzz harness replays %s' % what, 'no end after 900 s')
                continue
            out = p.stdout.decode()
            result(p.returncode == 0 and out == 'replayed %d inputs\n' % count,
                   'fuzz harness replays %s' % what,
                   'status %d, %r, want %d inputs\n%s' % (p.returncode, out, count, p.stderr.decode()[-2000:]))


def render_modes(scene, cwd, args=(), tmp=None):
    """Render scene in the four modes; return (ok, detail)."""
    outs = []
    for mode in ([], ['-t', '1'], ['-t', '2'], ['-l']):
        out = os.path.join(tmp, 'mode%d.ppm' % len(outs))
        rc, _, err = ray(['-s'] + list(args) + mode + [scene, out], cwd=cwd)
        if rc != 0:
            return False, '%s %s: %s' % (scene, ' '.join(mode), err)
        with open(out, 'rb') as f:
            outs.append(f.read())
    same = all(o == outs[-1] for o in outs)
    return same, '' if same else 'modes differ: default %s, -t 1 %s, -t 2 %s (against -l)' % tuple(
        'same' if o == outs[-1] else 'DIFFERENT' for o in outs[:3])


def shrink(text, w, h):
    """A scene's text with its pixeldim replaced (the same objects, fewer rays)."""
    return re.sub(r'pixeldim\s+\d+\s+\d+', 'pixeldim %d %d' % (w, h), text, count=1)


def test_modes():
    """The hierarchy and the threads (default, -t 1, -t 2) against the course's
    linear scan (-l): byte-identical pictures on every golden scene, every
    instructor scene, the anchors' scenes (made smaller) and a few hundred
    random scenes of tests/gen_scenes.py.  MODES_EVERY=N takes every N-th."""
    import gen_scenes
    every = MODES_EVERY
    with tempfile.TemporaryDirectory() as tmp:
        names = sorted(n for n in os.listdir(os.path.join(ROOT, 'scenes')) if n.endswith('.txt'))
        for name in names[::every]:
            scene = os.path.join('scenes', name)
            ok, detail = render_modes(scene, ROOT, scene_args(scene), tmp)
            result(ok, 'modes %s' % scene, detail)
        mp3 = REFS
        if os.path.isdir(mp3):
            jobs = []
            for dirpath, dirs, files in os.walk(mp3):
                dirs.sort()
                jobs += [(dirpath, f) for f in sorted(files)
                         if f.endswith('.txt') and os.path.exists(os.path.join(dirpath, f[:-4] + '.ppm'))]
            for dirpath, f in jobs[::every]:
                ok, detail = render_modes(f, dirpath, ['-I', os.path.join(mp3, 'files', 'images')], tmp)
                result(ok, 'modes %s' % os.path.relpath(os.path.join(dirpath, f), REFS), detail)
        else:
            skip('modes of the instructor scenes: %s' % NO_REFS)
        anchors = os.path.join(ROOT, '..', 'shared', 'anchors')
        if os.path.isdir(anchors):
            for name, w, h in (('sphfract', 80, 60), ('spheres-100', 64, 48),
                               ('spheres-1000', 64, 48), ('spheres-10000', 32, 24))[::every]:
                path = os.path.join(tmp, name + '.txt')
                with open(os.path.join(anchors, name + '.txt')) as f, open(path, 'w') as g:
                    g.write(shrink(f.read(), w, h))
                ok, detail = render_modes(path, tmp, (), tmp)
                result(ok, 'modes anchors/%s at %dx%d' % (name, w, h), detail)
        else:
            skip('modes of the anchor scenes: no %s' % anchors)
        test_modes_large(tmp, every)
        shutil.copy(os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm'), tmp)
        for seed in range(1, 301, every):
            path = os.path.join(tmp, 'random.txt')
            with open(path, 'w') as f:
                f.write(gen_scenes.scene(seed))
            ok, detail = render_modes(path, tmp, (), tmp)
            result(ok, 'modes tests/gen_scenes.py %d' % seed, detail)


def test_modes_large(tmp, every):
    """The modes on scenes that scripts generate (tests/gen_spheres.py),
    made here, never kept: a dense triangle mesh, 100 000 spheres and a
    million spheres, at small sizes (the hierarchy's build and the light
    buffers at that size are what is tested).  Natively only (under the
    sanitizers or valgrind they would take minutes); the million only when
    every mode case runs (MODES_EVERY=1: make test-plain, test-full), for
    it takes half a minute."""
    import gen_spheres
    if OTHER_BUILD or WRAP:
        skip('modes of the generated large scenes: natively only (too slow in this build)')
        return
    cases = [('a mesh of 20 000 triangles at 48x36', gen_spheres.mesh, 20000, (48, 36)),
             ('100 000 spheres at 40x30', gen_spheres.spheres, 100000, (40, 30))]
    if every == 1:
        cases.append(('1 000 000 spheres at 16x12', gen_spheres.spheres, 1000000, (16, 12)))
    for what, make, n, size in cases:
        path = os.path.join(tmp, 'large.txt')
        with open(path, 'w') as f:
            f.writelines(make(n, 7, size))
        ok, detail = render_modes(path, tmp, (), tmp)
        result(ok, 'modes tests/gen_spheres.py: %s' % what, detail)
        os.unlink(path)
