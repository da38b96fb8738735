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

from harness import ROOT, result, skip, ray
from sec_png import png_decode, ppm_pixels


class PageImages(html.parser.HTMLParser):
    """A refcheck report: its rows (their cells' text, [img NAME] for a picture, and the
    verdict, in bold) and every picture it names (img src and a href)."""
    def __init__(self):
        super().__init__()
        self.rows, self.names, self.imgs, self.tags = [], [], [], set()
        self.in_row = self.bold = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.add(tag)
        if tag == 'tr':
            self.rows.append({'cells': [], 'verdict': ''})
            self.in_row = True
        elif tag == 'td' and self.in_row:
            self.rows[-1]['cells'].append('')
        elif tag == 'b' and self.in_row:
            self.bold = True
        elif tag == 'img':
            self.imgs.append(a)
            self.names.append(a.get('src'))
            if self.in_row and self.rows[-1]['cells']:
                self.rows[-1]['cells'][-1] += '[img %s]' % a.get('src')
        elif tag == 'a':
            self.names.append(a.get('href'))

    def handle_endtag(self, tag):
        if tag == 'tr':
            self.in_row = False
        elif tag == 'b':
            self.bold = False

    def handle_data(self, data):
        if self.in_row and self.rows[-1]['cells']:
            self.rows[-1]['cells'][-1] += data
            if self.bold:
                self.rows[-1]['verdict'] += data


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
        # walls.ppm with one pixel changed (file row 2, x 5): a difference not listed, FAILED.
        w, h, px = ppm_pixels(os.path.join(golden, 'walls.ppm'))
        px = bytearray(px)
        i = 3 * (2 * w + 5)
        px[i:i + 3] = bytes([px[i] ^ 0x80, px[i + 1], px[i + 2]])
        with open(os.path.join(refs, 'walls.ppm'), 'wb') as f:
            f.write(b'P6 %d %d 255\n' % (w, h) + bytes(px))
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
            kppm = os.path.join(tmp, 'known.ppm')
            rc, _, err = ray(['-s', '-a', str(samples), os.path.join(kdir, kscene), kppm])
            result(rc == 0, 'refcheck: render the known difference\'s reference', err)
            lw, lh, lpx = ppm_pixels(kppm)
            col = int(kcols[2:].split('..')[0]) if kcols != 'any' else 7
            nchanged = min(3, kpixels)
            lpx = bytearray(lpx)
            for row in (0, 7, 100)[:nchanged]:
                k = 3 * (row * lw + col)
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
        summary = 'refcheck: %d scenes, 2 exact, %d known differences, 2 failed\n' % (4 + len(known[:1]), len(known[:1]))
        result(p.returncode == 1 and text.endswith(summary),
               'refcheck on a small REFS folder: its verdicts and exit status', text)
        index = os.path.join(out, 'index.html')
        if not os.path.exists(index):
            result(False, 'refcheck writes index.html', os.listdir(out) if os.path.isdir(out) else out)
            return
        page = PageImages()
        with open(index) as f:
            source = f.read()
        page.feed(source)
        rows = {r['cells'][0]: r['cells'] for r in page.rows if r['cells']}
        verdicts = {r['cells'][0]: r['verdict'] for r in page.rows if r['cells']}
        want = {'broken.ppm': 'FAILED to render', 'lab4.ppm': 'exact', 'sub/texplane1.ppm': 'exact',
                'walls.ppm': 'FAILED'}
        if known:
            want[krel] = 'known difference'
        result(verdicts == want and all(len(r) == 5 for r in rows.values()),
               'refcheck report: one row per scene with its verdict', '%r\nwant %r' % (verdicts, want))
        result('1 of %d pixels' % (w * h) in ''.join(rows.get('walls.ppm', [])) and
               (not known or '%d of %d pixels' % (nchanged, lw * lh) in ''.join(rows.get(krel, []))),
               'refcheck report: the numbers of the differences', repr(rows.get('walls.ppm')))
        shown = {k: sum('[img' in c for c in r[1:4]) for k, r in rows.items()}
        result(shown == {k: 1 if k == 'broken.ppm' else 3 for k in want},
               'refcheck report: three pictures a row, the reference only when ray fails', '%r' % shown)
        result('script' not in page.tags and not re.search(r'(src|href)="(https?:|/)', source),
               'refcheck report opens from disk: no script, no server, relative names only')
        bad, sizes = [], {}
        for name in sorted(set(page.names)):
            path = os.path.join(out, name)
            try:
                with open(path, 'rb') as f:
                    sizes[name] = png_decode(f.read())[:2]
            except (OSError, ValueError) as e:
                bad.append('%s: %s' % (name, e))
        result(len(page.names) == 2 * (3 * len(want) - 2) and not bad, 'refcheck report: every picture it names exists and decodes',
               '%d names\n%s' % (len(page.names), '\n'.join(bad)))
        wrong = []
        for i in page.imgs:
            pw, ph = sizes.get(i.get('src'), (0, 0))
            tw, th = i.get('width', ''), i.get('height', '')
            if not (tw.isdigit() and th.isdigit() and 0 < int(tw) <= pw and 0 < int(th) <= ph and
                    abs(int(tw) * ph - int(th) * pw) <= pw):
                wrong.append('%s %sx%s of %dx%d' % (i.get('src'), tw, th, pw, ph))
        result(not wrong, 'refcheck report: every thumbnail has the width and height of its picture, scaled',
               '\n'.join(wrong))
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
        diff = decoded('diff', 'walls') or b''
        red = [k for k in range(len(diff) // 3) if diff[3 * k] == 255 and diff[3 * k + 1] < 128]
        result(red == [2 * w + 5], 'refcheck report: the differences picture marks the changed pixel',
               'red pixels %r' % red[:10])
        if known:
            result(decoded('ref', re.sub(r'[^A-Za-z0-9.-]+', '_', krel[:-4])) == bytes(lpx),
                   'refcheck report: a P3 reference is shown as it is')
