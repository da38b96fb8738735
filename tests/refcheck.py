#!/usr/bin/env python3
"""tests/refcheck.py - render the instructor's scenes and compare with their images.

    python3 tests/refcheck.py REFS        (make refcheck REFS=DIR)

Renders every NAME.txt under REFS that has a NAME.ppm, from the scene's own
folder, and compares the pictures with ppmdiff.  The anti-aliasing demo is
rendered with the course's sample counts: aademo.ppm with 16 samples and
aademo12.ppm (which has no scene of its own) with 12.  Folders named
"images" are passed to ray with -I, so that textures are found.

Prints one line per scene and a total; exits 1 unless every scene is exact
or is listed, within its measured difference, in tests/known-differences.txt.
"""
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RAY = os.path.join(ROOT, os.environ.get('RAY_BUILD', ''), 'ray')
PPMDIFF = os.path.join(ROOT, 'ppmdiff')

# Reference images made with anti-aliasing: image name -> (scene, samples).
AA = {'aademo.ppm': ('aademo.txt', 16), 'aademo12.ppm': ('aademo.txt', 12)}


def load_known():
    known = {}
    with open(os.path.join(ROOT, 'tests', 'known-differences.txt')) as f:
        for line in f:
            if not line.strip() or line.startswith('#'):
                continue
            path, pixels, maxd, cols, kind, reason = line.split(None, 5)
            known[path] = (int(pixels), int(maxd), cols, kind, reason.strip())
    return known


def jobs(refs):
    """(image, scene, samples) for every reference image that has a scene."""
    for dirpath, dirs, files in os.walk(refs):
        dirs.sort()
        for name in sorted(files):
            if not name.endswith('.ppm'):
                continue
            if name in AA and os.path.exists(os.path.join(dirpath, AA[name][0])):
                yield os.path.join(dirpath, name), AA[name][0], AA[name][1]
            elif os.path.exists(os.path.join(dirpath, name[:-4] + '.txt')):
                yield os.path.join(dirpath, name), name[:-4] + '.txt', 1


def within(cols, box):
    """Do the differences' columns (box 'x A..B') lie inside cols ('x=A..B' or 'any')?"""
    if cols == 'any':
        return True
    lo, hi = map(int, cols[2:].split('..'))
    m = re.search(r'box: x (\d+)\.\.(\d+)', box)
    return m is not None and lo <= int(m.group(1)) and int(m.group(2)) <= hi


def main():
    if len(sys.argv) != 2 or not os.path.isdir(sys.argv[1]):
        print('usage: refcheck.py REFS (a folder of NAME.txt and NAME.ppm)')
        return 2
    refs = os.path.abspath(sys.argv[1])
    known = load_known()
    includes = []
    for dirpath, dirs, _ in os.walk(refs):
        for d in dirs:
            if d == 'images':
                includes += ['-I', os.path.join(dirpath, d)]
    exact = listed = bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for image, scene, samples in jobs(refs):
            rel = os.path.relpath(image, refs)
            out = os.path.join(tmp, 'out.ppm')
            p = subprocess.run([RAY, '-s', '-a', str(samples)] + includes + [scene, out],
                               cwd=os.path.dirname(image), stderr=subprocess.PIPE)
            if p.returncode != 0:
                print('%-32s FAILED to render: %s' % (rel, p.stderr.decode().strip()))
                bad += 1
                continue
            d = subprocess.run([PPMDIFF, out, image], stdout=subprocess.PIPE)
            text = d.stdout.decode()
            if d.returncode == 0:
                print('%-32s exact' % rel)
                exact += 1
                continue
            m = re.search(r'differ: (\d+) of \d+ pixels.*difference (\d+)', text)
            if not m:
                print('%-32s FAILED: %s' % (rel, text.strip()))
                bad += 1
                continue
            pixels, maxd = int(m.group(1)), int(m.group(2))
            k = known.get(rel)
            if k and pixels <= k[0] and maxd <= k[1] and within(k[2], text):
                print('%-32s %d pixels differ, largest %d (known, %s: %s)' % (rel, pixels, maxd, k[3], k[4]))
                listed += 1
            else:
                box = re.search(r'box: .*', text)
                print('%-32s %d pixels differ, largest %d, %s  FAILED' % (rel, pixels, maxd, box.group(0) if box else ''))
                bad += 1
    print('refcheck: %d scenes, %d exact, %d known differences, %d failed' % (exact + listed + bad, exact, listed, bad))
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
