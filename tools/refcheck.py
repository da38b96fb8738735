#!/usr/bin/env python3
"""tools/refcheck.py - render the instructor's scenes and compare with their images.

    python3 tools/refcheck.py [-o DIR] REFS        (make refcheck REFS=DIR)

Renders every NAME.txt under REFS that has a NAME.ppm, from the scene's own
folder, with the mask of its knife edges (ray -k: the pixels whose bytes a
rounding could change), and compares the pictures with ppmdiff -S -k: the
differing pixels sorted on and off the knife edges, the status strict.  The
anti-aliasing demo is rendered with the course's sample counts: aademo.ppm
with 16 samples and aademo12.ppm (which has no scene of its own) with 12.
Folders named "images" are passed to ray with -I, so that textures are
found.

Prints one line per scene and a total; exits 1 unless every scene is exact
or is listed, within its measured difference, in tests/known-differences.txt.
A scene that differs on knife edges only is not exact: it fails as any
other, and its verdict says "exact but N knife-edge px".

Also writes a report to look at, DIR/index.html (DIR is refcheck/ in the
top folder unless -o names another): one row per scene with the reference,
our picture and ppmdiff's picture of the differences (the knife edges
marked in it) as PNG thumbnails that link to the full-size files in
DIR/img, the verdict, the size of the mask and the differing pixels on and
off it, and ppmdiff's numbers.  A plain HTML page: it opens from disk, with
no server and no script; its pictures (the reference, ours, the
differences, the mask) are converted to PNG here.  RAY_BUILD names another
build folder of the programs (build/san), as for tests/run.py.
"""
import os
import re
import shlex
import subprocess
import sys
import tempfile

import report
from pnm import read_pgm, read_ppm, write_png

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.path.join(ROOT, os.environ.get('RAY_BUILD', ''))
RAY = os.path.join(BUILD, 'ray')
PPMDIFF = os.path.join(BUILD, 'ppmdiff')

# Reference images made with anti-aliasing: image name -> (scene, samples).
AA = {'aademo.ppm': ('aademo.txt', 16), 'aademo12.ppm': ('aademo.txt', 12)}
# The label of ppmdiff's picture of the differences on the page.
DIFF_LABEL = 'differences (red), knife edges (blue)'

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


ORDER = {'failed': 0, 'known': 1, 'exact': 2}       # failures first


def knife(text):
    """(pixels the mask marks, pixels of the picture, differing pixels on the
    knife edges, off them) from ppmdiff -k's report; None without its mask line."""
    m = re.search(r'^mask: (\d+) of (\d+) pixels', text, re.M)
    if not m:
        return None
    sides = []
    for side in ('on', 'off'):
        s = re.search(r'^%s the knife edges: (?:all (\d+)|(\d+) of \d+)' % side, text, re.M)
        sides.append(int(s.group(1) or s.group(2)) if s else 0)
    return (int(m.group(1)), int(m.group(2))) + tuple(sides)


def knife_text(k):
    """A scene's knife edges in words: the mask's size, and the differing pixels on and off it."""
    marked, n, on, off = k
    text = 'the mask marks %d px, %.3f%% of the picture' % (marked, 100.0 * marked / n)
    if on + off == 0:
        return text
    return text + '; of the differing pixels %d on it, %d off it' % (on, off)


def write_report(outdir, refs, rows, summary):
    """Write outdir/index.html: the summary, a table of the scenes, failures
    first, each linking to its section; a section per scene with its
    pictures side by side, and for those that differ the crops and the
    command that traces the first differing pixel."""
    rows = sorted(rows, key=lambda r: (ORDER[r['class']], r['key']))
    table = ['<table>', '<tr><th>scene</th><th>verdict</th><th>knife edges</th><th>numbers</th></tr>']
    body = []
    for r in rows:
        sid = 's-' + r['key']
        first = r['numbers'].splitlines()[0] if r['numbers'] else ''
        kn = r.get('knife')
        edges = '' if kn is None else '%d px (%.3f%%)' % (kn[0], 100.0 * kn[0] / kn[1]) + (
            ', differing %d on, %d off' % kn[2:] if kn[2] + kn[3] else '')
        table.append('<tr class="%s"><td><a href="#%s">%s</a></td><td><a href="#%s">%s</a></td>'
                     '<td><a href="#%s">%s</a></td><td><a href="#%s">%s</a></td></tr>'
                     % (r['class'], sid, report.e(r['rel']), sid, report.e(r['verdict']), sid,
                        report.e(edges), sid, report.e(first)))
        body.append('<section id="%s">' % sid)
        body.append('<h2>%s: <span class="%s">%s</span></h2>' % (report.e(r['rel']), r['class'],
                                                                 report.e(r['verdict'])))
        if kn is not None:
            body.append('<p class="knife">Knife edges: %s (<a href="%s">the mask</a>).</p>'
                        % (report.e(knife_text(kn)), report.e(r['mask'])))
        if r['numbers']:
            body.append('<pre>%s</pre>' % report.e(r['numbers']))
        pics = [(r[k], label) for k, label in (('ref', 'reference'), ('ours', 'ours'),
                                               ('diff', DIFF_LABEL)) if r.get(k)]
        flip = (r['ours'], 'ours') if r.get('ours') and r.get('ref') and r['class'] != 'exact' else None
        if pics:
            body.append(report.figures(pics, flip))
        if r.get('crops'):
            body.append('<p>Around %s, magnified:</p>' % r['around'])
            body.append(report.figures(r['crops'], crop=True))
        body.append('</section>')
    table.append('</table>')
    intro = ('<p>REFS: %s. The differences: our picture dimmed where it equals the reference, red '
             'where it differs off the knife edges, blue where it differs on them (the larger the '
             'difference, the purer the colour), and the other knife edges dimmed blue. A knife-edge '
             'pixel is one whose bytes a rounding could change (ray -k marks them): a scene that '
             'differs there only is still not exact. Press <b>flip</b> under a reference to see ours '
             'in its place.</p>' % report.e(refs))
    cls = 'exact' if ' 0 failed' in summary else 'failed'
    text = report.page('ray against the reference images', summary, cls, intro + '\n'.join(table + body))
    tmp = os.path.join(outdir, '.index.html.tmp')
    with open(tmp, 'w') as f:
        f.write(text)
    os.replace(tmp, os.path.join(outdir, 'index.html'))


def hint(text, scene_path, samples, includes):
    """ppmdiff's 'trace it' line made a command one can paste: ./ray (or the
    path of the ray that ran) with the scene's path and flags."""
    m = re.search(r'trace it: \S*ray -p (\d+),(\d+)', text)
    if not m:
        return text
    here = os.getcwd()
    rel = lambda p: p if os.path.isabs(p) and not p.startswith(here + '/') else os.path.relpath(p, here)
    ray = rel(RAY)
    ray = ray if '/' in ray else './' + ray
    cmd = [ray, '-p', '%s,%s' % m.groups()] + (['-a', str(samples)] if samples > 1 else [])
    for i in range(0, len(includes), 2):
        cmd += ['-I', rel(includes[i + 1])]
    cmd.append(rel(scene_path))
    return re.sub(r'trace it: \S*ray -p .*', 'trace it: ' + ' '.join(shlex.quote(c) for c in cmd), text)


def check(image, scene, samples, rel, includes, known, imgdir, key, tmp):
    """Render and compare one scene; returns its row of the report ('class' is the verdict's kind)."""
    row = {'rel': rel, 'key': key, 'class': 'failed', 'numbers': ''}
    ref = None
    try:
        row['w'], row['h'], ref = read_ppm(image)
        write_png(os.path.join(imgdir, key + '-ref.png'), row['w'], row['h'], ref)
        row['ref'] = 'img/%s-ref.png' % key
    except (ValueError, OSError) as e:
        row['numbers'] = 'the reference cannot be shown: %s\n' % e
    out, mask, diff = (os.path.join(tmp, n) for n in ('ours.ppm', 'mask.pgm', 'diff.ppm'))
    for old in (out, mask, diff):
        if os.path.exists(old):
            os.unlink(old)
    cmd = [RAY, '-s', '-a', str(samples), '-k', mask] + includes + [scene]
    p = subprocess.run(cmd + [out], cwd=os.path.dirname(image), stderr=subprocess.PIPE)
    if p.returncode != 0:
        err = p.stderr.decode().strip()
        print('%-32s FAILED to render: %s' % (rel, err))
        row['verdict'] = 'FAILED to render'
        row['numbers'] += err
        return row
    ours = read_ppm(out)[2]
    write_png(os.path.join(imgdir, key + '-ours.png'), row['w'], row['h'], ours)
    row['ours'] = 'img/%s-ours.png' % key
    # -S: the status stays strict, 1 for any difference; -k sorts them.
    d = subprocess.run([PPMDIFF, '-S', '-k', 'mask.pgm', '-o', diff, 'ours.ppm', image], cwd=tmp,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    text = hint(d.stdout.decode().replace(image, rel), os.path.join(os.path.dirname(image), scene),
                samples, includes)
    row['knife'] = knife(text)
    if row['knife'] is not None:
        w, h, mpx = read_pgm(mask)       # the page's picture of it: knife edges white on black
        write_png(os.path.join(imgdir, key + '-mask.png'), w, h, bytes(255 if v else 0 for v in mpx for _ in range(3)))
        row['mask'] = 'img/%s-mask.png' % key
    if d.returncode in (0, 1) and os.path.exists(diff):
        w, h, dpx = read_ppm(diff)
        write_png(os.path.join(imgdir, key + '-diff.png'), w, h, dpx)
        row['diff'] = 'img/%s-diff.png' % key
    if d.returncode == 1 and 'diff' in row:
        made, row['around'] = report.crops({'reference': ref, 'ours': ours, 'differences': dpx}, w, h,
                               report.ppmdiff_box(text), os.path.join(imgdir, key))
        row['crops'] = [('img/' + os.path.basename(f), label) for f, label in made]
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
    edges = ''
    if row['knife'] and row['knife'][3] == 0:
        edges = 'exact but %d knife-edge px' % row['knife'][2]
    elif row['knife'] and row['knife'][2]:
        edges = '%d on knife edges, %d off' % row['knife'][2:]
    k = known.get(rel)
    if k and pixels <= k[0] and maxd <= k[1] and within(k[2], text):
        print('%-32s %d pixels differ, largest %d%s (known, %s: %s)' % (rel, pixels, maxd,
                                                                         ', ' + edges if edges else '', k[3], k[4]))
        row['verdict'], row['class'] = 'known difference', 'known'
        row['numbers'] += '\nlisted: at most %d pixels, largest %d, columns %s (%s: %s)' % k
    else:
        box = re.search(r'box: .*', text)
        trace = re.search(r'trace it: .*', text)
        print('%-32s %d pixels differ, largest %d, %s%s  FAILED' % (rel, pixels, maxd, box.group(0) if box else '',
                                                                   ', ' + edges if edges else ''))
        if trace:
            print('%-32s %s' % ('', trace.group(0)))
        row['verdict'] = 'FAILED'
    if edges.startswith('exact but'):
        row['verdict'] += ' (%s)' % edges
        row['edges_only'] = True
    return row


def main():
    args = sys.argv[1:]
    outdir = os.path.join(ROOT, 'refcheck')
    if args[:1] == ['-o'] and len(args) > 1:
        outdir, args = os.path.abspath(args[1]), args[2:]
    if len(args) != 1:
        print('usage: refcheck.py [-o DIR] REFS (a folder of NAME.txt and NAME.ppm)')
        return 2
    if not os.path.isdir(args[0]):
        print("refcheck: no references in %s: it is not a folder. Give the instructor's reference "
              "folder (its NAME.txt with NAME.ppm) as REFS: make refcheck REFS=DIR" % args[0])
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
    edges = sum(r['class'] == 'failed' and r.get('edges_only', False) for r in rows)
    if edges:
        summary += ' (%d of them on knife edges only)' % edges
    write_report(outdir, refs, rows, summary)
    print('refcheck: the report is %s' % os.path.join(outdir, 'index.html'))
    print(summary)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
