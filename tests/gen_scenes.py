#!/usr/bin/env python3
"""tests/gen_scenes.py - random scenes made to break a traversal.

    python3 tests/gen_scenes.py SEED        (prints one scene)

tests/run.py (section "modes") renders each of a few hundred of them with the
hierarchy (default, -t 1, -t 2) and with the course's linear scan (-l) and
requires the four pictures to be byte-identical.  Each scene mixes what the
acceleration has to get right: dense clusters of spheres, exact duplicates
(ties go to the earlier object), spheres that straddle the screen z = 0 or
enclose others, chains of mirrors and glass (secondary rays whose base is an
object's stored hit point), several lights and a spotlight, a projector, and
every object kind, planes among them (tested on the side), some far away
(bases outside the hierarchy's region go to the linear scan).  Four in ten
are opaque, so that shadow rays stop at the first occluder and the lights
have buffers (lightbuf.c); some lights sit among the objects or on the
diagonal of a cluster, where a light buffer's faces meet.
"""
import random
import sys

KINDS = ('sphere', 'plane', 'tiled_plane', 'tiled_plane_xdir', 'fplane', 'texplane',
         'triangle', 'revsurf')


def num(r, lo, hi, grid=None):
    """A number in lo..hi, sometimes on a coarse grid so that edges coincide."""
    if grid and r.random() < 0.4:
        return round(r.uniform(lo, hi) / grid) * grid
    return round(r.uniform(lo, hi), 4)


def vec(r, lo, hi, grid=None):
    return ' '.join('%g' % num(r, lo, hi, grid) for _ in range(3))


def unit_dir(r):
    """A direction, sometimes along an axis (zero components)."""
    if r.random() < 0.4:
        d = [0, 0, 0]
        d[r.randrange(3)] = r.choice((-1, 1))
        return '%g %g %g' % tuple(d)
    while True:
        d = [round(r.uniform(-1, 1), 3) for _ in range(3)]
        if sum(x * x for x in d) > 0.01:
            return '%g %g %g' % tuple(d)


def material(r, i, opaque):
    parts = ['ambient %s' % vec(r, 0, 1), 'diffuse %s' % vec(r, 0, 4)]
    kind = r.random()
    if kind < 0.35:
        parts.append('specular %g' % num(r, 0.2, 0.9))
    if r.random() < 0.3 and not opaque:
        parts.append('transparency %g' % num(r, 0.2, 0.8))
    if r.random() < 0.4:
        parts.append('shininess %g' % r.choice((5, 20, 50, 2.5, 3)))
        # No specular: a dull material, whose glints are 0 (or NaN at 2.5).
        if not any(p.startswith('specular') for p in parts) and r.random() < 0.6:
            parts.append('specular %s' % vec(r, 0.1, 0.8))
    return 'material m%d { %s }' % (i, '  '.join(parts))


def sphere(r, name, mat, cluster):
    cx, cy, cz, spread = cluster
    centre = '%g %g %g' % (num(r, cx - spread, cx + spread, 0.5),
                           num(r, cy - spread, cy + spread, 0.5),
                           num(r, cz - spread, cz + spread, 0.5))
    if r.random() < 0.1:
        centre = '%g %g %g' % (num(r, 0, 8), num(r, 0, 6), num(r, -0.5, 0.5))  # straddles z = 0
    radius = max(num(r, 0.05, 1.5, 0.25), 0.05)
    if r.random() < 0.05:
        radius = 4  # encloses others
    return 'sphere %s { material %s center %s radius %g }' % (name, mat, centre, radius)


def obj(r, kind, name, mats):
    m = r.choice(mats)
    if kind == 'sphere':
        return None
    if kind == 'plane':
        far = r.random() < 0.2
        point = '0 %g 0' % (num(r, -2000, -1000) if far else num(r, -1, 1, 0.5))
        normal = '0 1 0' if r.random() < 0.6 else unit_dir(r)
        if far:
            normal = '0 1 0'
        return 'plane %s { material %s normal %s point %s }' % (name, m, normal, point)
    if kind == 'tiled_plane':
        return ('tiled_plane %s { material %s normal 0 1 0 point 0 %g 0 dimension %g %g '
                'altmaterial %s }' % (name, m, num(r, -1, 0.5, 0.5), num(r, 0.5, 2, 0.5),
                                      num(r, 0.5, 2, 0.5), r.choice(mats)))
    if kind == 'tiled_plane_xdir':
        return ('tiled_plane %s { material %s normal 0 0 1 point 0 0 %g xdir 1 %g 0 '
                'dimensions %g %g altmaterial %s }' % (name, m, num(r, -12, -6, 1),
                                                       num(r, 0, 0.5), num(r, 0.5, 2),
                                                       num(r, 0.5, 2), r.choice(mats)))
    if kind in ('fplane', 'texplane'):
        n = unit_dir(r)
        if n.replace('-', '') in ('0 0 1', '0 1 0', '1 0 0') and r.random() < 0.5:
            xdir = '1 0 0' if n.replace('-', '') != '1 0 0' else '0 1 0'
        else:
            xdir = '0 0 1' if n.replace('-', '') == '1 0 0' else '1 0 0'
            if n.replace('-', '') not in ('0 0 1', '0 1 0', '1 0 0'):
                xdir = unit_dir(r)
                while xdir == n:
                    xdir = unit_dir(r)
        text = ('%s %s { material %s normal %s point %s xdir %s dimensions %g %g' %
                (kind, name, m, n, vec(r, -2, 8, 1), xdir, num(r, 0.5, 6, 0.5),
                 num(r, 0.5, 6, 0.5)))
        if kind == 'texplane':
            text += ' texname tex mode %d' % r.randrange(2)
        return text + ' }'
    if kind == 'triangle':
        return ('triangle %s { material %s vertex1 %s vertex2 %s vertex3 %s }' %
                (name, m, vec(r, -1, 8, 1), vec(r, -1, 8, 1), vec(r, -8, 0, 1)))
    return ('revsurf %s { material %s surfer %d base %g %g %g direction %s height %g }' %
            (name, m, r.randint(1, 3), num(r, 1, 7, 1), num(r, -1, 2, 1), num(r, -9, -3, 1),
             r.choice(('0 1 0', '0 1 0', '1 0 0', '0.3 1 -0.2')), num(r, 1, 5, 0.5)))


def scene(seed, texture='checker.ppm'):
    """The text of random scene number seed (its texture file named texture)."""
    r = random.Random(seed)
    w, h = r.choice(((24, 18), (32, 24), (40, 30)))
    lines = ['# gen_scenes.py %d' % seed,
             'camera cam { pixeldim %d %d worlddim 8 6 viewpoint %s %s %g }' %
             (w, h, num(r, 2, 6), num(r, 1, 5), num(r, 4, 10))]
    nmat = r.randint(2, 6)
    opaque = r.random() < 0.4  # shadow rays then stop at the first occluder
    lines += [material(r, i, opaque) for i in range(nmat)]
    mats = ['m%d' % i for i in range(nmat)]
    lines.append('texture tex { filename %s }' % texture)
    clusters = [(num(r, 0, 8), num(r, 0, 6), num(r, -10, -2), r.choice((0.3, 1, 3)))
                for _ in range(r.randint(1, 3))]
    nobj = r.choice((3, 8, 20, 40, 80))
    spheres = []
    for i in range(nobj):
        kind = 'sphere' if r.random() < 0.6 else r.choice(KINDS[1:])
        name = 'o%d' % i
        if kind == 'sphere':
            if spheres and r.random() < 0.15:
                text = spheres[-1].replace(spheres[-1].split()[1], name, 1)  # an exact twin
            else:
                text = sphere(r, name, r.choice(mats), r.choice(clusters))
            spheres.append(text)
        else:
            text = obj(r, kind, name, mats)
        lines.append(text)
    for i in range(r.randint(1, 4)):
        where = vec(r, -2, 10, 2)
        x, y, z, _ = r.choice(clusters)
        if r.random() < 0.2:
            where = '%g %g %g' % (x, y, z)  # among the objects, inside some
        elif r.random() < 0.2:
            k = r.choice((-1, 1)) * num(r, 1, 4)
            where = '%g %g %g' % (x + k, y, z + abs(k))  # on the diagonal of a cluster
        lines.append('light l%d { location %s emissivity %s }' %
                     (i, where, vec(r, 1, 8)))
    if r.random() < 0.5:
        lines.append('spotlight s { location %s emissivity 6 6 6 point %s theta %g }' %
                     (vec(r, 0, 8, 2), vec(r, 0, 8, 2), num(r, 10, 60)))
    if r.random() < 0.3:
        lines.append('projector p { emissivity 5 5 5 location 4 7 1 point 1 0 0 normal 0 1 0.3 '
                     'xdir 1 0 0 dimensions 6 3 texname tex mode %d }' % r.randrange(2))
    return '\n'.join(lines) + '\n'


if __name__ == '__main__':
    sys.stdout.write(scene(int(sys.argv[1]) if len(sys.argv) > 1 else 1))
