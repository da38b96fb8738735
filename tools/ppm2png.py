#!/usr/bin/env python3
"""ppm2png.py - convert a P6/P3 PPM to PNG with only the standard library.

    python3 tools/ppm2png.py in.ppm out.png [scale]

Used to make the README's pictures and to look at renders; make does not
need it.  scale (default 1) repeats each pixel scale times in x and y.
"""
import struct
import sys
import zlib


def read_ppm(path):
    data = open(path, 'rb').read()
    tokens, pos = [], 2
    magic = data[:2]
    while len(tokens) < 3:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b'#':
            pos = data.index(b'\n', pos)
            continue
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(int(data[start:pos]))
    w, h, maxval = tokens
    if magic == b'P6':
        px = data[pos + 1:pos + 1 + 3 * w * h]
    else:
        px = bytes(int(t) for t in data[pos:].split()[:3 * w * h])
    if maxval != 255:
        px = bytes(v * 255 // maxval for v in px)
    return w, h, px


def write_png(path, w, h, px, scale=1):
    rows = []
    for y in range(h):
        row = px[3 * w * y:3 * w * (y + 1)]
        if scale > 1:
            row = b''.join(row[3 * x:3 * x + 3] * scale for x in range(w))
        rows.extend([b'\0' + row] * scale)

    def chunk(kind, body):
        c = kind + body
        return struct.pack('>I', len(body)) + c + struct.pack('>I', zlib.crc32(c))

    png = b'\x89PNG\r\n\x1a\n'
    png += chunk(b'IHDR', struct.pack('>IIBBBBB', w * scale, h * scale, 8, 2, 0, 0, 0))
    png += chunk(b'IDAT', zlib.compress(b''.join(rows), 9))
    png += chunk(b'IEND', b'')
    open(path, 'wb').write(png)


if __name__ == '__main__':
    w, h, px = read_ppm(sys.argv[1])
    write_png(sys.argv[2], w, h, px, int(sys.argv[3]) if len(sys.argv) > 3 else 1)
