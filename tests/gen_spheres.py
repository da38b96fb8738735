#!/usr/bin/env python3
"""tests/gen_spheres.py - N random spheres of the anchors' kind, for the
scenes of a million objects (make bench, the modes test).

    python3 tests/gen_spheres.py N [SEED] [WxH] > scene.txt
    python3 tests/gen_spheres.py --mesh N [SEED] [WxH] > scene.txt

The scene of ../shared/anchors/spheres-N.txt in kind, not in its draws:
the same camera, lights and floor, N spheres with centres in the cube
[-4, 4]^3 of c-ray's world seen from c-ray's camera, radius 0.9 (10/N)^(1/3)
U(0.5, 1), so that the screen coverage stays alike for every N, and 192
materials of the anchors' colours and reflectivities.  --mesh makes a dense
mesh of about N triangles (a bumpy sheet in the same cube) instead.  The
scenes are made when they are needed, never kept in the repository: a
million spheres is some 90 MB of text.
"""
import math
import random
import sys

VIEW = (1.158431, 0.600936, 6.0)
# c-ray's camera at (0, 4, -18) looking at the origin: its up and forward axes.
_L = math.sqrt(4 * 4 + 18 * 18)
UP = (0.0, 18 / _L, 4 / _L)
FWD = (0.0, -4 / _L, 18 / _L)
D_NEAR = 98.101988


def course(p):
    """A point of c-ray's world in the course's frame (screen z = 0)."""
    q = (p[0], p[1] - 4, p[2] + 18)
    up = UP[1] * q[1] + UP[2] * q[2]
    fwd = FWD[1] * q[1] + FWD[2] * q[2]
    return (VIEW[0] + q[0], VIEW[1] + up, VIEW[2] - fwd)


def header(out, size, nmat, r):
    w, h = size
    out.append('camera cam\n{\n  pixeldim  %d %d\n  worlddim  2.309623 1.730407\n'
               '  viewpoint 1.158431 0.600936 6\n}\n\n' % (w, h))
    levels = (0.1, 0.4, 0.7, 1.0)
    for i in range(nmat):
        c = [r.choice(levels) * D_NEAR for _ in range(3)]
        out.append('material m%d\n{\n  diffuse   %.6f %.6f %.6f\n' % (i, c[0], c[1], c[2]))
        spec = r.choice((0, 0.3, 0.6))
        if spec:
            out.append('  specular  %g\n' % spec)
        out.append('  shininess 50\n}\n\n')
    out.append('material floor\n{\n  diffuse   19.620398 34.335696 49.050994\n'
               '  specular  0.4\n  shininess 80\n}\n\n')
    out.append('light l0\n{\n  location   -48.841569 56.135134 51.121535\n'
               '  emissivity 18.439089 18.439089 18.439089\n}\n\n')
    out.append('light l1\n{\n  location   41.158431 72.187987 -150.18993\n'
               '  emissivity 30.132018 30.132018 30.132018\n}\n\n')


def footer(out):
    out.append('plane p0\n{\n  material floor\n  normal 0 0.976187 0.21693\n'
               '  point  1.158431 -4.279999 -13.523741\n}\n')


def spheres(n, seed=1, size=(320, 240)):
    """The scene of n spheres as a list of strings."""
    r = random.Random(seed)
    out = []
    nmat = 192
    header(out, size, nmat, r)
    scale = 0.9 * (10.0 / n) ** (1.0 / 3)
    for i in range(n):
        c = course([r.uniform(-4, 4) for _ in range(3)])
        out.append('sphere s%d\n{\n  material m%d\n  center %.6f %.6f %.6f\n  radius %.4g\n}\n\n'
                   % (i, r.randrange(nmat), c[0], c[1], c[2], scale * r.uniform(0.5, 1)))
    footer(out)
    return out


def mesh(n, seed=1, size=(320, 240)):
    """A scene of about n triangles: a bumpy sheet of k x k quads, two triangles each."""
    r = random.Random(seed)
    out = []
    nmat = 16
    header(out, size, nmat, r)
    k = max(1, int(math.sqrt(n / 2)))
    bump = [[r.uniform(-0.3, 0.3) for _ in range(k + 1)] for _ in range(k + 1)]

    def vertex(i, j):
        x = -4 + 8.0 * i / k
        z = -4 + 8.0 * j / k
        y = math.sin(x * 1.3) * math.cos(z * 0.9) * 1.5 + bump[i][j]
        return course((x, y, z))
    t = 0
    for i in range(k):
        for j in range(k):
            a, b, c, d = vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1)
            for p, q, s in ((a, b, c), (a, c, d)):
                out.append('triangle t%d\n{\n  material m%d\n  vertex1 %.6f %.6f %.6f\n'
                           '  vertex2 %.6f %.6f %.6f\n  vertex3 %.6f %.6f %.6f\n}\n\n'
                           % ((t, r.randrange(nmat)) + p + q + s))
                t += 1
    footer(out)
    return out


def main(argv):
    kind = spheres
    if argv and argv[0] == '--mesh':
        kind = mesh
        argv = argv[1:]
    n = int(float(argv[0]))
    seed = int(argv[1]) if len(argv) > 1 else 1
    size = tuple(int(v) for v in argv[2].split('x')) if len(argv) > 2 else (320, 240)
    out = sys.stdout
    for piece in kind(n, seed, size):
        out.write(piece)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
