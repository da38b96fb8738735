#!/usr/bin/env python3
"""tests/run.py - the test runner of ray: make test runs it.

Sections (all by default; name some to run only those):
  unit     the C unit tests (tests/unit): vectors, camera, hits, quantisation
  golden   every scenes/NAME.txt rendered and compared with tests/golden/NAME.ppm
  errors   every malformed scene in tests/bad: exact message, exit 1, no image
  corpus   the generated malformed scenes of tests/gen_bad.py, checked likewise
  cli      the command line: usage, stdin/stdout, missing files, write errors
  ppmdiff  ppmdiff's reading, report and exit codes
  png      PNG output of ray and ppmdiff -o, decoded by the test's own decoder
  refcheck tests/refcheck.py and its report on a small REFS folder made of scenes/
  fuzz     the fuzz harness replays scenes/, the malformed cases and tests/fuzz/findings
  logs     the model dump against the instructor's logs (../shared/course-refs)
  tarball  make tar, unpack in an empty folder, build, render, compare

Set RAY_WRAP to run every ray command under a wrapper, for example
RAY_WRAP="valgrind -q --error-exitcode=99 --leak-check=full", RAY_BUILD to
test the programs of another build folder (build-san), CORPUS_EVERY=N to
run only every N-th case of the generated corpus.
Ends with the line "N passed, M failed"; exits 1 when anything failed.
"""
import html.parser
import os
import re
import shlex
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# RAY_BUILD names the folder of another build of the programs (build-san).
BUILD = os.path.join(ROOT, os.environ.get('RAY_BUILD', ''))
RAY = os.path.join(BUILD, 'ray')
PPMDIFF = os.path.join(BUILD, 'ppmdiff')
UNIT = os.path.join(BUILD, 'tests', 'unit')
REFS = os.path.join(ROOT, '..', 'shared', 'course-refs')
WRAP = shlex.split(os.environ.get('RAY_WRAP', ''))

passed = failed = skipped = 0


def result(ok, what, detail=''):
    """Count one check; print it when it fails."""
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print('FAIL %s%s' % (what, ('\n     ' + detail.strip().replace('\n', '\n     ')) if detail else ''))


def skip(what):
    global skipped
    skipped += 1
    print('skipped: %s' % what)


def ray(args, cwd=ROOT, stdin=None, stdout=None):
    """Run ray with args; return (status, stdout bytes, stderr text)."""
    p = subprocess.run(WRAP + [RAY] + args, cwd=cwd, input=stdin,
                       stdout=stdout or subprocess.PIPE, stderr=subprocess.PIPE)
    return p.returncode, p.stdout, p.stderr.decode('utf-8', 'replace')


def ppmdiff(a, b):
    p = subprocess.run([PPMDIFF, a, b], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    return p.returncode, p.stdout.decode()


def scene_args(path):
    """The extra ray options a scene asks for in a '# ray-args:' line."""
    with open(path, errors='replace') as f:
        for line in f:
            m = re.match(r'#\s*ray-args:\s*(.*)', line)
            if m:
                return m.group(1).split()
    return []


def normalise_log(text):
    """A log without blank lines and trailing blanks, as the course compares them."""
    return [l.rstrip() for l in text.splitlines() if l.strip()]


def test_unit():
    p = subprocess.run(WRAP + [UNIT], cwd=ROOT, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT)
    out = p.stdout.decode()
    m = re.search(r'unit: (\d+) passed, (\d+) failed', out)
    if not m:
        result(False, 'unit tests ran', out)
        return
    global passed
    n_pass, n_fail = int(m.group(1)), int(m.group(2))
    passed += n_pass
    for line in out.splitlines():
        if line.startswith('FAIL'):
            result(False, line[5:])
    result(p.returncode == (1 if n_fail else 0), 'unit exit status')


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


def test_cli():
    lab4 = os.path.join('scenes', 'lab4.txt')
    with tempfile.TemporaryDirectory() as tmp:
        rc, so, err = ray(['-h'])
        result(rc == 0 and so.startswith(b'usage: ray') and err == '', 'ray -h prints usage')
        rc, so, err = ray(['-x'])
        result(rc == 1 and "unknown option '-x'" in err and so == b'', 'unknown option')
        rc, so, err = ray(['-I'])
        result(rc == 1 and err.startswith('ray: -I needs a folder'), '-I without a folder', err)
        for bad in (['-q', 'round'], ['-a', '0'], ['-a', 'x'], ['-a', '2000'], ['-q'],
                    ['scenes/lab4.txt']):
            rc, so, err = ray(bad + [lab4, os.path.join(tmp, 'x.ppm')])
            result(rc == 1 and err.startswith('ray: ') and not os.path.exists(os.path.join(tmp, 'x.ppm')),
                   'bad option %s' % ' '.join(bad), err)
        # The 2009 form, stdin to stdout, gives the same picture and the log.
        f1 = os.path.join(tmp, 'f1.ppm')
        rc, _, log1 = ray([lab4, f1])
        with open(os.path.join(ROOT, lab4), 'rb') as f:
            rc2, so, log2 = ray([], stdin=f.read())
        f2 = os.path.join(tmp, 'f2.ppm')
        with open(f2, 'wb') as f:
            f.write(so)
        result(rc == 0 and rc2 == 0 and ppmdiff(f1, f2)[0] == 0 and log1 == log2 and
               log1.startswith('camera       cam\n'), 'stdin/stdout form equals the file form')
        with open(f1, 'rb') as f:
            head = f.read(16)
        result(head.startswith(b'P6 320 240 255\n'), 'PPM header is "P6 W H 255\\n"', repr(head))
        rc, _, err = ray(['-s', lab4, f1])
        result(rc == 0 and err == '', '-s prints nothing', err)
        rc, _, err = ray(['-s', 'no-such-scene.txt', f1])
        result(rc == 1 and err == "ray: cannot open 'no-such-scene.txt': No such file or directory\n",
               'missing scene file', err)
        out = os.path.join(tmp, 'nodir', 'x.ppm')
        rc, _, err = ray(['-s', lab4, out])
        result(rc == 1 and err.startswith("ray: cannot write '%s': No such file" % out),
               'missing output folder', err)
        if os.path.exists('/dev/full'):
            with open('/dev/full', 'wb') as full:
                rc, _, err = ray(['-s', lab4], stdout=full)
            result(rc == 1 and 'No space left on device' in err, 'stdout on /dev/full', err)
            rc, _, err = ray(['-s', lab4, '/dev/full'])
            result(rc == 1 and "cannot write the image to '/dev/full'" in err and
                   os.path.exists('/dev/full'), 'output file /dev/full', err)
        test_texture_maxval(tmp)
        test_full_disk(tmp)
        test_out_of_memory(tmp)
        rc, _, err = ray(['-s', lab4, '/dev/null'])
        result(rc == 0 and os.path.exists('/dev/null') and not os.path.isfile('/dev/null'),
               'a device is written, never renamed over', err)
        result(sorted(os.listdir(tmp)) == ['f1.ppm', 'f2.ppm'],
               'no temporary files left', str(os.listdir(tmp)))


def test_texture_maxval(tmp):
    """A texture of maxval 15 is rescaled to 0..255: it renders as its 255 twin."""
    texels = [(15, 0, 0), (0, 15, 0), (0, 0, 15), (15, 15, 15)]
    scene = ('camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 }\n'
             'material w { ambient 4 4 4 }\n'
             'texture t { filename %s }\n'
             'texplane p { material w normal 0 0 1 point 0 0 -2 xdir 1 0 0 '
             'dimensions 8 6 texname t }\n')
    outs = []
    for name, maxval in (('t15.ppm', 15), ('t255.ppm', 255)):
        with open(os.path.join(tmp, name), 'w') as f:
            f.write('P3 2 2 %d\n' % maxval + ' '.join('%d %d %d' % tuple(v * maxval // 15 for v in t)
                                                     for t in texels) + '\n')
        with open(os.path.join(tmp, name + '.txt'), 'w') as f:
            f.write(scene % name)
        outs.append(os.path.join(tmp, name + '.out.ppm'))
        rc, _, err = ray(['-s', name + '.txt', outs[-1]], cwd=tmp)
        result(rc == 0, 'texture of maxval %d renders' % maxval, err)
    rc, diff = ppmdiff(outs[0], outs[1])
    result(rc == 0, 'texture of maxval 15 is rescaled to 255', diff)
    for name in ('t15.ppm', 't255.ppm'):
        for f in (name, name + '.txt', name + '.out.ppm'):
            if os.path.exists(os.path.join(tmp, f)):
                os.unlink(os.path.join(tmp, f))


def mount_tmpfs(path, options):
    """Mount a small tmpfs at path (root only); False when that cannot be done."""
    os.makedirs(path, exist_ok=True)
    p = subprocess.run(['mount', '-t', 'tmpfs', '-o', options, 'tmpfs', path],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return p.returncode == 0


def test_full_disk(tmp):
    """A full filesystem and a read-only one: a clear message, nothing lost, nothing left."""
    lab4 = os.path.join('scenes', 'lab4.txt')
    full = os.path.join(tmp, 'full')
    if not mount_tmpfs(full, 'size=64k'):
        skip('full filesystem: cannot mount a tmpfs here (needs root)')
        os.rmdir(full)
    else:
        try:
            out = os.path.join(full, 'x.ppm')
            rc, so, err = ray(['-s', lab4, out])
            result(rc == 1 and err == "ray: cannot write the image to '%s': No space left on device\n" % out
                   and os.listdir(full) == [], 'full filesystem, new file', err)
            with open(out, 'wb') as f:
                f.write(b'P6 1 1 255\n\x01\x02\x03')
            rc, so, err = ray(['-s', lab4, out])
            with open(out, 'rb') as f:
                same = f.read() == b'P6 1 1 255\n\x01\x02\x03'
            result(rc == 1 and 'No space left on device' in err and same and os.listdir(full) == ['x.ppm'],
                   'full filesystem keeps the existing image', '%s %s %s' % (err, same, os.listdir(full)))
        finally:
            subprocess.run(['umount', full])
            os.rmdir(full)
    ro = os.path.join(tmp, 'ro')
    if not mount_tmpfs(ro, 'ro,size=64k'):
        skip('read-only folder: cannot mount a tmpfs here (needs root)')
        os.rmdir(ro)
        return
    try:
        out = os.path.join(ro, 'x.ppm')
        rc, so, err = ray(['-s', lab4, out])
        result(rc == 1 and err == "ray: cannot write '%s': Read-only file system\n" % out,
               'unwritable folder', err)
    finally:
        subprocess.run(['umount', ro])
        os.rmdir(ro)


def test_out_of_memory(tmp):
    """A picture too large for the memory there is: reported, not crashed on."""
    if WRAP or os.environ.get('RAY_BUILD'):
        skip('out of memory: not under valgrind or the sanitizers (they reserve the address space)')
        return
    import resource
    scene = os.path.join(tmp, 'big.txt')
    with open(scene, 'w') as f:
        f.write('camera c { pixeldim 16384 16384 worlddim 8 6 viewpoint 4 3 5 }\n')

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (256 << 20, 256 << 20))
    out = os.path.join(tmp, 'big.ppm')
    p = subprocess.run([RAY, '-s', scene, out], preexec_fn=limit, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    result(p.returncode == 1 and p.stderr == b'ray: out of memory for the image\n' and not os.path.exists(out),
           'out of memory for the image', p.stderr.decode())
    os.unlink(scene)


def test_ppmdiff():
    """ppmdiff: P6 and P3, any header, pixels not header bytes, the report, exit codes."""
    px = bytes([10, 20, 30] * 6)           # a 3 x 2 picture
    other = bytearray(px)
    other[3 * 4 + 1] = 25                   # file row 1 (the bottom), x 1: y = 0
    other[3 * 2 + 2] = 0                    # file row 0, x 2: y = 1
    with tempfile.TemporaryDirectory() as tmp:
        def write(name, data):
            path = os.path.join(tmp, name)
            with open(path, 'wb') as f:
                f.write(data)
            return path
        a = write('a.ppm', b'P6 3 2 255\n' + px)
        b = write('b.ppm', b'P6\n# a comment\n3 #another\n  2\n255\n' + px)
        c = write('c.ppm', b'P3\n3 2\n255\n' + ' '.join(str(v) for v in px).encode() + b'\n')
        d = write('d.ppm', b'P6 3 2 255\n' + bytes(other))
        e = write('e.ppm', b'P6 2 3 255\n' + px)
        h = write('h.ppm', b'P3 3 2 15\n' + b' '.join(b'%d' % (v * 15 // 255) for v in px) + b'\n')
        bad = write('bad.ppm', b'P6 3 2 255\n' + px[:5])
        for other_name, path in (('P6 with comments', b), ('P3', c)):
            rc, out = ppmdiff(a, path)
            result(rc == 0 and out.startswith('same: 3 x 2 pixels'), 'ppmdiff: equal to its %s form' % other_name, out)
        rc, out = ppmdiff(a, d)
        want = ('differ: 2 of 6 pixels (33.333%%), largest channel difference 30\n'
                'first: x 2, y 1 (file row 0): %s 10 20 30, %s 10 20 0\n'
                'box: x 1..2, y 0..1\n' % (a, d))
        result(rc == 1 and out == want, 'ppmdiff: the report of a difference', '%r\nwant %r' % (out, want))
        rc, out = ppmdiff(a, e)
        result(rc == 1 and out == 'sizes differ: %s is 3 x 2, %s is 2 x 3\n' % (a, e), 'ppmdiff: sizes differ', out)
        rc, out = ppmdiff(a, h)
        result(rc == 1 and 'largest channel difference' in out, 'ppmdiff: maxval 15 is compared on the 0..255 scale', out)
        for name, path in (('a missing file', os.path.join(tmp, 'none.ppm')), ('a short file', bad)):
            rc, out = ppmdiff(a, path)
            result(rc == 2 and out.startswith('ppmdiff: '), 'ppmdiff: %s exits 2' % name, out)
        where = os.path.join(tmp, 'where.ppm')
        p = subprocess.run([PPMDIFF, '-o', where, a, d], stdout=subprocess.PIPE)
        with open(where, 'rb') as f:
            pic = f.read()
        body = pic[len(b'P6 3 2 255\n'):]
        red = [body[3 * i] == 255 and body[3 * i + 1] < 128 for i in range(6)]
        result(p.returncode == 1 and pic.startswith(b'P6 3 2 255\n') and
               red == [False, False, True, False, True, False], 'ppmdiff -o marks the differing pixels', repr(pic))
        p = subprocess.run([PPMDIFF, '-o', os.path.join(tmp, 'nodir', 'w.ppm'), a, d],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.startswith(b"ppmdiff: cannot open '"),
               'ppmdiff -o into a missing folder exits 2', p.stderr.decode())
        p = subprocess.run([PPMDIFF, '-q', a, d], stdout=subprocess.PIPE)
        result(p.returncode == 1 and p.stdout == b'', 'ppmdiff -q prints nothing')
        p = subprocess.run([PPMDIFF, a], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.startswith(b'usage: ppmdiff'), 'ppmdiff usage')


def png_chunks(data):
    """The chunks of a PNG file as (type, body), checking the signature and every CRC (zlib.crc32)."""
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError('no PNG signature')
    chunks, pos = [], 8
    while pos < len(data):
        if pos + 12 > len(data):
            raise ValueError('a chunk cut short at byte %d' % pos)
        n, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if len(body) != n or pos + 12 + n > len(data):
            raise ValueError('chunk %r cut short' % kind)
        crc, = struct.unpack('>I', data[pos + 8 + n:pos + 12 + n])
        if zlib.crc32(kind + body) != crc:
            raise ValueError('chunk %r at byte %d: bad CRC %08x' % (kind, pos, crc))
        chunks.append((kind, body))
        pos += 12 + n
    return chunks


def png_decode(data):
    """Decode an 8-bit RGB PNG independently of png.c, with Python's zlib.

    Checks the signature, every chunk's CRC, the IHDR fields, that the IDATs
    follow each other, that IEND ends the file, the zlib stream and the
    filter types, and undoes the five filters.  Returns (w, h, RGB bytes top
    row first, the set of filter types used, the zlib stream); raises
    ValueError on anything wrong."""
    chunks = png_chunks(data)
    kinds = [k for k, _ in chunks]
    if not chunks or kinds[0] != b'IHDR' or len(chunks[0][1]) != 13:
        raise ValueError('IHDR is not the first chunk')
    w, h, depth, colour, method, filt, interlace = struct.unpack('>IIBBBBB', chunks[0][1])
    if w < 1 or h < 1 or (depth, colour, method, filt, interlace) != (8, 2, 0, 0, 0):
        raise ValueError('IHDR %r is not an 8-bit RGB picture' % ((w, h, depth, colour, method, filt, interlace),))
    if kinds[-1] != b'IEND' or chunks[-1][1] != b'' or kinds.count(b'IEND') != 1:
        raise ValueError('IEND does not end the file: %r' % kinds)
    idat = [i for i, k in enumerate(kinds) if k == b'IDAT']
    if not idat or idat != list(range(idat[0], idat[0] + len(idat))):
        raise ValueError('the IDAT chunks are missing or not consecutive: %r' % kinds)
    stream = b''.join(chunks[i][1] for i in idat)
    z = zlib.decompressobj()
    try:
        raw = z.decompress(stream)
    except zlib.error as e:
        raise ValueError('zlib: %s' % e)
    if not z.eof or z.unused_data:
        raise ValueError('the zlib stream is incomplete or has trailing bytes')
    n = 3 * w
    if len(raw) != h * (n + 1):
        raise ValueError('%d bytes of image data, want %d' % (len(raw), h * (n + 1)))
    out, prev, types = bytearray(), bytearray(n), set()
    for y in range(h):
        f = raw[y * (n + 1)]
        row = bytearray(raw[y * (n + 1) + 1:(y + 1) * (n + 1)])
        types.add(f)
        if f == 1:
            for i in range(3, n):
                row[i] = (row[i] + row[i - 3]) & 255
        elif f == 2:
            row = bytearray((r + p) & 255 for r, p in zip(row, prev))
        elif f == 3:
            for i in range(n):
                row[i] = (row[i] + ((row[i - 3] if i >= 3 else 0) + prev[i]) // 2) & 255
        elif f == 4:
            for i in range(n):
                a, b = (row[i - 3] if i >= 3 else 0), prev[i]
                c = prev[i - 3] if i >= 3 else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif f != 0:
            raise ValueError('row %d: filter type %d' % (y, f))
        out += row
        prev = row
    return w, h, bytes(out), types, stream


def ppm_pixels(path):
    """(w, h, RGB bytes) of a PPM file (refcheck.py's reader)."""
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import refcheck
    return refcheck.read_ppm(path)


def make_png(w, h, raw_rows, bad_crc=False, drop_iend=False):
    """A PNG made here with Python's zlib from rows already filtered (bytes with their filter type byte)."""
    def chunk(kind, body):
        crc = zlib.crc32(kind + body) ^ (1 if bad_crc and kind == b'IDAT' else 0)
        return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', crc)
    png = (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
           chunk(b'IDAT', zlib.compress(b''.join(raw_rows))))
    return png if drop_iend else png + chunk(b'IEND', b'')


def png_fails(data):
    """The decoder's complaint about data, or None when it decodes."""
    try:
        png_decode(data)
    except ValueError as e:
        return str(e)
    return None


def test_png_decoder():
    """The test's own decoder: all five filters against rows filtered by hand, and bad files refused."""
    # A 2 x 5 picture, one filter type per row, filtered by hand (RFC 2083, 6).
    pixels = bytes([10, 20, 30, 40, 50, 60,  11, 22, 33, 44, 55, 66,  12, 20, 40, 50, 50, 70,
                    100, 0, 7, 200, 3, 9,  90, 5, 250, 180, 10, 20])
    rows = [bytes([0, 10, 20, 30, 40, 50, 60]),         # None
            bytes([1, 11, 22, 33, 33, 33, 33]),         # Sub: minus the pixel to the left
            bytes([2, 1, 254, 7, 6, 251, 4]),           # Up: minus the pixel above
            bytes([3, 94, 246, 243, 125, 234, 227]),    # Average of left and above, rounded down
            bytes([4, 246, 5, 243, 236, 5, 26])]        # Paeth
    good = make_png(2, 5, rows)
    try:
        w, h, px, types, _ = png_decode(good)
        ok = (w, h, px, types) == (2, 5, pixels, {0, 1, 2, 3, 4})
        detail = 'got %r' % ((w, h, list(px), types),)
    except ValueError as e:
        ok, detail = False, str(e)
    result(ok, 'png decoder: the five filter types undone as filtered by hand', detail)
    for what, data in (('a bad CRC', make_png(2, 5, rows, bad_crc=True)),
                       ('no IEND', make_png(2, 5, rows, drop_iend=True)),
                       ('a cut file', good[:-20]),
                       ('a filter type 5', make_png(2, 5, rows[:4] + [b'\x05' + rows[4][1:]])),
                       ('no signature', b'\x89PNG\r\n\x1a\x00' + good[8:])):
        why = png_fails(data)
        result(why is not None, 'png decoder refuses %s' % what, 'it decoded')


def pngcheck(path):
    """pngcheck's verdict on path: (ok, its output), or None when pngcheck is absent."""
    if not shutil.which('pngcheck'):
        return None
    p = subprocess.run(['pngcheck', path], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    out = p.stdout.decode('utf-8', 'replace')
    return p.returncode == 0 and out.startswith('OK: '), out


def check_png_file(what, png_path, want_w, want_h, want_px):
    """Decode png_path and compare it with the picture; pngcheck it when there is pngcheck."""
    with open(png_path, 'rb') as f:
        data = f.read()
    try:
        w, h, px, types, stream = png_decode(data)
    except ValueError as e:
        result(False, '%s decodes' % what, str(e))
        return None
    same = (w, h) == (want_w, want_h) and px == want_px
    detail = ''
    if not same:
        if (w, h) != (want_w, want_h):
            detail = 'size %d x %d, want %d x %d' % (w, h, want_w, want_h)
        else:
            i = next(i for i in range(len(px)) if px[i] != want_px[i]) // 3
            detail = 'first differing pixel: file row %d, x %d' % (i // w, i % w)
    result(same, '%s decodes to the same pixels' % what, detail)
    checked = pngcheck(png_path)
    if checked is not None:
        result(checked[0], '%s passes pngcheck' % what, checked[1])
    return data, types, stream


def test_png_scenes(tmp):
    """Every scene rendered as PNG and as PPM: the same pixels, at most half the size, real compression."""
    names = sorted(n[:-4] for n in os.listdir(os.path.join(ROOT, 'scenes')) if n.endswith('.txt'))
    if WRAP:
        names = [n for n in names if n in ('texplane1', 'aa1')]   # valgrind: two small ones
    if shutil.which('pngcheck') is None:
        skip('pngcheck is not installed: the PNGs are checked by the test\'s own decoder only')
    all_types, btypes = set(), set()
    for name in names:
        scene = os.path.join('scenes', name + '.txt')
        ppm, png = os.path.join(tmp, name + '.ppm'), os.path.join(tmp, name + '.png')
        if WRAP:
            # valgrind: the golden image stands for the PPM render (the golden section compares them).
            shutil.copy(os.path.join(ROOT, 'tests', 'golden', name + '.ppm'), ppm)
            rc1, err1 = 0, ''
        else:
            rc1, _, err1 = ray(['-s'] + scene_args(scene) + [scene, ppm])
        rc2, _, err2 = ray(['-s'] + scene_args(scene) + [scene, png])
        if rc1 != 0 or rc2 != 0:
            result(False, 'png: render %s as PPM and PNG' % scene, err1 + err2)
            continue
        w, h, px = ppm_pixels(ppm)
        got = check_png_file('png of %s' % scene, png, w, h, px)
        if got is None:
            continue
        data, types, stream = got
        all_types |= types
        ppm_size = os.path.getsize(ppm)
        result(len(data) <= ppm_size / 2, 'png of %s is at most half its PPM' % scene,
               '%d bytes, the PPM %d' % (len(data), ppm_size))
        # The first deflate block's type (bits 1-2 after the 2-byte zlib header): 1 fixed, 2 dynamic.
        btype = (stream[2] >> 1) & 3 if len(stream) > 2 else 0
        btypes.add(btype)
        result(btype in (1, 2), 'png of %s is compressed with Huffman codes, not stored' % scene,
               'block type %d' % btype)
        os.unlink(ppm)
        os.unlink(png)
    if not WRAP:
        result(all_types == {0, 1, 2, 3, 4}, 'png rows are filtered by all five filter types across the scenes',
               'used %s' % sorted(all_types))
        result(2 in btypes, 'png: some pictures are coded with dynamic Huffman codes',
               'first block types %s' % sorted(btypes))


def test_png_ppmdiff(tmp):
    """ppmdiff -o x.png: the same picture as -o x.ppm, for real renders and random pictures of odd sizes."""
    import random
    rng = random.Random(9)
    cases = [('lab4 against lab4-round', os.path.join(ROOT, 'tests', 'golden', 'lab4.ppm'),
              os.path.join(ROOT, 'tests', 'golden', 'lab4-round.ppm'))]
    for w, h in ((1, 1), (3, 2), (700, 1), (1, 300), (300, 300)):
        a = bytes(rng.randrange(256) for _ in range(3 * w * h))
        b = bytes(v if rng.random() < 0.9 else rng.randrange(256) for v in a)
        pa, pb = os.path.join(tmp, 'r%dx%d-a.ppm' % (w, h)), os.path.join(tmp, 'r%dx%d-b.ppm' % (w, h))
        for path, px in ((pa, a), (pb, b)):
            with open(path, 'wb') as f:
                f.write(b'P6 %d %d 255\n' % (w, h) + px)
        cases.append(('random %d x %d pictures' % (w, h), pa, pb))
    for what, a, b in cases:
        dppm, dpng = os.path.join(tmp, 'd.ppm'), os.path.join(tmp, 'd.png')
        p1 = subprocess.run([PPMDIFF, '-q', '-o', dppm, a, b])
        p2 = subprocess.run([PPMDIFF, '-q', '-o', dpng, a, b])
        if p1.returncode not in (0, 1) or p2.returncode != p1.returncode or not os.path.exists(dpng):
            result(False, 'ppmdiff -o d.png, %s' % what, 'status %d and %d' % (p1.returncode, p2.returncode))
            continue
        w, h, px = ppm_pixels(dppm)
        got = check_png_file('ppmdiff -o d.png, %s,' % what, dpng, w, h, px)
        if got and what.startswith('random 300'):
            n = sum(1 for k, _ in png_chunks(got[0]) if k == b'IDAT')
            result(n > 1, 'ppmdiff -o d.png: a large picture spans several IDAT chunks', '%d IDAT' % n)
        os.unlink(dppm)
        os.unlink(dpng)


def test_png_errors(tmp):
    """Writing a PNG fails as writing a PPM does: a message, exit 1, nothing lost, nothing left."""
    lab4 = os.path.join('scenes', 'lab4.txt')
    old = b'an existing picture'
    out = os.path.join(tmp, 'nodir', 'x.png')
    rc, so, err = ray(['-s', lab4, out])
    result(rc == 1 and err == "ray: cannot write '%s': No such file or directory\n" % out and
           not os.path.exists(os.path.dirname(out)), 'png into a missing folder', err)
    full = os.path.join(tmp, 'full.png')
    if os.path.exists('/dev/full'):
        os.symlink('/dev/full', full)
        rc, _, err = ray(['-s', lab4, full])
        result(rc == 1 and err == "ray: cannot write the image to '%s': No space left on device\n" % full,
               'png onto /dev/full (a link named full.png)', err)
        p = subprocess.run([PPMDIFF, '-q', '-o', full, 'tests/golden/lab4.ppm', 'tests/golden/lab4-round.ppm'],
                           cwd=ROOT, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.decode() == "ppmdiff: cannot write '%s': No space left on device\n"
               % full, 'ppmdiff -o onto /dev/full (a link named full.png) exits 2', p.stderr.decode())
        os.unlink(full)
    if WRAP:
        return      # valgrind: the rest runs the same code of png.c again
    p = subprocess.run([PPMDIFF, '-o', out, 'tests/golden/lab4.ppm', 'tests/golden/lab4.ppm'], cwd=ROOT,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    result(p.returncode == 2 and p.stderr.decode().startswith("ppmdiff: cannot open '%s'" % out),
           'ppmdiff -o x.png into a missing folder exits 2', p.stderr.decode())
    keep = os.path.join(tmp, 'keep.png')
    with open(keep, 'wb') as f:
        f.write(old)
    rc, _, err = ray(['-s', os.path.join('tests', 'bad', 'empty.txt'), keep])
    with open(keep, 'rb') as f:
        same = f.read() == old
    result(rc == 1 and same and sorted(os.listdir(tmp)) == ['keep.png'],
           'a bad scene leaves an existing .png untouched', '%s %s %s' % (err, same, os.listdir(tmp)))
    rc, _, err = ray(['-s', lab4, keep])
    with open(keep, 'rb') as f:
        head = f.read(8)
    result(rc == 0 and head == b'\x89PNG\r\n\x1a\n' and sorted(os.listdir(tmp)) == ['keep.png'],
           'a good render replaces the .png, leaving no temporary file', err)
    os.unlink(keep)
    for name in ('x.png.ppm', 'x.pngs', 'x'):
        path = os.path.join(tmp, name)
        rc, _, err = ray(['-s', lab4, path])
        with open(path, 'rb') as f:
            head = f.read(3)
        result(rc == 0 and head == b'P6 ', 'a name not ending in .png (%s) gets a PPM' % name, err)
        os.unlink(path)
    path = os.path.join(tmp, 'X.PNG')
    rc, _, err = ray(['-s', lab4, path])
    with open(path, 'rb') as f:
        head = f.read(8)
    result(rc == 0 and head == b'\x89PNG\r\n\x1a\n', 'a name ending in .PNG gets a PNG', err)
    os.unlink(path)
    test_png_full_disk(tmp)


def test_png_full_disk(tmp):
    """A full filesystem and a read-only one, for a PNG (root only: tmpfs mounts)."""
    lab4 = os.path.join('scenes', 'lab4.txt')
    full = os.path.join(tmp, 'fullfs')
    if not mount_tmpfs(full, 'size=64k'):
        skip('png on a full filesystem: cannot mount a tmpfs here (needs root)')
        os.rmdir(full)
    else:
        try:
            out = os.path.join(full, 'x.png')
            with open(out, 'wb') as f:
                f.write(b'an existing picture')
            try:
                with open(os.path.join(full, 'filler'), 'wb') as f:
                    while True:
                        f.write(b'\0' * 4096)
                        f.flush()
            except OSError:
                pass
            rc, _, err = ray(['-s', lab4, out])
            with open(out, 'rb') as f:
                same = f.read() == b'an existing picture'
            result(rc == 1 and err == "ray: cannot write the image to '%s': No space left on device\n" % out
                   and same and sorted(os.listdir(full)) == ['filler', 'x.png'],
                   'png on a full filesystem keeps the existing file', '%s %s %s' % (err, same, os.listdir(full)))
            os.unlink(out)
            rc, _, err = ray(['-s', lab4, out])
            result(rc == 1 and 'No space left on device' in err and os.listdir(full) == ['filler'],
                   'png on a full filesystem leaves nothing', '%s %s' % (err, os.listdir(full)))
        finally:
            subprocess.run(['umount', full])
            os.rmdir(full)
    ro = os.path.join(tmp, 'rofs')
    if not mount_tmpfs(ro, 'ro,size=64k'):
        skip('png into a read-only folder: cannot mount a tmpfs here (needs root)')
        os.rmdir(ro)
        return
    try:
        out = os.path.join(ro, 'x.png')
        rc, _, err = ray(['-s', lab4, out])
        result(rc == 1 and err == "ray: cannot write '%s': Read-only file system\n" % out,
               'png into a read-only folder', err)
    finally:
        subprocess.run(['umount', ro])
        os.rmdir(ro)


def test_png():
    """PNG output (png.c): decoded here and compared with the PPM, its size, its errors."""
    if not WRAP:    # valgrind: ray's PNGs only (ppmdiff and the decoder do not run under it)
        test_png_decoder()
        with tempfile.TemporaryDirectory() as tmp:
            test_png_ppmdiff(tmp)
    with tempfile.TemporaryDirectory() as tmp:
        test_png_scenes(tmp)
    with tempfile.TemporaryDirectory() as tmp:
        test_png_errors(tmp)


class PageImages(html.parser.HTMLParser):
    """A refcheck report: its rows (their cells' text, [img NAME] for a picture, and the
    verdict, in bold) and every picture it names (img src and a href)."""
    def __init__(self):
        super().__init__()
        self.rows, self.names, self.imgs, self.tags = [], [], [], set()
        self.in_row = self.bold = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.add(tag)
        if tag == 'tr':
            self.rows.append({'cells': [], 'verdict': ''})
            self.in_row = True
        elif tag == 'td' and self.in_row:
            self.rows[-1]['cells'].append('')
        elif tag == 'b' and self.in_row:
            self.bold = True
        elif tag == 'img':
            self.imgs.append(a)
            self.names.append(a.get('src'))
            if self.in_row and self.rows[-1]['cells']:
                self.rows[-1]['cells'][-1] += '[img %s]' % a.get('src')
        elif tag == 'a':
            self.names.append(a.get('href'))

    def handle_endtag(self, tag):
        if tag == 'tr':
            self.in_row = False
        elif tag == 'b':
            self.bold = False

    def handle_data(self, data):
        if self.in_row and self.rows[-1]['cells']:
            self.rows[-1]['cells'][-1] += data
            if self.bold:
                self.rows[-1]['verdict'] += data


def test_refcheck():
    """tests/refcheck.py on a small REFS folder made of our scenes: its report, refcheck/index.html."""
    golden = os.path.join(ROOT, 'tests', 'golden')
    scenes = os.path.join(ROOT, 'scenes')
    with tempfile.TemporaryDirectory() as tmp:
        refs, out = os.path.join(tmp, 'refs'), os.path.join(tmp, 'report')
        os.makedirs(os.path.join(refs, 'sub'))
        os.makedirs(os.path.join(refs, 'files', 'spec'))
        shutil.copytree(os.path.join(scenes, 'textures'), os.path.join(refs, 'sub', 'textures'))
        copies = {'lab4': '', 'texplane1': 'sub', 'walls': ''}
        for name, sub in copies.items():
            shutil.copy(os.path.join(scenes, name + '.txt'), os.path.join(refs, sub))
            shutil.copy(os.path.join(golden, name + '.ppm'), os.path.join(refs, sub))
        # walls.ppm with one pixel changed (file row 2, x 5): a difference not listed, FAILED.
        w, h, px = ppm_pixels(os.path.join(golden, 'walls.ppm'))
        px = bytearray(px)
        i = 3 * (2 * w + 5)
        px[i:i + 3] = bytes([px[i] ^ 0x80, px[i + 1], px[i + 2]])
        with open(os.path.join(refs, 'walls.ppm'), 'wb') as f:
            f.write(b'P6 %d %d 255\n' % (w, h) + bytes(px))
        # files/spec/spec1 (a name of tests/known-differences.txt): lab4 with 3 pixels of column 0 changed.
        lw, lh, lpx = ppm_pixels(os.path.join(golden, 'lab4.ppm'))
        lpx = bytearray(lpx)
        for row in (0, 7, 100):
            lpx[3 * row * lw] ^= 0x10
        shutil.copy(os.path.join(scenes, 'lab4.txt'), os.path.join(refs, 'files', 'spec', 'spec1.txt'))
        with open(os.path.join(refs, 'files', 'spec', 'spec1.ppm'), 'wb') as f:
            f.write(b'P3\n# as text\n%d %d\n255\n' % (lw, lh) + b' '.join(b'%d' % v for v in lpx) + b'\n')
        # A scene that does not render.
        with open(os.path.join(refs, 'broken.txt'), 'w') as f:
            f.write('camera c { pixeldim 20 10 }\n')
        shutil.copy(os.path.join(golden, 'lab4.ppm'), os.path.join(refs, 'broken.ppm'))
        p = subprocess.run([sys.executable, os.path.join(ROOT, 'tests', 'refcheck.py'), '-o', out, refs],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        text = p.stdout.decode()
        result(p.returncode == 1 and text.endswith('refcheck: 5 scenes, 2 exact, 1 known differences, 2 failed\n'),
               'refcheck on a small REFS folder: its verdicts and exit status', text)
        index = os.path.join(out, 'index.html')
        if not os.path.exists(index):
            result(False, 'refcheck writes index.html', os.listdir(out) if os.path.isdir(out) else out)
            return
        page = PageImages()
        with open(index) as f:
            source = f.read()
        page.feed(source)
        rows = {r['cells'][0]: r['cells'] for r in page.rows if r['cells']}
        verdicts = {r['cells'][0]: r['verdict'] for r in page.rows if r['cells']}
        want = {'broken.ppm': 'FAILED to render', 'files/spec/spec1.ppm': 'known difference',
                'lab4.ppm': 'exact', 'sub/texplane1.ppm': 'exact', 'walls.ppm': 'FAILED'}
        result(verdicts == want and all(len(r) == 5 for r in rows.values()),
               'refcheck report: one row per scene with its verdict', '%r\nwant %r' % (verdicts, want))
        result('1 of %d pixels' % (w * h) in ''.join(rows.get('walls.ppm', [])) and
               '3 of %d pixels' % (lw * lh) in ''.join(rows.get('files/spec/spec1.ppm', [])),
               'refcheck report: the numbers of the differences', repr(rows.get('walls.ppm')))
        shown = [sum('[img' in c for c in r[1:4]) for k, r in sorted(rows.items())]
        result(shown == [1, 3, 3, 3, 3], 'refcheck report: three pictures a row, the reference only when ray fails',
               '%r' % shown)
        result('script' not in page.tags and not re.search(r'(src|href)="(https?:|/)', source),
               'refcheck report opens from disk: no script, no server, relative names only')
        bad, sizes = [], {}
        for name in sorted(set(page.names)):
            path = os.path.join(out, name)
            try:
                with open(path, 'rb') as f:
                    sizes[name] = png_decode(f.read())[:2]
            except (OSError, ValueError) as e:
                bad.append('%s: %s' % (name, e))
        result(len(page.names) == 2 * 13 and not bad, 'refcheck report: every picture it names exists and decodes',
               '%d names\n%s' % (len(page.names), '\n'.join(bad)))
        wrong = []
        for i in page.imgs:
            pw, ph = sizes.get(i.get('src'), (0, 0))
            tw, th = i.get('width', ''), i.get('height', '')
            if not (tw.isdigit() and th.isdigit() and 0 < int(tw) <= pw and 0 < int(th) <= ph and
                    abs(int(tw) * ph - int(th) * pw) <= pw):
                wrong.append('%s %sx%s of %dx%d' % (i.get('src'), tw, th, pw, ph))
        result(not wrong, 'refcheck report: every thumbnail has the width and height of its picture, scaled',
               '\n'.join(wrong))
        # The pictures hold what they say: ours and the reference of lab4, the red pixel of walls.
        img = os.path.join(out, 'img')
        names = sorted(os.listdir(img))

        def decoded(suffix, scene):
            n = [x for x in names if x.endswith('-%s-%s.png' % (scene, suffix))]
            if len(n) != 1:
                return None
            with open(os.path.join(img, n[0]), 'rb') as f:
                return png_decode(f.read())[2]
        lab4 = ppm_pixels(os.path.join(golden, 'lab4.ppm'))[2]
        result(decoded('ours', 'lab4') == lab4 and decoded('ref', 'lab4') == lab4,
               'refcheck report: our lab4 and its reference are the picture')
        diff = decoded('diff', 'walls') or b''
        red = [k for k in range(len(diff) // 3) if diff[3 * k] == 255 and diff[3 * k + 1] < 128]
        result(red == [2 * w + 5], 'refcheck report: the differences picture marks the changed pixel',
               'red pixels %r' % red[:10])
        result(decoded('ref', 'files_spec_spec1') == bytes(lpx), 'refcheck report: a P3 reference is shown as it is')


def test_logs():
    mp3 = os.path.join(REFS, 'mp3')
    if not os.path.isdir(mp3):
        skip('logs: %s is absent' % mp3)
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


def test_tarball():
    tar = os.path.join(ROOT, 'sphere.tar.gz')
    p = subprocess.run(['make', '-s', 'tar'], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if p.returncode != 0 or not os.path.exists(tar):
        result(False, 'make tar', p.stdout.decode())
        return
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(['tar', '-xzf', tar], cwd=tmp, check=True)
        p = subprocess.run(['make', '-s'], cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        result(p.returncode == 0 and p.stdout == b'', 'the tarball builds with no warnings', p.stdout.decode())
        if p.returncode != 0:
            return
        theirs = os.path.join(tmp, 'theirs.ppm')
        ours = os.path.join(tmp, 'ours.ppm')
        a = subprocess.run([os.path.join(tmp, 'ray'), '-s', 'scenes/lab4.txt', theirs], cwd=tmp)
        b = ray(['-s', 'scenes/lab4.txt', ours])
        rc, diff = ppmdiff(theirs, ours)
        result(a.returncode == 0 and b[0] == 0 and rc == 0, 'the tarball renders lab4 as the tree does', diff)


def test_corpus():
    """The generated corpus (tests/gen_bad.py): every case as the hand-written ones."""
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import gen_bad
    texture = os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm')
    every = int(os.environ.get('CORPUS_EVERY', '1'))
    with tempfile.TemporaryDirectory() as tmp:
        for n, (name, data, want) in enumerate(gen_bad.cases(texture)):
            if n % every:
                continue
            with open(os.path.join(tmp, name), 'wb') as f:
                f.write(data)
            check_bad_scene(tmp, name, 'ray: %s:%s' % (name, want), keep_dir=True)
            os.unlink(os.path.join(tmp, name))
        # A scene larger than the 64 MiB limit.
        big = os.path.join(tmp, 'huge.txt')
        with open(big, 'wb') as f:
            f.write(b'camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 }\n')
            f.write((b'#' + b'x' * 1023 + b'\n') * (64 * 1024 + 1))
        check_bad_scene(tmp, 'huge.txt', 'ray: huge.txt is larger than the 64 MiB limit', keep_dir=True)


def test_fuzz():
    """The fuzz harness replays the seed corpus and every saved finding cleanly."""
    replay = os.path.join(BUILD, 'tests', 'fuzz', 'replay')
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import gen_bad
    with tempfile.TemporaryDirectory() as tmp:
        for name, data, _ in gen_bad.cases('../scenes/textures/checker.ppm'):
            if len(data) < 100000:
                with open(os.path.join(tmp, name), 'wb') as f:
                    f.write(data)
        groups = [('scenes', ['scenes']), ('the malformed cases', ['tests/bad', tmp]),
                  ('the fuzz seeds and findings', ['tests/fuzz/seeds', 'tests/fuzz/findings'])]
        for what, paths in groups:
            if WRAP and what == 'the malformed cases':
                paths = ['tests/bad']      # valgrind: the hand-written ones
            count = sum(len([f for f in os.listdir(os.path.join(ROOT, p)) if not f.startswith('.')
                             and os.path.isfile(os.path.join(ROOT, p, f))]) for p in paths)
            p = subprocess.run(WRAP + [replay] + paths, cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
            out = p.stdout.decode()
            result(p.returncode == 0 and out == 'replayed %d inputs\n' % count,
                   'fuzz harness replays %s' % what,
                   'status %d, %r, want %d inputs\n%s' % (p.returncode, out, count, p.stderr.decode()[-2000:]))


SECTIONS = [('unit', test_unit), ('golden', test_golden), ('errors', test_errors),
            ('corpus', test_corpus),
            ('cli', test_cli), ('ppmdiff', test_ppmdiff), ('png', test_png), ('refcheck', test_refcheck),
            ('fuzz', test_fuzz), ('logs', test_logs), ('tarball', test_tarball)]


def total(path):
    """Add up the counts that the runs of make test left in path, and print them."""
    runs = [tuple(map(int, l.split())) for l in open(path) if l.strip()] if os.path.exists(path) else []
    p = sum(r[0] for r in runs)
    f = sum(r[1] for r in runs)
    if len(runs) != 3:
        f += 1
        print('FAIL make test: %d of its 3 runs (native, sanitizers, valgrind) reported' % len(runs))
    print('make test: the native, ASan+UBSan and valgrind runs together:')
    print('%d passed, %d failed' % (p, f))
    return 1 if f else 0


def main():
    if sys.argv[1:2] == ['--total']:
        return total(sys.argv[2])
    wanted = sys.argv[1:] or [name for name, _ in SECTIONS]
    for name, fn in SECTIONS:
        if name in wanted:
            before = passed + failed
            fn()
            print('%-8s %d checks' % (name, passed + failed - before))
    print('%d passed, %d failed%s' % (passed, failed, ', %d skipped' % skipped if skipped else ''))
    if os.environ.get('RESULTS_FILE'):
        with open(os.environ['RESULTS_FILE'], 'a') as f:
            f.write('%d %d\n' % (passed, failed))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
