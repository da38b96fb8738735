#!/usr/bin/env python3
"""tools/refcheck.py - render the instructor's scenes and compare with their images.

    python3 tools/refcheck.py [-o DIR] REFS        (make refcheck REFS=DIR)

Renders every NAME.txt under REFS that has a NAME.ppm, from the scene's own
folder, and compares the pictures with ppmdiff.  The anti-aliasing demo is
rendered with the course's sample counts: aademo.ppm with 16 samples and
aademo12.ppm (which has no scene of its own) with 12.  Folders named
"images" are passed to ray with -I, so that textures are found.

Prints one line per scene and a total; exits 1 unless every scene is exact
or is listed, within its measured difference, in tests/known-differences.txt.

Also writes a report to look at, DIR/index.html (DIR is refcheck/ in the
top folder unless -o names another): one row per scene with the reference,
our picture and ppmdiff's picture of the differences as PNG thumbnails that
link to the full-size files in DIR/img, the verdict and the numbers.  A
plain HTML page: it opens from disk, with no server and no script.  ray
renders our picture as PNG and ppmdiff -o writes the differences as PNG;
the reference PPM is converted here.  RAY_BUILD names another build folder
of the programs (build/san), as for tests/run.py.
"""
import html
import os
import re
import subprocess
import sys
import tempfile

from pnm import read_ppm, write_png

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.path.join(ROOT, os.environ.get('RAY_BUILD', ''))
RAY = os.path.join(BUILD, 'ray')
PPMDIFF = os.path.join(BUILD, 'ppmdiff')
THUMB = 160         # the width of a thumbnail in the report, in pixels

# Reference images made with anti-aliasing: image name -> (scene, samples).
AA = {'aademo.ppm': ('aademo.txt', 16), 'aademo12.ppm': ('aademo.txt', 12)}

PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>ray: refcheck</title>
<style>
body { font-family: sans-serif; }
table { border-collapse: collapse; }
td, th { border: 1px solid #ccc; padding: 4px; vertical-align: top; text-align: left; }
img { image-rendering: pixelated; }
tr.exact td.verdict { background: #dfd; }
tr.known td.verdict { background: #ffd; }
tr.failed td.verdict { background: #fdd; }
</style>
</head>
<body>
<h1>ray against the reference images</h1>
<p>%(summary)s</p>
<p>REFS: %(refs)s.  Each picture links to its full-size PNG.  The
differences: our picture dimmed where it equals the reference, red where
it differs (the larger the difference, the purer the red).</p>
<table>
<tr><th>scene</th><th>reference</th><th>ours</th><th>differences</th><th>verdict</th></tr>
%(rows)s
</table>
</body>
</html>
"""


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


def thumb(href, w, h, alt):
    """A thumbnail of the PNG href (a w x h picture) that links to it."""
    tw = min(THUMB, w)
    th = max(1, round(h * tw / w))
    return ('<a href="%s"><img src="%s" width="%d" height="%d" alt="%s"></a>'
            % (html.escape(href), html.escape(href), tw, th, html.escape(alt)))


def write_report(outdir, refs, rows, summary):
    """Write outdir/index.html: one row per scene (see the comment at the top)."""
    cells = []
    for r in rows:
        pics = ''.join('<td>%s</td>' % (thumb(r[kind], r['w'], r['h'], '%s: %s' % (kind, r['rel']))
                                        if r.get(kind) else '&mdash;')
                       for kind in ('ref', 'ours', 'diff'))
        cells.append('<tr class="%s"><td>%s</td>%s<td class="verdict"><b>%s</b><br>%s</td></tr>'
                      % (r['class'], html.escape(r['rel']), pics, html.escape(r['verdict']),
                         '<br>'.join(html.escape(l) for l in r['numbers'].splitlines())))
    page = PAGE % {'summary': html.escape(summary), 'refs': html.escape(refs), 'rows': '\n'.join(cells)}
    tmp = os.path.join(outdir, '.index.html.tmp')
    with open(tmp, 'w') as f:
        f.write(page)
    os.replace(tmp, os.path.join(outdir, 'index.html'))


def check(image, scene, samples, rel, includes, known, imgdir, key, tmp):
    """Render and compare one scene; returns its row of the report ('class' is the verdict's kind)."""
    row = {'rel': rel, 'class': 'failed', 'numbers': ''}
    try:
        row['w'], row['h'], px = read_ppm(image)
        write_png(os.path.join(imgdir, key + '-ref.png'), row['w'], row['h'], px)
        row['ref'] = 'img/%s-ref.png' % key
    except (ValueError, OSError) as e:
        row['w'] = row['h'] = THUMB
        row['numbers'] = 'the reference cannot be shown: %s\n' % e
    out = os.path.join(tmp, 'ours.ppm')
    cmd = [RAY, '-s', '-a', str(samples)] + includes + [scene]
    p = subprocess.run(cmd + [out], cwd=os.path.dirname(image), stderr=subprocess.PIPE)
    if p.returncode != 0:
        err = p.stderr.decode().strip()
        print('%-32s FAILED to render: %s' % (rel, err))
        row['verdict'] = 'FAILED to render'
        row['numbers'] += err
        return row
    if subprocess.run(cmd + [os.path.join(imgdir, key + '-ours.png')], cwd=os.path.dirname(image)).returncode == 0:
        row['ours'] = 'img/%s-ours.png' % key
    diff = os.path.join(imgdir, key + '-diff.png')
    d = subprocess.run([PPMDIFF, '-o', diff, 'ours.ppm', image], cwd=tmp, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT)
    text = d.stdout.decode().replace(image, rel)
    if d.returncode in (0, 1) and os.path.exists(diff):
        row['diff'] = 'img/%s-diff.png' % key
    row['numbers'] += text.strip()
    if d.returncode == 0:
        print('%-32s exact' % rel)
        row['verdict'] = row['class'] = 'exact'
        return row
    m = re.search(r'differ: (\d+) of \d+ pixels.*difference (\d+)', text)
    if not m:
        print('%-32s FAILED: %s' % (rel, text.strip()))
        row['verdict'] = 'FAILED'
        return row
    pixels, maxd = int(m.group(1)), int(m.group(2))
    k = known.get(rel)
    if k and pixels <= k[0] and maxd <= k[1] and within(k[2], text):
        print('%-32s %d pixels differ, largest %d (known, %s: %s)' % (rel, pixels, maxd, k[3], k[4]))
        row['verdict'], row['class'] = 'known difference', 'known'
        row['numbers'] += '\nlisted: at most %d pixels, largest %d, columns %s (%s: %s)' % k
    else:
        box = re.search(r'box: .*', text)
        print('%-32s %d pixels differ, largest %d, %s  FAILED' % (rel, pixels, maxd, box.group(0) if box else ''))
        row['verdict'] = 'FAILED'
    return row


def main():
    args = sys.argv[1:]
    outdir = os.path.join(ROOT, 'refcheck')
    if args[:1] == ['-o'] and len(args) > 1:
        outdir, args = os.path.abspath(args[1]), args[2:]
    if len(args) != 1 or not os.path.isdir(args[0]):
        print('usage: refcheck.py [-o DIR] REFS (a folder of NAME.txt and NAME.ppm)')
        return 2
    refs = os.path.abspath(args[0])
    known = load_known()
    includes = []
    for dirpath, dirs, _ in os.walk(refs):
        for d in dirs:
            if d == 'images':
                includes += ['-I', os.path.join(dirpath, d)]
    # The report's pictures: those of an earlier run go.
    imgdir = os.path.join(outdir, 'img')
    os.makedirs(imgdir, exist_ok=True)
    for name in os.listdir(imgdir):
        if name.endswith('.png'):
            os.unlink(os.path.join(imgdir, name))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n, (image, scene, samples) in enumerate(jobs(refs)):
            rel = os.path.relpath(image, refs)
            key = '%02d-%s' % (n + 1, re.sub(r'[^A-Za-z0-9.-]+', '_', rel[:-4]))
            rows.append(check(image, scene, samples, rel, includes, known, imgdir, key, tmp))
    exact = sum(r['class'] == 'exact' for r in rows)
    listed = sum(r['class'] == 'known' for r in rows)
    bad = len(rows) - exact - listed
    summary = 'refcheck: %d scenes, %d exact, %d known differences, %d failed' % (len(rows), exact, listed, bad)
    write_report(outdir, refs, rows, summary)
    print('refcheck: the report is %s' % os.path.join(outdir, 'index.html'))
    print(summary)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
