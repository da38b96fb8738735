"""tools/pnm.py - the pictures of the Python tools: reading PPM, writing PNG.

One reader and one writer for tools/refcheck.py, tools/grade,
tools/bench.py and the tests (tests/run.py and its sections):

    parse_ppm(data, size)    (w, h, RGB bytes on the 0..255 scale) of a P6
                             or P3 picture (of that size, when given);
                             ValueError when it is not one
    read_ppm(path, cap, size) the same of a file (at most cap bytes read)
    parse_pgm(data, size)    (w, h, grey bytes) of a P5 or P2 picture, the
                             same way (the masks of ray -k)
    read_pgm(path, size)     the same of a file
    png_chunk(kind, body)    one PNG chunk, its length and CRC around it
    png_bytes(w, h, px)      an 8-bit RGB PNG of the pixels (filter None)
    write_png(path, w, h, px)

The reader accepts what ppmdiff accepts (tools/ppmdiff.c, ppmread.c): any
valid header, comments and white space in it, a maxval from 1 to 255, text
values no greater than the maxval; and it scales a maxval other than 255
as ppmdiff does, rounding to nearest: (v * 255 + maxval / 2) / maxval.
"""
import re
import struct
import zlib

_VALUE = re.compile(rb'\S+')      # a P3 value, or what stands in its place


def _header(data, magics=(b'P6', b'P3')):
    """(w, h, maxval, where the pixels start) of a PPM (or with magics
    (b'P5', b'P2') a PGM), or ValueError."""
    if data[:2] not in magics:
        raise ValueError('not a %s image' % ('PPM' if magics[0] == b'P6' else 'PGM'))
    fields, pos = [], 2
    while len(fields) < 3:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b'#':
            pos = data.find(b'\n', pos)
            if pos < 0:
                raise ValueError('bad PPM header')
            continue
        start = pos
        while pos < len(data) and data[pos:pos + 1].isdigit():
            pos += 1
        if start == pos or pos - start > 9 or not data[pos:pos + 1].isspace():
            raise ValueError('bad PPM header')
        fields.append(int(data[start:pos]))
    w, h, maxval = fields
    if w < 1 or h < 1 or not 1 <= maxval <= 255:
        raise ValueError('bad PPM header')
    return w, h, maxval, pos


def scale(px, maxval):
    """The values px of a picture of maxval on the 0..255 scale, rounded
    to nearest as ppmdiff does."""
    if maxval == 255:
        return bytes(px)
    return bytes((v * 255 + maxval // 2) // maxval for v in px)


def parse_ppm(data, size=None):
    """(w, h, RGB bytes on the 0..255 scale) of the P6 or P3 picture data;
    with size=(w, h) a picture of another size is a ValueError.  Memory
    stays within the data's and the picture's: P3 values are parsed one at
    a time, only as many as the picture has."""
    return _parse(data, size, (b'P6', b'P3'), 3)


def parse_pgm(data, size=None):
    """(w, h, grey bytes on the 0..255 scale) of the P5 or P2 picture data,
    as parse_ppm."""
    return _parse(data, size, (b'P5', b'P2'), 1)


def _parse(data, size, magics, channels):
    """(w, h, samples on the 0..255 scale) of a picture of the binary and
    text magics, channels samples a pixel."""
    w, h, maxval, pos = _header(data, magics)
    if size is not None and (w, h) != tuple(size):
        raise ValueError('a picture of %d x %d, not %d x %d' % ((w, h) + tuple(size)))
    n = channels * w * h
    if data[:2] == magics[0]:
        px = data[pos + 1:pos + 1 + n]
    else:
        px = bytearray()
        for m in _VALUE.finditer(data, pos):
            t = m.group()
            if not t.isdigit() or len(t) > 3 or int(t) > maxval:
                raise ValueError('bad PPM value')
            px.append(int(t))
            if len(px) == n:
                break
    if len(px) != n:
        raise ValueError('the image data is cut short')
    return w, h, scale(px, maxval)


def read_ppm(path, cap=None, size=None):
    """(w, h, RGB bytes on the 0..255 scale) of the PPM file path; OSError
    or ValueError when it cannot be read or is not one (or, with size, not
    of that size).  cap bounds what is read (a submission's may be huge)."""
    with open(path, 'rb') as f:
        data = f.read() if cap is None else f.read(cap)
    return parse_ppm(data, size)


def read_pgm(path, size=None):
    """(w, h, grey bytes on the 0..255 scale) of the PGM file path, as read_ppm."""
    with open(path, 'rb') as f:
        return parse_pgm(f.read(), size)


def png_chunk(kind, body):
    """A PNG chunk: its length, kind, body and the CRC of kind and body."""
    return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', zlib.crc32(kind + body))


def png_bytes(w, h, px):
    """An 8-bit RGB PNG of the w x h pixels px, rows top first, each with
    filter None, compressed with Python's zlib."""
    rows = b''.join(b'\0' + px[3 * w * y:3 * w * (y + 1)] for y in range(h))
    return (b'\x89PNG\r\n\x1a\n' + png_chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
            png_chunk(b'IDAT', zlib.compress(rows, 6)) + png_chunk(b'IEND', b''))


def write_png(path, w, h, px):
    """Write the w x h pixels px to path as an 8-bit RGB PNG."""
    with open(path, 'wb') as f:
        f.write(png_bytes(w, h, px))
