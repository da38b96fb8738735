"""tests/sec_refcheck.py - tools/refcheck.py and its report on a small REFS folder made of
scenes/.
"""
import html.parser
import os
import re
import shutil
import subprocess
import sys
import tempfile

import pnm
from harness import ROOT, browser_check, result, skip, ray
from sec_png import png_decode, ppm_pixels


def own_mask(folder, scene, samples, tmp):
    """The knife edges of a scene as ray -k marks them, rendered here as refcheck renders
    it (from its folder, its sample count): (w, h, the set of the marked pixels' indices,
    the picture's RGB bytes)."""
    mask, pic = os.path.join(tmp, 'own-mask.pgm'), os.path.join(tmp, 'own.ppm')
    rc, _, err = ray(['-s', '-a', str(samples), '-k', mask, scene, pic], cwd=folder)
    if rc != 0:
        raise ValueError('ray -k %s: %s' % (scene, err))
    w, h, grey = pnm.read_pgm(mask)
    marked = {i for i, v in enumerate(grey) if v}
    px = pnm.read_ppm(pic, size=(w, h))[2]
    os.unlink(mask)
    os.unlink(pic)
    return w, h, marked, px


def edges_cell(marked, n, on=0, off=0):
    """The knife edges' cell of the report's table, made here: the mask's size, and the
    differing pixels on and off it."""
    return '%d px (%.3f%%)' % (marked, 100.0 * marked / n) + (', differing %d on, %d off' % (on, off)
                                                              if on + off else '')


class Page(html.parser.HTMLParser):
    """A report page (tools/report.py): the table's rows (their cells' text
    and links), the ids, every picture it names (img src, a href) with the
    label of its figure, and the scripts."""
    def __init__(self):
        super().__init__()
        self.rows, self.ids, self.imgs, self.hrefs, self.labels, self.scripts = [], set(), [], [], [], []
        self.in_cell = self.in_label = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if 'id' in a:
            self.ids.add(a['id'])
        if tag == 'tr':
            self.rows.append({'cells': [], 'links': []})
        elif tag in ('td', 'th') and self.rows:
            self.rows[-1]['cells'].append('')
            self.in_cell = True
        elif tag == 'a':
            self.hrefs.append(a.get('href', ''))
            if self.in_cell:
                self.rows[-1]['links'].append(a.get('href', ''))
        elif tag == 'img':
            self.imgs.append(a)
        elif tag == 'span' and a.get('class') == 'label':
            self.labels.append('')
            self.in_label = True
        elif tag == 'script':
            self.scripts.append(a)

    def handle_endtag(self, tag):
        if tag in ('td', 'th'):
            self.in_cell = False
        elif tag == 'span':
            self.in_label = False

    def handle_data(self, data):
        if self.in_cell:
            self.rows[-1]['cells'][-1] += data
        if self.in_label:
            self.labels[-1] += data


def check_page(what, index, rows_want, label_sets):
    """The checks both report pages share: every link of the table goes to
    a section of the page, every picture and file it names exists (the
    pictures decode), the pictures are labelled, and the page opens from
    disk (its own inline script only, relative names)."""
    page = Page()
    with open(index) as f:
        source = f.read()
    page.feed(source)
    out = os.path.dirname(index)
    body = [r for r in page.rows if r['cells'] and r['links']]
    result([r['cells'][0] for r in body] == rows_want, '%s: the table\'s rows, failures first' % what,
           '%r\nwant %r' % ([r['cells'][0] for r in body], rows_want))
    dangling = [l for r in body for l in r['links'] if not (l.startswith('#') and l[1:] in page.ids)]
    result(body and all(len(r['links']) == len(r['cells']) for r in body) and not dangling,
           '%s: every cell of the table links to its section' % what, '%r' % dangling)
    bad = []
    for name in sorted({i.get('src', '') for i in page.imgs} |
                       {h for h in page.hrefs if h and not h.startswith('#')}):
        try:
            with open(os.path.join(out, name), 'rb') as f:
                data = f.read()
            if name.endswith('.png'):
                png_decode(data)
        except (OSError, ValueError) as e:
            bad.append('%s: %s' % (name, e))
    result(not bad, '%s: every picture and file it names exists (and decodes)' % what, '\n'.join(bad))
    result(all(set(l) <= set(page.labels) for l in label_sets) and
           all(i.get('alt') for i in page.imgs), '%s: the pictures are labelled' % what,
           '%r' % sorted(set(page.labels)))
    result(all('src' not in s for s in page.scripts) and not re.search(r'(src|href)="(https?:|/)', source),
           '%s opens from disk: no script of its own file, no server, relative names only' % what)
    return page


def test_refcheck():
    """tools/refcheck.py on a small REFS folder made of our scenes: its report, refcheck/index.html."""
    golden = os.path.join(ROOT, 'tests', 'golden')
    scenes = os.path.join(ROOT, 'scenes')
    with tempfile.TemporaryDirectory() as tmp:
        refs, out = os.path.join(tmp, 'refs'), os.path.join(tmp, 'report')
        os.makedirs(os.path.join(refs, 'sub'))
        shutil.copytree(os.path.join(scenes, 'textures'), os.path.join(refs, 'sub', 'textures'))
        copies = {'lab4': '', 'texplane1': 'sub', 'walls': ''}
        for name, sub in copies.items():
            shutil.copy(os.path.join(scenes, name + '.txt'), os.path.join(refs, sub))
            shutil.copy(os.path.join(golden, name + '.ppm'), os.path.join(refs, sub))
        # walls.ppm with one pixel changed (file row 2, x 5): a difference not listed, FAILED
        # (on a knife edge or not, as ray -k marks it).
        w, h, px = ppm_pixels(os.path.join(golden, 'walls.ppm'))
        px = bytearray(px)
        i = 3 * (2 * w + 5)
        px[i:i + 3] = bytes([px[i] ^ 0x80, px[i + 1], px[i + 2]])
        with open(os.path.join(refs, 'walls.ppm'), 'wb') as f:
            f.write(b'P6 %d %d 255\n' % (w, h) + bytes(px))
        # floor, rendered here, with one pixel changed that ray -k marks as a knife edge
        # (its bottom row's pixels depend on the arithmetic: tests/arith-dependent.txt): a
        # difference on knife edges only, FAILED all the same, "exact but 1 knife-edge px".
        shutil.copy(os.path.join(scenes, 'floor.txt'), refs)
        try:
            masks = {'lab4.ppm': own_mask(refs, 'lab4.txt', 1, tmp),
                     'sub/texplane1.ppm': own_mask(os.path.join(refs, 'sub'), 'texplane1.txt', 1, tmp),
                     'walls.ppm': own_mask(refs, 'walls.txt', 1, tmp),
                     'floor.ppm': own_mask(refs, 'floor.txt', 1, tmp)}
        except (OSError, ValueError) as e:
            result(False, 'refcheck: ray -k writes the masks of the scenes', str(e))
            return
        fw, fh, fmarked, fpx = masks['floor.ppm']
        result(fmarked, 'refcheck: ray -k marks knife edges on floor (its bottom row depends on the arithmetic)')
        fpx = bytearray(fpx)
        fi = min(fmarked) if fmarked else 0
        fpx[3 * fi] ^= 0x40
        with open(os.path.join(refs, 'floor.ppm'), 'wb') as f:
            f.write(b'P6 %d %d 255\n' % (fw, fh) + bytes(fpx))
        # The first image of tests/known-differences.txt, made of glint1 (rendered here with the
        # image's sample count) with 3 pixels changed inside the listed columns and difference: a
        # known difference.  Written as P3 with a comment.
        import refcheck
        known = sorted(refcheck.load_known().items())
        if known:
            krel, (kpixels, kmax, kcols, _, _) = known[0]
            kdir, kbase = os.path.join(refs, os.path.dirname(krel)), os.path.basename(krel)
            kscene, samples = refcheck.AA.get(kbase, (kbase[:-4] + '.txt', 1))
            os.makedirs(kdir, exist_ok=True)
            shutil.copy(os.path.join(scenes, 'glint1.txt'), os.path.join(kdir, kscene))
            try:
                masks[krel] = lw, lh, _, lpx = own_mask(kdir, kscene, samples, tmp)
            except (OSError, ValueError) as e:
                result(False, 'refcheck: ray -k renders the known difference\'s reference', str(e))
                return
            col = int(kcols[2:].split('..')[0]) if kcols != 'any' else 7
            nchanged = min(3, kpixels)
            lpx = bytearray(lpx)
            kchanged = []
            for row in (0, 7, 100)[:nchanged]:
                k = 3 * (row * lw + col)
                kchanged.append(row * lw + col)
                lpx[k] = lpx[k] + min(kmax, 16) if lpx[k] < 128 else lpx[k] - min(kmax, 16)
            with open(os.path.join(refs, krel), 'wb') as f:
                f.write(b'P3\n# as text\n%d %d\n255\n' % (lw, lh) + b' '.join(b'%d' % v for v in lpx) + b'\n')
        else:
            skip('refcheck: tests/known-differences.txt lists nothing: no known difference is tried')
        # A scene that does not render.
        with open(os.path.join(refs, 'broken.txt'), 'w') as f:
            f.write('camera c { pixeldim 20 10 }\n')
        shutil.copy(os.path.join(golden, 'lab4.ppm'), os.path.join(refs, 'broken.ppm'))
        p = subprocess.run([sys.executable, os.path.join(ROOT, 'tools', 'refcheck.py'), '-o', out, refs],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        text = p.stdout.decode()
        # Each changed pixel on or off the knife edges of its scene, by the masks made here.
        changed = {'walls.ppm': [2 * w + 5], 'floor.ppm': [fi]}
        if known:
            changed[krel] = kchanged
        sides = {rel: (sum(i in masks[rel][2] for i in pix), sum(i not in masks[rel][2] for i in pix))
                 for rel, pix in changed.items()}
        edges_only = [rel for rel, (on, off) in sides.items() if off == 0]
        failed_edges = [rel for rel in edges_only if not (known and rel == krel)]
        summary = 'refcheck: %d scenes, 2 exact, %d known differences, 3 failed%s\n' % (
            5 + len(known[:1]), len(known[:1]), ' (%d of them on knife edges only)' % len(failed_edges)
            if failed_edges else '')
        result(p.returncode == 1 and text.endswith(summary),
               'refcheck on a small REFS folder: its verdicts and exit status (a difference on knife edges '
               'only fails)', '%s\nwant the end %r' % (text, summary))
        index = os.path.join(out, 'index.html')
        if not os.path.exists(index):
            result(False, 'refcheck writes index.html', os.listdir(out) if os.path.isdir(out) else out)
            return
        want = ['broken.ppm', 'floor.ppm', 'walls.ppm'] + ([krel] if known else []) + ['lab4.ppm', 'sub/texplane1.ppm']
        page = check_page('refcheck report', index, want,
                          [{'reference', 'ours', refcheck.DIFF_LABEL}])
        rows = {r['cells'][0]: r['cells'] for r in page.rows if r['cells'] and r['links']}
        verdicts = {k: r[1] for k, r in rows.items()}
        want = {'broken.ppm': 'FAILED to render', 'lab4.ppm': 'exact', 'sub/texplane1.ppm': 'exact',
                'walls.ppm': 'FAILED', 'floor.ppm': 'FAILED'}
        if known:
            want[krel] = 'known difference'
        for rel in edges_only:
            want[rel] += ' (exact but %d knife-edge px)' % sides[rel][0]
        result(verdicts == want, 'refcheck report: one row per scene with its verdict',
               '%r\nwant %r' % (verdicts, want))
        # The knife edges of each scene: the mask's size, the differing pixels on and off it.
        cells = {k: r[2] for k, r in rows.items()}
        want = {rel: edges_cell(len(m[2]), m[0] * m[1], *sides.get(rel, (0, 0))) for rel, m in masks.items()}
        want['broken.ppm'] = ''
        result(cells == want, 'refcheck report: the knife edges of each scene, as ray -k marks them',
               '%r\nwant %r' % (cells, want))
        result('1 of %d pixels' % (w * h) in ''.join(rows.get('walls.ppm', [])) and
               (not known or '%d of %d pixels' % (nchanged, lw * lh) in ''.join(rows.get(krel, []))),
               'refcheck report: the numbers of the differences', repr(rows.get('walls.ppm')))
        with open(index) as f:
            source = f.read()
        result('walls.txt' in source and re.search(r'trace it: \S*ray -p 5,%d \S*walls.txt' % (h - 3), source),
               'refcheck report: the trace hint is a command one can paste', source[:3000])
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
        # The differences: red off the knife edges, blue on them, the rest of the mask dimmed
        # blue; the mask itself white on black.
        for rel, scene in (('walls.ppm', 'walls'), ('floor.ppm', 'floor'), ('lab4.ppm', 'lab4')):
            diff, mpic = decoded('diff', scene) or b'', decoded('mask', scene) or b''
            marked, pix = masks[rel][2], changed.get(rel, [])
            kinds = {'red': [], 'blue': [], 'dim blue': []}
            for k in range(len(diff) // 3):
                r, g, b = diff[3 * k:3 * k + 3]
                if r == 255 and g == b < 128:
                    kinds['red'].append(k)
                elif b == 255 and r == g < 128:
                    kinds['blue'].append(k)
                elif r == g and b == r + 128:
                    kinds['dim blue'].append(k)
            want = {'red': [k for k in pix if k not in marked], 'blue': [k for k in pix if k in marked],
                    'dim blue': sorted(marked - set(pix))}
            white = {k for k in range(len(mpic) // 3) if mpic[3 * k:3 * k + 3] == b'\xff\xff\xff'}
            result(diff and kinds == want and len(mpic) == len(diff) and white == marked and
                   mpic.count(0) + 3 * len(white) == len(mpic),
                   'refcheck report: %s\'s differences picture marks the changed pixels and the knife edges, '
                   'and its mask is the one ray -k writes' % scene,
                   '%r\nwant %r' % ({k: v[:10] for k, v in kinds.items()}, {k: v[:10] for k, v in want.items()}))
        crop = decoded('crop-differences', 'walls') or b''
        k = int(len(crop) ** 0.5 // 3 ** 0.5) and re.search(r'differences, x \d+\.\.\d+, y \d+\.\.\d+, (\d+) times',
                                                          ''.join(page.labels))
        zoom = int(k.group(1)) if k else 0
        on_edge = 2 * w + 5 in masks['walls.ppm'][2]
        reds = sum(1 for j in range(len(crop) // 3) if (crop[3 * j + 2] if on_edge else crop[3 * j]) == 255 and
                   crop[3 * j + (0 if on_edge else 1)] < 128)
        result(zoom >= 8 and reds == zoom * zoom,
               'refcheck report: the magnified crop shows the one changed pixel as a %d x %d square' % (zoom, zoom),
               '%d %s pixels' % (reds, 'blue' if on_edge else 'red'))
        browser_check('refcheck report', index, tmp, png_decode)
        if known:
            result(decoded('ref', re.sub(r'[^A-Za-z0-9.-]+', '_', krel[:-4])) == bytes(lpx),
                   'refcheck report: a P3 reference is shown as it is')
