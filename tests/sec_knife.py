"""tests/sec_knife.py - knife edges (ray -k, the last lines of ray -p;
docs/knife-edges.md).

Recall: every pixel where the x87 and the double renders of a scene differ
is on the mask of both renders, on every instructor scene, every golden
scene and the random scenes of tests/gen_scenes.py (KNIFE_EVERY=N takes
every N-th of those).  Precision: on the instructor's scenes the mask
covers at most 0.5 % of the median scene's pixels and 2 % of the worst's.
The picture is the same bytes with and without -k.  The double renders are
ray -A double where the program has it (ray -V), else a double build's
(RAY_DOUBLE_BUILD, build/double, made here when missing).
"""
import os
import shutil
import struct
import subprocess
import tempfile
import zlib

from harness import (ARITH, EMU, OTHER_BUILD, RAY, REFS, ROOT, NO_REFS, WRAP, ray, result,
                     scene_args, skip)

EVERY = int(os.environ.get('KNIFE_EVERY', '1'))
IMAGES = os.path.join(REFS, 'files', 'images')


def read_pnm(path):
    """(width, height, channels, bytes) of a binary PPM or PGM."""
    with open(path, 'rb') as f:
        data = f.read()
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        fields.append(data[start:pos])
    pos += 1
    magic, w, h, maxval = fields[0], int(fields[1]), int(fields[2]), int(fields[3])
    assert maxval == 255, path
    channels = {b'P6': 3, b'P5': 1}[magic]
    body = data[pos:]
    assert len(body) == w * h * channels, path
    return w, h, channels, body


def png_grey(path):
    """(width, height, bytes) of an 8-bit grey PNG, filters undone."""
    with open(path, 'rb') as f:
        data = f.read()
    assert data[:8] == b'\x89PNG\r\n\x1a\n'
    pos, idat, w = 8, b'', 0
    while pos < len(data):
        n, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b'IHDR':
            w, h, depth, colour = struct.unpack('>IIBB', body[:10])
            assert (depth, colour) == (8, 0), (depth, colour)
        elif kind == b'IDAT':
            idat += body
        pos += 12 + n
    raw, out, prev = zlib.decompress(idat), bytearray(), bytearray(w)
    for y in range(h):
        f, row = raw[y * (w + 1)], bytearray(raw[y * (w + 1) + 1:(y + 1) * (w + 1)])
        for i in range(w):
            a = row[i - 1] if i else 0
            b, c = prev[i], prev[i - 1] if i else 0
            p = a + b - c
            pred = [0, a, b, (a + b) // 2,
                    a if abs(p - a) <= abs(p - b) and abs(p - a) <= abs(p - c)
                    else b if abs(p - b) <= abs(p - c) else c][f]
            row[i] = (row[i] + pred) & 0xff
        out += row
        prev = row
    return w, h, bytes(out)


def double_ray():
    """The command of the double arithmetic: ray -A double, or a double build's ray."""
    if ARITH != 'x87':
        return None
    p = subprocess.run(EMU + WRAP + [RAY, '-V'], stdout=subprocess.PIPE)
    if b'double' in p.stdout.split(b'arithmetics:')[-1] and b'arithmetics:' in p.stdout:
        return EMU + WRAP + [RAY, '-A', 'double']
    build = os.path.join(ROOT, os.environ.get('RAY_DOUBLE_BUILD', 'build/double'))
    if not os.path.exists(os.path.join(build, 'ray')):
        subprocess.run(['make', '-s', 'P=%s/' % os.path.relpath(build, ROOT), 'ARITH=double',
                        os.path.relpath(os.path.join(build, 'ray'), ROOT)], cwd=ROOT,
                       stdout=subprocess.DEVNULL)
    return EMU + WRAP + [os.path.join(build, 'ray')]


def render(cmd, scene, cwd, args, tmp, tag):
    """Render scene with its mask; (picture bytes, mask bytes, w, h) or an error text."""
    out, mask = os.path.join(tmp, tag + '.ppm'), os.path.join(tmp, tag + '.pgm')
    p = subprocess.run(cmd + ['-s'] + args + ['-k', mask, scene, out], cwd=cwd,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if p.returncode != 0:
        return p.stderr.decode(errors='replace')
    w, h, _, pix = read_pnm(out)
    mw, mh, _, m = read_pnm(mask)
    if (mw, mh) != (w, h) or set(m) - {0, 255}:
        return 'the mask is %dx%d with values %s' % (mw, mh, sorted(set(m)))
    return pix, m, w, h


def recall(what, scene, cwd, args, tmp, double, plain=None, sizes=None):
    """The recall check of one scene; the mask's size goes to sizes."""
    a = render(EMU + WRAP + [RAY], scene, cwd, args, tmp, 'x87')
    b = render(double, scene, cwd, args, tmp, 'double')
    if isinstance(a, str) or isinstance(b, str):
        result(False, 'knife %s renders' % what, a if isinstance(a, str) else b)
        return
    (pa, ma, w, h), (pb, mb, _, _) = a, b
    diff = [i for i in range(w * h) if pa[3 * i:3 * i + 3] != pb[3 * i:3 * i + 3]]
    off = [i for i in diff if not (ma[i] and mb[i])]
    where = ', '.join('%d,%d' % (i % w, h - 1 - i // w) for i in off[:3])
    result(not off, 'knife %s: the %d pixels where x87 and double differ are on both masks'
           % (what, len(diff)), '%d are not, first at %s (trace them with ray -p)' % (len(off), where))
    if plain is not None:
        result(plain == pa, 'knife %s: the picture is the same bytes with -k' % what)
        out = os.path.join(tmp, 'double-plain.ppm')
        p = subprocess.run(double + ['-s'] + args + [scene, out], cwd=cwd, stderr=subprocess.PIPE)
        result(p.returncode == 0 and read_pnm(out)[3] == pb,
               'knife %s: the double picture is the same bytes with -k' % what)
    if sizes is not None:
        sizes.append((sum(1 for v in ma if v) / (w * h), what))


def instructor_scenes():
    """(scene, folder, args) of each instructor scene with its picture."""
    jobs = []
    for dirpath, dirs, files in os.walk(REFS):
        dirs.sort()
        for f in sorted(files):
            if f.endswith('.txt') and os.path.exists(os.path.join(dirpath, f[:-4] + '.ppm')):
                jobs.append((f, dirpath, ['-I', IMAGES]))
    aa = os.path.join(REFS, 'files', 'aa')
    if os.path.exists(os.path.join(aa, 'aademo.txt')):
        jobs = [j for j in jobs if j[0] != 'aademo.txt']
        jobs += [('aademo.txt', aa, ['-a', '16']), ('aademo.txt', aa, ['-a', '12'])]
    return jobs


def test_knife():
    """Recall, precision, the mask's files and the traces' knife lines."""
    double = double_ray()
    with tempfile.TemporaryDirectory() as tmp:
        check_files(tmp)
        if double is None:
            skip('knife: README\'s example and the recall: this build has only the double arithmetic')
            return
        readme_example(tmp)
        if os.path.isdir(REFS):
            sizes = []
            for scene, cwd, args in instructor_scenes():
                what = os.path.relpath(os.path.join(cwd, scene), REFS) + ''.join(' ' + a for a in args
                                                                              if a != '-I' and a != IMAGES)
                recall(what, scene, cwd, args, tmp, double, sizes=sizes)
            fr = sorted(sizes)
            if fr:
                median, worst = fr[len(fr) // 2], fr[-1]
                result(median[0] <= 0.005, 'knife precision: the median instructor scene\'s mask '
                       'covers %.3f %% of its pixels (at most 0.5 %%)' % (100 * median[0]))
                result(worst[0] <= 0.02, 'knife precision: the largest instructor mask, %s, covers '
                       '%.3f %% (at most 2 %%)' % (worst[1], 100 * worst[0]))
        else:
            skip('knife recall on the instructor scenes: %s' % NO_REFS)
        for name in sorted(os.listdir(os.path.join(ROOT, 'scenes')))[::EVERY]:
            if not name.endswith('.txt'):
                continue
            scene = os.path.join('scenes', name)
            golden = os.path.join(ROOT, 'tests', 'golden', name[:-4] + '.ppm')
            plain = read_pnm(golden)[3] if os.path.exists(golden) else None
            recall(scene, scene, ROOT, scene_args(os.path.join(ROOT, scene)), tmp, double, plain)
        random_scenes(tmp, double)


def random_scenes(tmp, double):
    """The recall on the random scenes of tests/gen_scenes.py."""
    import gen_scenes
    shutil.copy(os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm'), tmp)
    for seed in range(1, 301, EVERY):
        path = os.path.join(tmp, 'random.txt')
        with open(path, 'w') as f:
            f.write(gen_scenes.scene(seed))
        recall('tests/gen_scenes.py %d' % seed, path, tmp, [], tmp, double)


def readme_example(tmp):
    """README's example of ppmdiff -k on spec1 rendered in double is what the programs print."""
    spec = os.path.join(REFS, 'files', 'spec')
    if not os.path.isdir(spec):
        skip('knife: README\'s spec1 example: %s' % NO_REFS)
        return
    with open(os.path.join(ROOT, 'README.md')) as f:
        text = f.read()
    block = text.split('    $ ./ppmdiff -k mask.pgm spec1.ppm mine.ppm\n', 1)[-1].split('\n\n', 1)[0]
    want = [l[4:] for l in block.splitlines() if l.strip() != '...']
    mask, mine = os.path.join(tmp, 'mask.pgm'), os.path.join(tmp, 'mine.ppm')
    rc, _, err = ray(['-s', '-A', 'double', '-k', mask, 'spec1.txt', mine], cwd=spec)
    p = subprocess.run(EMU + WRAP + [os.path.join(os.path.dirname(RAY), 'ppmdiff'), '-k', mask,
                               'spec1.ppm', mine], cwd=spec, stdout=subprocess.PIPE)
    got = p.stdout.decode().splitlines()
    result(rc == 0 and p.returncode == 0 and len(want) >= 4 and all(l in got for l in want),
           'knife: README\'s ppmdiff -k example on spec1 is what ppmdiff prints',
           'want %s\ngot %s' % (want, got))


def check_files(tmp):
    """The mask as PGM and PNG, with threads and without, and -k's refusals."""
    scene = 'scenes/texplane2.txt'
    args = scene_args(os.path.join(ROOT, scene))
    pgm, png = os.path.join(tmp, 'm.pgm'), os.path.join(tmp, 'm.png')
    rc1, _, e1 = ray(['-s', '-t', '1'] + args + ['-k', pgm, scene, os.path.join(tmp, 'a.ppm')])
    rc2, _, e2 = ray(['-s', '-t', '2'] + args + ['-k', png, scene, os.path.join(tmp, 'b.ppm')])
    if rc1 or rc2:
        result(False, 'knife masks render', e1 + e2)
        return
    w, h, ch, m = read_pnm(pgm)
    pw, ph, pm = png_grey(png)
    result(ch == 1 and (w, h) == (pw, ph) and m == pm,
           'knife: the PGM mask (one thread) and the PNG mask (two) hold the same pixels')
    result(0 < sum(1 for v in m if v) < w * h,
           'knife: texplane2\'s mask marks some pixels and not all (%d of %d)'
           % (sum(1 for v in m if v), w * h))
    # the pixel trace names the decision
    spec = os.path.join(REFS, 'files', 'spec', 'spec1.txt')
    if os.path.exists(spec):
        _, out, _ = ray(['-s', '-p', '0,479', spec])
        lines = out.decode().splitlines()
        result(len(lines) > 1 and lines[-2].startswith("a knife edge: a rectangle's edge, at ")
               and 'within the bound' in lines[-2],
               'knife: ray -p 0,479 on spec1 names the rectangle edge', '\n'.join(lines[-3:]))
    _, out, _ = ray(['-s', '-p', '100,75', scene])
    lines = out.decode().splitlines()
    traced = lines[-2] if len(lines) > 1 else ''
    marked = m[(h - 1 - 75) * w + 100] == 255
    result(traced.startswith('a knife edge') == marked,
           'knife: ray -p 100,75 says what the mask says of the pixel', traced)
    # refusals, before anything is written
    keep = os.path.join(tmp, 'keep.pgm')
    with open(keep, 'wb') as f:
        f.write(b'mine')
    for argv, text in ((['-k', keep, '-p', '1,1', scene], '-k writes a render'),
                       (['-k', '-', scene, os.path.join(tmp, 'c.ppm')], 'the mask may not'),
                       (['-k', os.path.join(tmp, 'same'), scene, os.path.join(tmp, 'same')],
                        'a name of its own'),
                       (['-k', os.path.join(tmp, 'm.jpg'), scene, os.path.join(tmp, 'c.ppm')],
                        'a mask as PGM'),
                       (['-k', keep, 'tests/bad/' + sorted(os.listdir(os.path.join(ROOT, 'tests', 'bad')))[0],
                         os.path.join(tmp, 'c.ppm')], 'ray: ')):
        rc, _, err = ray(['-s'] + argv)
        with open(keep, 'rb') as f:
            kept = f.read() == b'mine'
        result(rc == 1 and text in err and kept, 'knife: ray %s is refused, the mask file untouched'
               % ' '.join(os.path.relpath(a, tmp) if a.startswith(tmp) else a for a in argv), err)
