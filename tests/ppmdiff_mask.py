"""tests/ppmdiff_mask.py - ppmdiff -k MASK (part of the ppmdiff section, tests/sec_png.py):
the differing pixels sorted on and off the knife edges a mask marks, checked against
the test's own count of the same arrays; the exit statuses with and without -S; the
kinds of mask it reads and those it refuses; the picture of the differences; and the
instructor's spec1 against a render in double arithmetic, whose 53 differing pixels a
mask of them covers.
"""
import os
import random
import struct
import subprocess
import zlib

import pnm
from gen_pictures import SIG, chunk, pack_row
from harness import ARITH, EMU, PPMDIFF, RAY, REFS, NO_REFS, ROOT, WRAP, result, skip

W, H = 7, 5


def run(args, cwd=None):
    """Run ppmdiff with args; (status, stdout text, stderr text)."""
    p = subprocess.run(EMU + WRAP + [PPMDIFF] + args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    return p.returncode, p.stdout.decode('utf-8', 'replace'), p.stderr.decode('utf-8', 'replace')


def ray_here():
    """How ppmdiff's hint names ray when run here: ./ray where the folder has one."""
    return './ray' if os.path.isfile('ray') else 'ray'


def diffs(a, b, w, h, tol=0):
    """[(index, largest channel difference)] of the pixels of a and b (RGB bytes) that
    differ by more than tol, in file order."""
    out = []
    for i in range(w * h):
        d = max(abs(a[3 * i + c] - b[3 * i + c]) for c in range(3))
        if d > tol:
            out.append((i, d))
    return out


def pixel_line(what, i, a, b, an, bn, w, h):
    """ppmdiff's line of pixel i: 'what: x X, y Y (file row R): a R G B, b R G B', y from the bottom."""
    row = i // w
    return '%s: x %d, y %d (file row %d): %s %d %d %d, %s %d %d %d\n' % (
        what, i % w, h - 1 - row, row, an, a[3 * i], a[3 * i + 1], a[3 * i + 2], bn, b[3 * i], b[3 * i + 1],
        b[3 * i + 2])


def first_largest(ds):
    """The first pixel of ds and the first of its largest difference."""
    top = max(d for _, d in ds)
    return ds[0][0], next(i for i, d in ds if d == top), top


def expected(a, b, an, bn, mask, w, h, tol=0):
    """The report ppmdiff -k should print, and its status without -S, made here from the
    arrays: a and b RGB bytes, mask a list of 0/1 a pixel."""
    ds = diffs(a, b, w, h, tol)
    marked = sum(mask)
    mask_line = 'mask: %d of %d pixels (%.3f%%) are knife edges\n' % (marked, w * h, 100.0 * marked / (w * h))
    if not ds:
        return 'same: %d x %d pixels\n' % (w, h) + mask_line, 0
    first, largest, top = first_largest(ds)
    xs = [i % w for i, _ in ds]
    ys = [h - 1 - i // w for i, _ in ds]
    text = 'differ: %d of %d pixels (%.3f%%)%s, largest channel difference %d\n' % (
        len(ds), w * h, 100.0 * len(ds) / (w * h), ' by more than %d' % tol if tol else '', top)
    text += pixel_line('first', first, a, b, an, bn, w, h) + pixel_line('largest', largest, a, b, an, bn, w, h)
    text += 'box: x %d..%d, y %d..%d\n' % (min(xs), max(xs), min(ys), max(ys)) + mask_line
    sides = {'on': [(i, d) for i, d in ds if mask[i]], 'off': [(i, d) for i, d in ds if not mask[i]]}
    for side in ('on', 'off'):
        part = sides[side]
        if not part:
            text += '%s the knife edges: none\n' % side
            continue
        f, l, t = first_largest(part)
        text += '%s the knife edges: %s, largest channel difference %d\n' % (
            side, 'all %d' % len(ds) if len(part) == len(ds) else '%d of %d' % (len(part), len(ds)), t)
        text += pixel_line('  first', f, a, b, an, bn, w, h) + pixel_line('  largest', l, a, b, an, bn, w, h)
    trace = sides['off'][0][0] if sides['off'] else first
    text += 'trace it: %s -p %d,%d scene.txt\n' % (ray_here(), trace % w, h - 1 - trace // w)
    return text, 1 if sides['off'] else 0


def pgm(w, h, vals, kind='P5', maxval=255):
    """A PGM of the samples vals, binary (P5, two bytes a sample above 255) or text (P2)."""
    if kind == 'P2':
        return b'P2\n# a mask\n%d %d\n%d\n' % (w, h, maxval) + ' '.join(map(str, vals)).encode() + b'\n'
    body = b''.join(struct.pack('>H', v) for v in vals) if maxval > 255 else bytes(vals)
    return b'P5 %d %d %d\n' % (w, h, maxval) + body


def png(w, h, samples, colour=0, depth=8):
    """A PNG of colour type colour and bit depth depth; samples a row's worth of channel values a row."""
    rows = [b'\0' + pack_row(samples[y], depth) for y in range(h)]
    return (SIG + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, depth, colour, 0, 0, 0)) +
            chunk(b'IDAT', zlib.compress(b''.join(rows))) + chunk(b'IEND', b''))


def pictures():
    """Two W x H pictures that differ in a dozen pixels, by 1 to 60, two of them by the
    largest; the pixels that differ, in file order."""
    rng = random.Random(20)
    a = bytes(rng.randrange(70, 180) for _ in range(3 * W * H))
    b = bytearray(a)
    changed = sorted(rng.sample(range(W * H), 12))
    for n, i in enumerate(changed):
        d = 60 if n in (4, 9) else 1 + n * 3         # two of the largest: the first of them is reported
        c = 3 * i + n % 3
        b[c] = a[c] + d if n % 2 else a[c] - d
    return a, bytes(b), changed


def test_ppmdiff_mask(tmp):
    """ppmdiff -k: the report and the status against the test's own count; -S; masks of every
    kind it reads, those it refuses; -o with a mask; spec1 against a render in double."""
    def write(name, data):
        path = os.path.join(tmp, name)
        with open(path, 'wb') as f:
            f.write(data)
        return path
    a, b, changed = pictures()
    pa = write('ka.ppm', b'P6 %d %d 255\n' % (W, H) + a)
    pb = write('kb.ppm', b'P6 %d %d 255\n' % (W, H) + b)
    # Masks: all the differing pixels and a few more (all on), and the same without two
    # of them, one of them the first (some off).
    extra = [i for i in range(W * H) if i not in changed][::5]
    masks = {}
    for what, marked in (('all on', set(changed) | set(extra)),
                         ('some off', (set(changed) | set(extra)) - {changed[0], changed[7]}),
                         ('none on', set(extra)), ('empty', set())):
        masks[what] = [1 if i in marked else 0 for i in range(W * H)]
    for what, mask in masks.items():
        path = write('m.pgm', pgm(W, H, [255 * m for m in mask]))
        want, status = expected(a, b, pa, pb, mask, W, H)
        rc, out, err = run(['-k', path, pa, pb])
        result(rc == status and out == want and err == '', 'ppmdiff -k, a mask with %s: the report, exit %d'
               % (what, status), 'status %d\n%s\nwant\n%s' % (rc, out + err, want))
        for flag in ('-S', '--strict'):
            rc, out2, _ = run([flag, '-k', path, pa, pb])
            result(rc == 1 and out2 == out, 'ppmdiff %s -k, a mask with %s: exit 1, the same report' % (flag, what),
                   'status %d' % rc)
        rc, out, err = run(['-qk', path, pa, pb])
        rc2, out2, err2 = run(['-qSk', path, pa, pb])
        result(rc == status and rc2 == 1 and out + out2 + err + err2 == '',
               'ppmdiff -qk, -qSk, a mask with %s: exit %d and 1, quiet' % (what, status), '%d %d' % (rc, rc2))
        # A tolerance: only the pixels beyond it are sorted.
        want, status = expected(a, b, pa, pb, mask, W, H, tol=10)
        rc, out, _ = run(['-f', '10', '-k', path, pa, pb])
        result(rc == status and out == want, 'ppmdiff -f 10 -k, a mask with %s: the report, exit %d'
               % (what, status), 'status %d\n%s\nwant\n%s' % (rc, out, want))
    result(expected(a, b, pa, pb, masks['all on'], W, H)[1] == 0 and
           expected(a, b, pa, pb, masks['some off'], W, H)[1] == 1, 'ppmdiff -k: the cases tried include exit 0 and 1')
    # No difference: exit 0, with or without -S, and the mask's size.
    path = write('m.pgm', pgm(W, H, [255 * m for m in masks['some off']]))
    want = 'same: %d x %d pixels\nmask: %d of %d pixels (%.3f%%) are knife edges\n' % (
        W, H, sum(masks['some off']), W * H, 100.0 * sum(masks['some off']) / (W * H))
    for args in (['-k', path], ['-S', '-k', path]):
        rc, out, err = run(args + [pa, pa])
        result(rc == 0 and out == want and err == '', 'ppmdiff %s on equal pictures: same, exit 0' % args[0],
               'status %d, %r' % (rc, out + err))
    test_mask_kinds(tmp, write, a, b, pa, pb, masks['some off'])
    test_mask_refused(tmp, write, pa, pb)
    test_mask_picture(tmp, write, a, b, pa, pb, masks['some off'])
    test_mask_spec1(tmp)


def test_mask_kinds(tmp, write, a, b, pa, pb, mask):
    """Every kind of mask ppmdiff reads gives the same report: a nonzero sample is a knife
    edge, whatever the maxval (1 of 65535, which is 0 on the 0..255 scale, too)."""
    want, status = expected(a, b, pa, pb, mask, W, H)
    rows = lambda vals: [vals[y * W:(y + 1) * W] for y in range(H)]
    kinds = (('P5, maxval 255, marks 255', 'm.pgm', pgm(W, H, [255 * m for m in mask])),
             ('P5, maxval 255, marks 1 to 255', 'm.pgm', pgm(W, H, [m * (1 + i * 7 % 255) for i, m in
                                                                    enumerate(mask)])),
             ('P2, maxval 1', 'm.pgm', pgm(W, H, mask, 'P2', 1)),
             ('P5, maxval 65535, marks 1', 'm.pgm', pgm(W, H, mask, 'P5', 65535)),
             ('P2, maxval 65535, marks 1', 'm.pgm', pgm(W, H, mask, 'P2', 65535)),
             ('an 8-bit grey PNG, marks 255', 'm.png', png(W, H, rows([255 * m for m in mask]))),
             ('an 8-bit grey PNG, marks 1', 'm.png', png(W, H, rows(mask))))
    for what, name, data in kinds:
        path = write(name, data)
        rc, out, err = run(['-k', path, pa, pb])
        result(rc == status and out == want and err == '', 'ppmdiff -k reads a mask: %s' % what,
               'status %d\n%s' % (rc, out + err))
        os.unlink(path)


def test_mask_refused(tmp, write, pa, pb):
    """A mask of the wrong size or kind, cut short, missing, or no file: one line naming it, exit 2."""
    kinds = 'a mask is a PGM (P5, P2) or an 8-bit grey PNG'
    grey = [[0] * W for _ in range(H)]
    cases = (('m.pgm', pgm(W - 1, H, [0] * ((W - 1) * H)), 'the mask is %d x %d pixels, the pictures %d x %d'
              % (W - 1, H, W, H)),
             ('m.png', png(W, H + 1, grey + [[0] * W]), 'the mask is %d x %d pixels, the pictures %d x %d'
              % (W, H + 1, W, H)),
             ('m.ppm', b'P6 %d %d 255\n' % (W, H) + bytes(3 * W * H), 'a colour PPM is not a mask: ' + kinds),
             ('m3.ppm', b'P3 1 1 255\n0 0 0\n', 'a colour PPM is not a mask: ' + kinds),
             ('rgb.png', png(W, H, [[0] * 3 * W for _ in range(H)], colour=2), 'an RGB PNG is not a mask: ' + kinds),
             ('g16.png', png(W, H, grey, depth=16), 'a 16-bit grey PNG is not a mask: ' + kinds),
             ('g1.png', png(W, H, grey, depth=1), 'a grey PNG of fewer than 8 bits is not a mask: ' + kinds),
             ('ga.png', png(W, H, [[0] * 2 * W for _ in range(H)], colour=4),
              'a grey and alpha PNG is not a mask: ' + kinds),
             ('short.pgm', pgm(W, H, [0] * (W * H))[:-3], 'the image data is cut short (expected %d x %d pixels)'
              % (W, H)),
             ('short.png', png(W, H, grey)[:-12], 'bad PNG: the file ends before its IEND chunk'),
             ('cut.png', png(W, H, grey)[:-20], 'bad PNG: a chunk runs past the end of the file'),
             ('above.pgm', pgm(W, H, [0] * (W * H - 1) + [9], 'P2', 8), 'a value 9 above the maxval 8'),
             ('text.pgm', b'a mask, honestly\n', 'not a mask: ' + kinds),
             ('empty.pgm', b'', 'not a mask: ' + kinds))
    for name, data, msg in cases:
        path = write(name, data)
        rc, out, err = run(['-k', path, pa, pb])
        result(rc == 2 and out == '' and err == 'ppmdiff: %s: %s\n' % (path, msg),
               'ppmdiff -k refuses %s' % name, 'status %d, %r\nwant %r' % (rc, out + err, msg))
        os.unlink(path)
    missing = os.path.join(tmp, 'none.pgm')
    rc, out, err = run(['-k', missing, pa, pb])
    result(rc == 2 and out == '' and err.startswith("ppmdiff: cannot open '%s': " % missing),
           'ppmdiff -k with a missing mask exits 2', err)
    rc, out, err = run([pa, pb, '-k'])
    result(rc == 2 and out == '' and err == "ppmdiff: -k needs a mask file\nTry 'ppmdiff -h' for more.\n",
           'ppmdiff -k without its file: one line and the hint', err)
    # -o onto the mask is refused before anything is written, as onto the pictures.
    path = write('m.pgm', pgm(W, H, [0] * (W * H)))
    before = open(path, 'rb').read()
    rc, out, err = run(['-k', path, '-o', path, pa, pb])
    result(rc == 2 and err == "ppmdiff: the output '%s' is an input itself\n" % path and
           open(path, 'rb').read() == before, 'ppmdiff -k m -o m: refused, the mask kept', err)


def test_mask_picture(tmp, write, a, b, pa, pb, mask):
    """-o with -k: differences off the knife edges red, on them blue, the other knife edges
    dimmed blue, the rest the first picture dimmed."""
    path = write('m.pgm', pgm(W, H, [255 * m for m in mask]))
    for name in ('kd.ppm', 'kd.png'):
        where = os.path.join(tmp, name)
        rc, _, err = run(['-k', path, '-o', where, pa, pb])
        try:
            w, h, px = pnm.read_ppm(where) if name.endswith('.ppm') else _png_rgb(where)
        except (OSError, ValueError) as e:
            result(False, 'ppmdiff -k -o %s: the picture' % name, str(e))
            continue
        got, want = [], []
        changed = {i for i, _ in diffs(a, b, W, H)}
        for i in range(W * H):
            r, g, bl = px[3 * i:3 * i + 3]
            dim = (a[3 * i] + a[3 * i + 1] + a[3 * i + 2]) // 12
            kind = ('red' if r == 255 and g == bl < 128 else 'blue' if bl == 255 and r == g < 128 else
                    'dim blue' if r == g == dim and bl == dim + 128 else 'dim' if r == g == bl == dim else '?')
            got.append(kind)
            want.append(('blue' if mask[i] else 'red') if i in changed else 'dim blue' if mask[i] else 'dim')
        result(rc == 1 and (w, h) == (W, H) and got == want and {'red', 'blue', 'dim blue', 'dim'} <= set(want),
               'ppmdiff -k -o %s: red off the knife edges, blue on them, the mask dimmed blue' % name,
               'status %d %s\n%r\nwant %r' % (rc, err, got, want))
        os.unlink(where)


def _png_rgb(path):
    """(w, h, RGB bytes) of a PNG, by the tests' own decoder."""
    from sec_png import png_decode
    with open(path, 'rb') as f:
        return png_decode(f.read())[:3]


def test_mask_spec1(tmp):
    """The instructor's spec1 against a render in double arithmetic: 53 pixels differ
    (docs/arithmetic.md); with a mask of them and a few more, all 53 on the knife edges and
    exit 0; with one of them left out, that one off them and exit 1; with the mask ray -k
    writes, all 53 on it."""
    spec = os.path.join(REFS, 'files', 'spec')
    ref = os.path.join(spec, 'spec1.ppm')
    if not os.path.exists(ref):
        skip('ppmdiff -k on spec1: ' + NO_REFS)
        return
    from sec_arith import arithmetics
    double = os.path.join(ROOT, 'build', 'double', 'ray')
    if ARITH == 'double':
        ray = EMU + WRAP + [RAY]
    elif 'double' in arithmetics(RAY):
        ray = EMU + WRAP + [RAY, "-A", "double"]
    elif os.path.exists(double):
        ray = [double]
    else:
        skip('ppmdiff -k on spec1: this ray has no -A double and there is no build/double/ray '
             '(make P=build/double/ ARITH=double build/double/ray)')
        return
    ours = os.path.join(tmp, 'spec1-double.ppm')
    p = subprocess.run(ray + ['-s', 'spec1.txt', ours], cwd=spec, stderr=subprocess.PIPE)
    if p.returncode != 0:
        result(False, 'ppmdiff -k on spec1: render it in double', p.stderr.decode())
        return
    w, h, rpx = pnm.read_ppm(ref)
    _, _, opx = pnm.read_ppm(ours)
    changed = [i for i, _ in diffs(rpx, opx, w, h)]
    marked = set(changed) | set(range(0, w * h, 997))
    mask = [1 if i in marked else 0 for i in range(w * h)]
    path = os.path.join(tmp, 'spec1-mask.pgm')
    with open(path, 'wb') as f:
        f.write(pgm(w, h, [255 * m for m in mask]))
    want, _ = expected(rpx, opx, ref, ours, mask, w, h)
    rc, out, err = run(['-k', path, ref, ours])
    result(len(changed) == 53 and rc == 0 and out == want and 'on the knife edges: all 53,' in out and
           'off the knife edges: none\n' in out, 'ppmdiff -k on spec1 in double: all 53 on the knife edges, exit 0',
           '%d pixels differ, status %d\n%s' % (len(changed), rc, out + err))
    rc, _, _ = run(['-S', '-k', path, ref, ours])
    result(rc == 1, 'ppmdiff -S -k on spec1 in double: exit 1')
    mask[changed[len(changed) // 2]] = 0
    with open(path, 'wb') as f:
        f.write(pgm(w, h, [255 * m for m in mask]))
    want, _ = expected(rpx, opx, ref, ours, mask, w, h)
    rc, out, err = run(['-k', path, ref, ours])
    result(rc == 1 and out == want and 'on the knife edges: 52 of 53,' in out and 'off the knife edges: 1 of 53,' in out,
           'ppmdiff -k on spec1 in double, a mask without one of them: that one off, exit 1', out + err)
    # The mask ray -k writes of spec1 (this build's render, either arithmetic) holds them all too.
    kmask, kpic = os.path.join(tmp, 'spec1-k.pgm'), os.path.join(tmp, 'spec1-k.ppm')
    p = subprocess.run(EMU + WRAP + [RAY, "-s", "-k", kmask, 'spec1.txt', kpic], cwd=spec, stderr=subprocess.PIPE)
    rc, out, err = run(['-k', kmask, ref, ours]) if p.returncode == 0 else (p.returncode, '', p.stderr.decode())
    result(rc == 0 and 'on the knife edges: all 53,' in out and 'off the knife edges: none\n' in out,
           "ppmdiff -k with ray -k's own mask of spec1: all 53 on the knife edges, exit 0", out + err)
