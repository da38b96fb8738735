"""tests/gen_pictures.py - pictures for ppmdiff's readers (out/pngread.c, ppmread.c):
valid PNGs of every colour type and bit depth, filter and kind of deflate block, with
the 8-bit RGB they must decode to; and malformed PNG, PPM and PGM files (cut short,
bytes flipped with and without their CRCs mended, broken deflate streams, lying
headers), which ppmdiff must refuse with a message and the fuzz harness replays
under the sanitizers (tests/sec_png.py, tests/sec_scenes.py).  Deterministic: the
same files every run.
"""
import random
import struct
import zlib

SIG = b'\x89PNG\r\n\x1a\n'
# (colour type, bit depth) of every kind PNG has; channels of each colour type.
KINDS = [(0, 1), (0, 2), (0, 4), (0, 8), (0, 16), (2, 8), (2, 16), (3, 1), (3, 2), (3, 4), (3, 8),
         (4, 8), (4, 16), (6, 8), (6, 16)]
CHANNELS = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}


def chunk(kind, body):
    """One PNG chunk, with its CRC."""
    return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', zlib.crc32(kind + body))


def level8(v, depth):
    """A sample on the 0..255 scale, by ppmdiff's rule: (v 255 + max / 2) / max."""
    top = (1 << depth) - 1
    return v if depth == 8 else (v * 255 + top // 2) // top


def pack_row(samples, depth):
    """Samples of one row as the bytes of a scanline of that bit depth."""
    if depth == 16:
        return b''.join(struct.pack('>H', s) for s in samples)
    if depth == 8:
        return bytes(samples)
    out, acc, n = bytearray(), 0, 0
    for s in samples:
        acc = acc << depth | s
        n += depth
        if n == 8:
            out.append(acc)
            acc = n = 0
    if n:
        out.append(acc << (8 - n))
    return bytes(out)


def paeth(a, b, c):
    """PNG's Paeth predictor."""
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else b if pb <= pc else c


def filter_rows(rows, bpp):
    """Filter each scanline, row y with filter type y % 5: every filter is met."""
    out, up = bytearray(), bytes(len(rows[0]))
    for y, row in enumerate(rows):
        ft = y % 5
        f = bytearray([ft])
        for i, x in enumerate(row):
            a = row[i - bpp] if i >= bpp else 0
            b = up[i]
            c = up[i - bpp] if i >= bpp else 0
            pred = (0, a, b, (a + b) // 2, paeth(a, b, c))[ft]
            f.append((x - pred) & 255)
        out += f
        up = row
    return bytes(out)


def make_png(w, h, colour, depth, rng, level=6, strategy=None, idat_size=None, extra=True):
    """A valid PNG of random samples; returns (file bytes, the RGB bytes it decodes to, raw scanlines)."""
    ch = CHANNELS[colour]
    top = (1 << depth) - 1
    nplte = min(256, 1 << depth) if colour == 3 else 0
    plte = bytes(rng.randrange(256) for _ in range(3 * nplte))
    rows, rgb = [], bytearray()
    for _ in range(h):
        samples = [rng.randrange(nplte) if colour == 3 else rng.choice((0, top, rng.randrange(top + 1)))
                   for _ in range(w * ch)]
        rows.append(pack_row(samples, depth))
        for x in range(w):
            px = samples[x * ch:(x + 1) * ch]
            if colour == 3:
                rgb += plte[3 * px[0]:3 * px[0] + 3]
            elif colour in (0, 4):
                rgb += bytes([level8(px[0], depth)] * 3)
            else:
                rgb += bytes(level8(v, depth) for v in px[:3])
    bpp = max(1, ch * depth // 8)
    raw = filter_rows(rows, bpp)
    c = zlib.compressobj(level, zlib.DEFLATED, 15, 9, strategy if strategy is not None else zlib.Z_DEFAULT_STRATEGY)
    data = c.compress(raw) + c.flush()
    body = SIG + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, depth, colour, 0, 0, 0))
    if extra:
        body += chunk(b'tEXt', b'Comment\x00made by tests/gen_pictures.py')
    if colour == 3:
        body += chunk(b'PLTE', plte)
        if extra:
            body += chunk(b'tRNS', bytes([128] * nplte))
    step = idat_size or len(data) or 1
    for i in range(0, max(len(data), 1), step):
        body += chunk(b'IDAT', data[i:i + step])
    return body + chunk(b'IEND', b''), bytes(rgb), raw


def valid_pngs():
    """(name, PNG bytes, width, height, RGB bytes) for every kind, deflate level and strategy."""
    rng = random.Random(2101)
    out = []
    for colour, depth in KINDS:
        for w, h, level, strategy, idat, tag in ((7, 5, 6, None, None, 'dyn'), (13, 6, 0, None, None, 'stored'),
                                                  (9, 11, 9, zlib.Z_FIXED, 7, 'fixed-split'),
                                                  (1, 1, 9, None, None, '1x1')):
            png, rgb, _ = make_png(w, h, colour, depth, rng, level, strategy, idat)
            out.append(('c%d-d%d-%s.png' % (colour, depth, tag), png, w, h, rgb))
    # A larger picture: matches reach far back, several dynamic blocks.
    png, rgb, _ = make_png(300, 200, 2, 8, rng, 9)
    out.append(('c2-d8-large.png', png, 300, 200, rgb))
    return out


def reframe(png, mutate):
    """Rebuild a PNG, each chunk's (type, body) passed through mutate, with CRCs mended."""
    pos, out = 8, bytearray(SIG)
    while pos + 12 <= len(png):
        n, kind = struct.unpack('>I4s', png[pos:pos + 8])
        body = png[pos + 8:pos + 8 + n]
        got = mutate(kind, body)
        if got is not None:
            out += chunk(*got)
        pos += 12 + n
    return bytes(out)


def ihdr(w, h, depth, colour, interlace=0, comp=0, filt=0):
    """An IHDR chunk."""
    return chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, depth, colour, comp, filt, interlace))


def bad_pngs():
    """(name, bytes) of malformed PNG files."""
    rng = random.Random(2102)
    base, _, raw = make_png(6, 4, 2, 8, rng, 9, extra=False)
    pal, _, praw = make_png(5, 3, 3, 4, rng, 6)
    grey16, _, _ = make_png(4, 4, 0, 16, rng, 0)
    zdata = zlib.compress(raw)
    cases = [('empty.png', b''), ('signature-only.png', SIG), ('signature-cut.png', SIG[:5]),
             ('no-iend.png', base[:-12]), ('no-idat.png', SIG + ihdr(6, 4, 8, 2) + chunk(b'IEND', b'')),
             ('ihdr-not-first.png', SIG + chunk(b'tEXt', b'a\x00b') + base[8:]),
             ('interlaced.png', reframe(base, lambda k, b: (k, b[:12] + b'\x01') if k == b'IHDR' else (k, b))),
             ('interlace-2.png', reframe(base, lambda k, b: (k, b[:12] + b'\x02') if k == b'IHDR' else (k, b))),
             ('compression-1.png', reframe(base, lambda k, b: (k, b[:10] + b'\x01' + b[11:]) if k == b'IHDR' else (k, b))),
             ('filter-method-1.png', reframe(base, lambda k, b: (k, b[:11] + b'\x01' + b[12:]) if k == b'IHDR' else (k, b))),
             ('ihdr-short.png', reframe(base, lambda k, b: (k, b[:12]) if k == b'IHDR' else (k, b))),
             ('two-ihdr.png', SIG + ihdr(6, 4, 8, 2) + base[8:]),
             ('palette-no-plte.png', reframe(pal, lambda k, b: None if k == b'PLTE' else (k, b))),
             ('palette-short.png', reframe(pal, lambda k, b: (k, b[:6]) if k == b'PLTE' else (k, b))),
             ('plte-not-3.png', reframe(pal, lambda k, b: (k, b[:7]) if k == b'PLTE' else (k, b))),
             ('plte-after-idat.png', SIG + ihdr(1, 1, 8, 3) + chunk(b'IDAT', zlib.compress(b'\x00\x00')) +
              chunk(b'PLTE', b'\x01\x02\x03') + chunk(b'IEND', b'')),
             ('unknown-critical.png', base[:33] + chunk(b'ABCD', b'x') + base[33:]),
             ('idat-split.png', SIG + ihdr(6, 4, 8, 2) + chunk(b'IDAT', zdata[:10]) + chunk(b'tEXt', b'a\x00b') +
              chunk(b'IDAT', zdata[10:]) + chunk(b'IEND', b'')),
             ('idat-empty.png', SIG + ihdr(6, 4, 8, 2) + chunk(b'IDAT', b'') + chunk(b'IEND', b'')),
             ('zlib-header.png', SIG + ihdr(6, 4, 8, 2) + chunk(b'IDAT', b'\x78\x00' + zdata[2:]) + chunk(b'IEND', b'')),
             ('zlib-fdict.png', SIG + ihdr(6, 4, 8, 2) + chunk(b'IDAT', b'\x78\xbb' + zdata[2:]) + chunk(b'IEND', b'')),
             ('zlib-method.png', SIG + ihdr(6, 4, 8, 2) + chunk(b'IDAT', b'\x79\x9c' + zdata[2:]) + chunk(b'IEND', b'')),
             ('adler.png', SIG + ihdr(6, 4, 8, 2) + chunk(b'IDAT', zdata[:-1] + bytes([zdata[-1] ^ 1])) +
              chunk(b'IEND', b'')),
             ('adler-missing.png', SIG + ihdr(6, 4, 8, 2) + chunk(b'IDAT', zdata[:-4]) + chunk(b'IEND', b'')),
             ('too-much-data.png', SIG + ihdr(6, 3, 8, 2) + chunk(b'IDAT', zdata) + chunk(b'IEND', b'')),
             ('too-little-data.png', SIG + ihdr(6, 5, 8, 2) + chunk(b'IDAT', zdata) + chunk(b'IEND', b'')),
             ('huge-lying.png', SIG + ihdr(16384, 16384, 16, 6) + chunk(b'IDAT', zdata) + chunk(b'IEND', b'')),
             ('too-wide.png', SIG + ihdr(16385, 1, 8, 2) + chunk(b'IDAT', zdata) + chunk(b'IEND', b'')),
             ('zero-height.png', SIG + ihdr(6, 0, 8, 2) + chunk(b'IDAT', zdata) + chunk(b'IEND', b'')),
             ('width-2^32-1.png', SIG + ihdr(0xffffffff, 1, 8, 2) + chunk(b'IDAT', zdata) + chunk(b'IEND', b'')),
             ('chunk-length-huge.png', base[:33] + b'\x7f\xff\xff\xffIDAT' + base[41:]),
             ('bad-crc.png', base[:-13] + bytes([base[-13] ^ 0x40]) + base[-12:]),
             ('stored-nlen.png', SIG + ihdr(1, 1, 8, 2) + chunk(b'IDAT', b'\x78\x01\x01\x04\x00\x00\x00' +
                                                              b'\x00\x01\x02\x03' + b'\x00\x00\x00\x00') +
              chunk(b'IEND', b'')),
             ('block-type-3.png', SIG + ihdr(1, 1, 8, 2) + chunk(b'IDAT', b'\x78\x01\x07\x00') + chunk(b'IEND', b'')),
             ('filter-type-5.png', SIG + ihdr(2, 1, 8, 0) + chunk(b'IDAT', zlib.compress(b'\x05\x01\x02')) +
              chunk(b'IEND', b'')),
             ('palette-index.png', SIG + ihdr(2, 1, 8, 3) + chunk(b'PLTE', b'\x01\x02\x03') +
              chunk(b'IDAT', zlib.compress(b'\x00\x00\x07')) + chunk(b'IEND', b'')),
             ('bad-depth.png', SIG + ihdr(2, 1, 4, 2) + chunk(b'IDAT', zlib.compress(b'\x00\x00\x07')) +
              chunk(b'IEND', b'')),
             ('bad-colour.png', SIG + ihdr(2, 1, 8, 5) + chunk(b'IDAT', zlib.compress(b'\x00\x00\x07')) +
              chunk(b'IEND', b'')),
             ('grey16-cut.png', grey16[:len(grey16) // 2])]
    # Every cut of a small file, and of a palette one.
    for name, png in (('rgb', base), ('pal', pal)):
        for n in range(0, len(png), 3):
            cases.append(('cut-%s-%04d.png' % (name, n), png[:n]))
    # Bytes flipped anywhere, the CRCs left alone: the CRC check must catch them.
    for i in range(60):
        b = bytearray(base)
        for _ in range(rng.randint(1, 3)):
            b[rng.randrange(8, len(b))] ^= 1 << rng.randrange(8)
        cases.append(('flip-%02d.png' % i, bytes(b)))
    # Bytes of the deflate stream flipped, cut or random, with mended CRCs: inflate meets them.
    for i in range(150):
        z = bytearray(zlib.compress(raw if i % 2 else praw, rng.choice((0, 1, 6, 9))))
        how = i % 3
        if how == 0:
            for _ in range(rng.randint(1, 4)):
                z[rng.randrange(2, len(z))] ^= 1 << rng.randrange(8)
        elif how == 1:
            z = z[:rng.randrange(2, len(z))]
        else:
            z = z[:2] + bytes(rng.randrange(256) for _ in range(rng.randint(1, 200)))
        head = ihdr(6, 4, 8, 2) if i % 2 else pal[8:8 + 25] + reframe(pal, lambda k, b: (k, b) if k == b'PLTE'
                                                                          else None)[8:]
        cases.append(('deflate-%03d.png' % i, SIG + head + chunk(b'IDAT', bytes(z)) + chunk(b'IEND', b'')))
    # The filtered rows damaged (filter types, palette indices) and compressed again.
    for i in range(40):
        r = bytearray(raw if i % 2 else praw)
        for _ in range(rng.randint(1, 4)):
            r[rng.randrange(len(r))] = rng.randrange(256)
        head = ihdr(6, 4, 8, 2) if i % 2 else reframe(pal, lambda k, b: (k, b) if k in (b'IHDR', b'PLTE')
                                                      else None)[8:]
        cases.append(('rows-%02d.png' % i, SIG + head + chunk(b'IDAT', zlib.compress(bytes(r))) +
                      chunk(b'IEND', b'')))
    # IHDR fields at random (with the CRC mended) over a valid stream.
    for i in range(60):
        body = struct.pack('>IIBBBBB', rng.choice((1, 2, 6, 7, 100, 65536, 0x80000000)), rng.choice((1, 4, 5, 3)),
                           rng.choice((1, 2, 4, 8, 16, 3, 0)), rng.choice((0, 2, 3, 4, 6, 1, 7)),
                           0, 0, rng.choice((0, 0, 0, 1)))
        cases.append(('ihdr-%02d.png' % i, SIG + chunk(b'IHDR', body) + chunk(b'PLTE', bytes(range(48))) +
                      chunk(b'IDAT', zdata) + chunk(b'IEND', b'')))
    return cases


def bad_pnms():
    """(name, bytes) of malformed PPM and PGM files."""
    rng = random.Random(2103)
    good = [b'P6 3 2 255\n' + bytes(range(18)), b'P5 3 2 65535\n' + bytes(range(12)),
            b'P3 2 1 15\n1 2 3 4 5 6\n', b'P2 2 2 65535\n0 65535 300 7\n', b'P6\n# c\n2 1\n# d\n1000\n' + bytes(12)]
    cases = [('empty.ppm', b''), ('p.ppm', b'P'), ('p7.ppm', b'P7 1 1 255\n\0'), ('p6-only.ppm', b'P6'),
             ('p6-no-size.ppm', b'P6\n'), ('maxval-0.ppm', b'P6 1 1 0\n\0\0\0'),
             ('maxval-65536.pgm', b'P5 1 1 65536\n\0\0'), ('maxval-huge.ppm', b'P6 1 1 99999999999999\n\0\0\0'),
             ('width-0.ppm', b'P6 0 1 255\n'), ('too-wide.ppm', b'P6 16385 1 255\n'),
             ('huge-lying.ppm', b'P6 16384 16384 65535\n\0\0'), ('huge-lying-text.pgm', b'P2 16384 16384 255\n1 2'),
             ('negative.ppm', b'P3 1 1 255\n-1 0 0\n'), ('above-maxval.ppm', b'P3 1 1 15\n16 0 0\n'),
             ('above-maxval16.pgm', b'P5 1 1 1000\n\x03\xe9'), ('above-maxval8.ppm', b'P6 1 1 100\n\x65\0\0'),
             ('no-space.ppm', b'P6 1 1 255\x01\x02\x03'), ('comment-eof.ppm', b'P6 1 1 # the end'),
             ('letters.pgm', b'P2 2 1 255\n1 x\n'), ('text-cut.ppm', b'P3 2 1 255\n1 2 3 4 5'),
             ('binary16-odd.pgm', b'P5 2 1 65535\n\x01\x02\x03'), ('sign.ppm', b'P6 +1 1 255\n\0\0\0')]
    for gi, g in enumerate(good):
        for n in range(len(g)):
            cases.append(('cut-%d-%03d.pnm' % (gi, n), g[:n]))
        for i in range(20):
            b = bytearray(g)
            b[rng.randrange(len(b))] = rng.choice(b' #\n0123456789P-+x\xff\x00')
            cases.append(('flip-%d-%02d.pnm' % (gi, i), bytes(b)))
    return cases


def malformed():
    """Every malformed picture: (name, bytes)."""
    return bad_pngs() + bad_pnms()
