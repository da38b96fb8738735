"""tests/sec_png.py - ppmdiff's reading, report and exit codes, and PNG output of ray and
ppmdiff -o, decoded by the tests' own decoder.
"""
import os
import re
import shutil
import struct
import subprocess
import tempfile
import zlib

import pnm
import ppmdiff_mask
from harness import EMU, ROOT, PPMDIFF, WRAP, result, skip, ray, ppmdiff, scene_args, snapshot, tmpfs, read_only_output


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
                'largest: x 2, y 1 (file row 0): %s 10 20 30, %s 10 20 0\n'
                'box: x 1..2, y 0..1\n'
                'trace it: %s -p 2,1 scene.txt\n' % (a, d, a, d, ray_here()))
        result(rc == 1 and out == want, 'ppmdiff: the report of a difference', '%r\nwant %r' % (out, want))
        rc, out = ppmdiff(a, e)
        result(rc == 1 and out == 'sizes differ: %s is 3 x 2, %s is 2 x 3\n' % (a, e), 'ppmdiff: sizes differ', out)
        rc, out = ppmdiff(a, h)
        result(rc == 1 and 'largest channel difference' in out, 'ppmdiff: maxval 15 is compared on the 0..255 scale', out)
        for name, path in (('a missing file', os.path.join(tmp, 'none.ppm')), ('a short file', bad)):
            rc, out = ppmdiff(a, path)
            result(rc == 2 and out.startswith('ppmdiff: '), 'ppmdiff: %s exits 2' % name, out)
        where = os.path.join(tmp, 'where.ppm')
        p = subprocess.run(EMU + [PPMDIFF, '-o', where, a, d], stdout=subprocess.PIPE)
        with open(where, 'rb') as f:
            pic = f.read()
        body = pic[len(b'P6 3 2 255\n'):]
        red = [body[3 * i] == 255 and body[3 * i + 1] < 128 for i in range(6)]
        result(p.returncode == 1 and pic.startswith(b'P6 3 2 255\n') and
               red == [False, False, True, False, True, False], 'ppmdiff -o marks the differing pixels', repr(pic))
        p = subprocess.run(EMU + [PPMDIFF, '-o', os.path.join(tmp, 'nodir', 'w.ppm'), a, d],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.startswith(b"ppmdiff: cannot open '"),
               'ppmdiff -o into a missing folder exits 2', p.stderr.decode())
        # -o onto one of the inputs, however it is named: refused, exit 2, both files left as they were.
        os.symlink('d.ppm', os.path.join(tmp, 'd-link.ppm'))
        os.link(a, os.path.join(tmp, 'a-hard.ppm'))
        before = snapshot(tmp)
        for what, out, want in (('the first input', a, "the output '%s' is an input itself" % a),
                                ('the second input', d, "the output '%s' is an input itself" % d),
                                ('the first input by a hard link', os.path.join(tmp, 'a-hard.ppm'),
                                 "the output '%s' is the input '%s' itself" % (os.path.join(tmp, 'a-hard.ppm'), a)),
                                ('the second input by a symbolic link', os.path.join(tmp, 'd-link.ppm'),
                                 "the output '%s' is the input '%s' itself" % (os.path.join(tmp, 'd-link.ppm'), d)),
                                ('the second input by ./', './d.ppm', "the output './d.ppm' is the input '%s' itself"
                                 % d)):
            p = subprocess.run(EMU + [PPMDIFF, '-o', out, a, d], cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            err = p.stderr.decode()
            result(p.returncode == 2 and err == 'ppmdiff: %s\n' % want and p.stdout == b'' and snapshot(tmp) == before,
                   'ppmdiff -o onto %s is refused' % what, 'status %d, stderr %r, want %r' % (p.returncode, err, want))
        p = subprocess.run(EMU + [PPMDIFF, '-q', a, d], stdout=subprocess.PIPE)
        result(p.returncode == 1 and p.stdout == b'', 'ppmdiff -q prints nothing')
        p = subprocess.run(EMU + [PPMDIFF, a], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.startswith(b'usage: ppmdiff'), 'ppmdiff usage')
        test_ppmdiff_options(tmp, write, a, d)
        test_ppmdiff_formats(tmp, write)
        ppmdiff_mask.test_ppmdiff_mask(tmp)


def ray_here(cwd=None):
    """How ppmdiff's hint names ray when run in cwd: ./ray where it has one."""
    return './ray' if os.path.isfile(os.path.join(cwd or os.getcwd(), 'ray')) else 'ray'


def run_ppmdiff(args, cwd=None):
    """Run ppmdiff with args; (status, stdout text, stderr text)."""
    p = subprocess.run(EMU + [PPMDIFF] + args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    return p.returncode, p.stdout.decode('utf-8', 'replace'), p.stderr.decode('utf-8', 'replace')


def test_ppmdiff_options(tmp, write, a, d):
    """The largest difference and its pixel, -f N, the options by getopt's rules, --help, --version."""
    px = bytes([10, 20, 30] * 6)
    other = bytearray(px)
    other[0] = 13                           # file row 0, x 0 (y 1): first, by 3
    other[3 * 4 + 2] = 90                   # file row 1, x 1 (y 0): the largest, by 60
    other[3 * 5 + 1] = 80                   # file row 1, x 2 (y 0): by 60 too, but later
    f = write('f.ppm', b'P6 3 2 255\n' + bytes(other))
    rc, out, _ = run_ppmdiff([a, f])
    want = ('differ: 3 of 6 pixels (50.000%%), largest channel difference 60\n'
            'first: x 0, y 1 (file row 0): %s 10 20 30, %s 13 20 30\n'
            'largest: x 1, y 0 (file row 1): %s 10 20 30, %s 10 20 90\n'
            'box: x 0..2, y 0..1\n'
            'trace it: %s -p 0,1 scene.txt\n' % (a, f, a, f, ray_here()))
    result(rc == 1 and out == want, 'ppmdiff: the first and the largest difference', '%r\nwant %r' % (out, want))
    # The hint names ./ray where the folder has one, else ray.
    with tempfile.TemporaryDirectory() as there:
        hints = []
        for make_ray in (False, True):
            if make_ray:
                open(os.path.join(there, 'ray'), 'w').close()
            hints.append(re.findall(r'trace it: (\S+) -p', run_ppmdiff([a, f], cwd=there)[1]))
        result(hints == [['ray'], ['./ray']], "ppmdiff: the hint says ./ray where there is one", '%r' % hints)
    for tol, status, text in (('0', 1, 'differ: 3 of 6 pixels (50.000%), largest channel difference 60\n'),
                              ('2', 1, 'differ: 3 of 6 pixels (50.000%) by more than 2, largest channel difference 60\n'),
                              ('3', 1, 'differ: 2 of 6 pixels (33.333%) by more than 3, largest channel difference 60\n'
                                       'first: x 1, y 0 (file row 1)'),
                              ('59', 1, 'differ: 2 of 6 pixels (33.333%) by more than 59'),
                              ('60', 0, 'same within 60: 3 x 2 pixels, 3 of them differ, by at most 60\n'),
                              ('255', 0, 'same within 255: 3 x 2 pixels, 3 of them differ, by at most 60\n')):
        for args in (['-f', tol], ['-f' + tol]):
            rc, out, err = run_ppmdiff(args + [a, f])
            result(rc == status and out.startswith(text) and err == '', 'ppmdiff %s: exit %d' % (' '.join(args), status),
                   'status %d, %r' % (rc, out))
    rc, out, _ = run_ppmdiff(['-f', '5', a, a])
    result(rc == 0 and out == 'same: 3 x 2 pixels\n', 'ppmdiff -f 5 on equal pictures: same', out)
    rc, out, err = run_ppmdiff(['-qf60', a, f])
    rc2, out2, _ = run_ppmdiff(['-qf', '59', a, f])
    result(rc == 0 and rc2 == 1 and out == out2 == '' and err == '', 'ppmdiff -qf60, -qf 59: grouped, quiet',
           '%d %d %r' % (rc, rc2, out + out2))
    # -o with -f: only the pixels beyond the tolerance are red.
    where = os.path.join(tmp, 'where-f.ppm')
    rc, _, _ = run_ppmdiff(['-f', '3', '-o', where, a, f])
    with open(where, 'rb') as fin:
        body = fin.read()[len(b'P6 3 2 255\n'):]
    red = [body[3 * i] == 255 and body[3 * i + 1] < 128 for i in range(6)]
    result(rc == 1 and red == [False, False, False, False, True, True], 'ppmdiff -f 3 -o: red beyond the tolerance only',
           repr(red))
    os.unlink(where)
    for value in ('x', '-1', '256', '', '1.5'):
        rc, out, err = run_ppmdiff(['-f', value, a, f])
        result(rc == 2 and out == '' and err == "ppmdiff: -f needs a tolerance from 0 to 255, found '%s'\n" % value,
               'ppmdiff -f %r: refused' % value, err)
    # Options after the files, and -- before a name that begins with '-'.
    shutil.copy(a, os.path.join(tmp, '-a.ppm'))
    rc, out, _ = run_ppmdiff([a, f, '-q'])
    rc2, out2, _ = run_ppmdiff(['--', '-a.ppm', 'a.ppm'], cwd=tmp)
    result(rc == 1 and out == '' and rc2 == 0 and out2 == 'same: 3 x 2 pixels\n',
           "ppmdiff: an option after the files; -- before '-a.ppm'", out + out2)
    os.unlink(os.path.join(tmp, '-a.ppm'))
    rc, out, err = run_ppmdiff(['-h'])
    rc2, out2, _ = run_ppmdiff(['--help'])
    result(rc == rc2 == 0 and out == out2 and out.startswith('usage: ppmdiff [-qS] [-f N] [-k mask] [-o ') and '-f N' in out and '-k MASK' in out and
           'PNG' in out and err == '', 'ppmdiff -h and --help print the usage', out + err)
    rc, out, err = run_ppmdiff(['--version'])
    rc2, out2, _ = run_ppmdiff(['-V'])
    result(rc == rc2 == 0 and out == out2 and re.match(r'ppmdiff \d+\.\d+\n$', out) and err == '',
           'ppmdiff --version and -V', out + err)
    hint = "Try 'ppmdiff -h' for more.\n"
    for args, msg in ((['-x', a, f], "ppmdiff: unknown option '-x'\n"), (['--bogus'], "ppmdiff: unknown option '--bogus'\n"),
                      (['-o'], 'ppmdiff: -o needs a file name\n'), ([a, f, '-f'], 'ppmdiff: -f needs a tolerance\n'),
                      ([a, f, a], 'usage: ppmdiff [-qS] [-f N] [-k mask] [-o diff.ppm|diff.png] a b\n')):
        rc, out, err = run_ppmdiff(args)
        result(rc == 2 and out == '' and err == msg + hint, 'ppmdiff %s: one line and the hint' % ' '.join(
            os.path.basename(x) for x in args), repr(err))


def test_ppmdiff_formats(tmp, write):
    """PNG of every colour type and depth, 16-bit PPM, PGM: read as the picture they hold; malformed ones refused."""
    import gen_pictures
    for name, png, w, h, rgb in gen_pictures.valid_pngs():
        path = write(name, png)
        want = write(name + '.ppm', b'P6 %d %d 255\n' % (w, h) + rgb)
        rc, out, err = run_ppmdiff([path, want])
        result(rc == 0 and out == 'same: %d x %d pixels\n' % (w, h), 'ppmdiff reads %s' % name, out + err)
        os.unlink(path)
        os.unlink(want)
    # 16 bits and grey: the rule of other maxvals, (v 255 + maxval / 2) / maxval; 128 of 65535 is 0, 129 is 1.
    vals = [0, 128, 129, 257, 32767, 32768, 65534, 65535, 1000, 40000, 12345, 255]
    eight = bytes((v * 255 + 32767) // 65535 for v in vals)
    ref = write('ref.ppm', b'P6 2 2 255\n' + eight)
    p6 = write('p6-16.ppm', b'P6 2 2 65535\n' + b''.join(struct.pack('>H', v) for v in vals))
    p3 = write('p3-16.ppm', b'P3\n# sixteen bits\n2 2\n65535\n' + ' '.join(map(str, vals)).encode() + b'\n')
    grey = [0, 129, 40000, 65535]
    g8 = bytes((v * 255 + 32767) // 65535 for v in grey)
    gref = write('gref.ppm', b'P6 2 2 255\n' + bytes(c for c in g8 for _ in range(3)))
    p5 = write('p5-16.pgm', b'P5 2 2 65535\n' + b''.join(struct.pack('>H', v) for v in grey))
    p2 = write('p2-16.pgm', b'P2 2 2 65535\n' + ' '.join(map(str, grey)).encode() + b'\n')
    p5_8 = write('p5-8.pgm', b'P5 2 2 255\n' + g8)
    p5_1000 = write('p5-1000.pgm', b'P5 2 2 1000\n' + b''.join(struct.pack('>H', (v * 1000 + 32767) // 65535)
                                                                for v in grey))
    for what, x, y in (('16-bit P6', p6, ref), ('16-bit P3', p3, ref), ('16-bit P5', p5, gref),
                       ('16-bit P2', p2, gref), ('8-bit P5', p5_8, gref), ('P5 of maxval 1000', p5_1000, gref)):
        rc, out, err = run_ppmdiff([x, y])
        result(rc == 0 and out == 'same: 2 x 2 pixels\n', 'ppmdiff reads %s on the 0..255 scale' % what, out + err)
    off = bytearray(eight)
    off[1] = 1                                  # 128 of 65535 is 0, not 1
    rc, out, _ = run_ppmdiff([p6, write('off.ppm', b'P6 2 2 255\n' + bytes(off))])
    result(rc == 1 and 'largest channel difference 1' in out, 'ppmdiff: 16-bit 128 is 0 on the 0..255 scale', out)
    # ray's own PNG and PPM of a scene: the same picture.
    lab4 = os.path.join(ROOT, 'scenes', 'lab4.txt')
    ray(['-s', lab4, os.path.join(tmp, 'l.png')])
    ray(['-s', lab4, os.path.join(tmp, 'l.ppm')])
    rc, out, err = run_ppmdiff([os.path.join(tmp, 'l.png'), os.path.join(tmp, 'l.ppm')])
    result(rc == 0 and out == 'same: 320 x 240 pixels\n', "ppmdiff reads the PNG that ray writes", out + err)
    rc, out, err = run_ppmdiff([os.path.join(tmp, 'l.png'), os.path.join(ROOT, 'tests', 'golden', 'lab4.ppm')])
    result(rc == 0, "ray's PNG of lab4 against the golden PPM", out + err)
    # Malformed pictures: exit 2 and one line naming the file, never a crash (the fuzz section replays them all
    # under the sanitizers; here a few messages are pinned).
    pinned = {'interlaced.png': 'bad PNG: an interlaced PNG (Adam7), which ppmdiff does not read: save it without '
                                'interlacing',
              'bad-crc.png': "bad PNG: a chunk's CRC is wrong (the file is damaged)",
              'adler.png': "bad PNG: the image data's Adler-32 checksum is wrong",
              'no-iend.png': 'bad PNG: the file ends before its IEND chunk',
              'huge-lying.png': 'bad PNG: the image data is cut short',
              'palette-index.png': 'bad PNG: a palette index past the palette',
              'filter-type-5.png': 'bad PNG: a row of an unknown filter type',
              'maxval-65536.pgm': 'maxval 65536 is not supported (at most 65535)',
              'huge-lying.ppm': 'the image data is cut short (expected 16384 x 16384 pixels)',
              'above-maxval16.pgm': 'a value 1001 above the maxval 1000',
              'p7.ppm': 'not a PPM, PGM or PNG image', 'empty.png': 'not a PPM, PGM or PNG image'}
    good = write('good.ppm', b'P6 1 1 255\n\0\0\0')
    bad = [(n, d) for n, d in gen_pictures.malformed() if n in pinned or n.startswith(('zlib-', 'stored-', 'block-'))]
    for name, data in bad:
        path = write(name, data)
        rc, out, err = run_ppmdiff([good, path])
        want = pinned.get(name)
        result(rc == 2 and out == '' and err.startswith('ppmdiff: %s: ' % path) and err.count('\n') == 1 and
               (want is None or err == 'ppmdiff: %s: %s\n' % (path, want)), 'ppmdiff refuses %s' % name,
               'status %d, %r' % (rc, err))
        os.unlink(path)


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


def png_decode(data, alpha=False):
    """Decode an 8-bit RGB PNG independently of png.c, with Python's zlib.

    Checks the signature, every chunk's CRC, the IHDR fields, that the IDATs
    follow each other, that IEND ends the file, the zlib stream and the
    filter types, and undoes the five filters.  Returns (w, h, RGB bytes top
    row first, the set of filter types used, the zlib stream); raises
    ValueError on anything wrong.  alpha: an 8-bit RGBA picture (a
    browser's screenshot) is taken too, its alpha dropped."""
    chunks = png_chunks(data)
    kinds = [k for k, _ in chunks]
    if not chunks or kinds[0] != b'IHDR' or len(chunks[0][1]) != 13:
        raise ValueError('IHDR is not the first chunk')
    w, h, depth, colour, method, filt, interlace = struct.unpack('>IIBBBBB', chunks[0][1])
    bpp = 4 if alpha and colour == 6 else 3
    if w < 1 or h < 1 or (depth, colour if bpp == 3 else 2, method, filt, interlace) != (8, 2, 0, 0, 0):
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
    n = bpp * w
    if len(raw) != h * (n + 1):
        raise ValueError('%d bytes of image data, want %d' % (len(raw), h * (n + 1)))
    out, prev, types = bytearray(), bytearray(n), set()
    for y in range(h):
        f = raw[y * (n + 1)]
        row = bytearray(raw[y * (n + 1) + 1:(y + 1) * (n + 1)])
        types.add(f)
        if f == 1:
            for i in range(bpp, n):
                row[i] = (row[i] + row[i - bpp]) & 255
        elif f == 2:
            row = bytearray((r + p) & 255 for r, p in zip(row, prev))
        elif f == 3:
            for i in range(n):
                row[i] = (row[i] + ((row[i - bpp] if i >= bpp else 0) + prev[i]) // 2) & 255
        elif f == 4:
            for i in range(n):
                a, b = (row[i - bpp] if i >= bpp else 0), prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif f != 0:
            raise ValueError('row %d: filter type %d' % (y, f))
        out += row
        prev = row
    if bpp == 4:
        out = bytearray(v for i, v in enumerate(out) if i % 4 != 3)
    return w, h, bytes(out), types, stream


def ppm_pixels(path):
    """(w, h, RGB bytes) of a PPM file (tools/pnm.py's reader)."""
    return pnm.read_ppm(path)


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
        p1 = subprocess.run(EMU + [PPMDIFF, '-q', '-o', dppm, a, b])
        p2 = subprocess.run(EMU + [PPMDIFF, '-q', '-o', dpng, a, b])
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
        p = subprocess.run(EMU + [PPMDIFF, '-q', '-o', full, 'tests/golden/lab4.ppm', 'tests/golden/lab4-round.ppm'],
                           cwd=ROOT, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.decode() == "ppmdiff: cannot write '%s': No space left on device\n"
               % full, 'ppmdiff -o onto /dev/full (a link named full.png) exits 2', p.stderr.decode())
        os.unlink(full)
    if WRAP:
        return      # valgrind: the rest runs the same code of png.c again
    p = subprocess.run(EMU + [PPMDIFF, '-o', out, 'tests/golden/lab4.ppm', 'tests/golden/lab4.ppm'], cwd=ROOT,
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
    for name in ('x.png.ppm', 'x'):
        path = os.path.join(tmp, name)
        rc, _, err = ray(['-s', lab4, path])
        with open(path, 'rb') as f:
            head = f.read(3)
        result(rc == 0 and head == b'P6 ', 'a name ending in .ppm or without an extension (%s) gets a PPM' % name, err)
        os.unlink(path)
    # Any other extension is refused (issue 21): a PPM named .pngs would be a surprise.
    path = os.path.join(tmp, 'x.pngs')
    rc, _, err = ray(['-s', lab4, path])
    result(rc == 1 and not os.path.exists(path) and "not '.pngs'" in err, 'a name ending in .pngs is refused', err)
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
    with tmpfs(full, 'size=64k', 'png on a full filesystem') as mounted:
        if mounted:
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
    read_only_output(tmp, lab4, 'x.png', 'png into a read-only folder')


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
