"""tools/report.py - the report pages of refcheck and grade: one look for both.

A page is self-contained HTML that opens from disk: no server, no network,
no framework; its pictures are PNG files beside it.  For each scene that
differs it shows, side by side and labelled, the reference, ours (or the
student's) and the differences, at their own size up to a third of the
page each; the first of them flips between the reference and ours in place
(a few lines of plain JavaScript); below them a magnified crop of the three
around the differences, nearest-neighbour, so that a single pixel is a
square of at least CROP_MIN_ZOOM screen pixels.

    crops(pics, w, h, box, prefix)             write the crops' PNGs
    figures(items)                             the HTML of labelled pictures
    page(title, summary, body)                 the whole page
    ppmdiff_box(text)                          the box ppmdiff reports
"""
import html
import re

from pnm import write_png

CROP_SIDE = 48          # the largest crop, in picture pixels
CROP_MIN_ZOOM = 8       # screen pixels per picture pixel, at the least
CROP_SCREEN = 384       # about how wide a crop is shown

STYLE = """
body { font-family: sans-serif; margin: 1em 2em; }
table { border-collapse: collapse; }
td, th { border: 1px solid #ccc; padding: 3px 8px; text-align: left; }
td a, th a { color: inherit; }
.exact { background: #dfd; } .known { background: #ffd; } .failed, .bad { background: #fdd; }
.summary { font-size: 120%; padding: 6px 10px; border-left: 6px solid #888; background: #f4f4f4; }
.summary.failed { border-color: #c33; } .summary.exact { border-color: #3a3; }
.warn { background: #fe9; padding: 8px; }
section { border-top: 1px solid #ccc; margin-top: 1.5em; }
.pics { display: flex; flex-wrap: wrap; gap: 12px; align-items: flex-start; }
figure { margin: 0; max-width: 32%; }
figure img { max-width: 100%; border: 1px solid #888; image-rendering: pixelated; }
figure.crop img { width: auto; max-width: none; }
figcaption { font-size: 90%; margin-top: 2px; }
pre { background: #eee; padding: 6px; overflow-x: auto; }
button.flip { margin-left: 6px; }
"""

# The flip: each press shows the figure's other picture and names it.
SCRIPT = """
document.querySelectorAll('button.flip').forEach(function (b) {
  b.addEventListener('click', function () {
    var f = b.closest('figure');
    f.querySelectorAll('img').forEach(function (i) { i.hidden = !i.hidden; });
    f.querySelector('.label').textContent = f.querySelector('img:not([hidden])').alt;
  });
});
"""


def e(text):
    """text for HTML."""
    return html.escape(str(text))


def ppmdiff_box(text):
    """(x0, x1, y0, y1) of ppmdiff's 'box:' line (y from the bottom), or None."""
    m = re.search(r'box: x (\d+)\.\.(\d+), y (\d+)\.\.(\d+)', text)
    return tuple(int(v) for v in m.groups()) if m else None


def _first_diff(ref, ours):
    """The index of the first pixel where ref and ours differ, or None."""
    if ref == ours:
        return None
    lo, hi = 0, len(ref)
    while hi - lo > 3:          # halve the range whose halves differ first
        mid = lo + (hi - lo) // 6 * 3
        if ref[lo:mid] != ours[lo:mid]:
            hi = mid
        else:
            lo = mid
    return lo // 3


def crop_square(w, h, box, ref, ours):
    """(left, top, side, whole) of the square crop, in file rows from the
    top: the box of the differences with a margin when it fits CROP_SIDE
    (whole), else the square around the first differing pixel."""
    if box is None:
        return None
    x0, x1, y0, y1 = box
    side = max(x1 - x0, y1 - y0) + 1 + 8
    whole = side <= CROP_SIDE
    if whole:
        cx, cy = (x0 + x1) // 2, h - 1 - (y0 + y1) // 2
    else:
        first = _first_diff(ref, ours)
        if first is None:
            return None
        side = CROP_SIDE
        cx, cy = first % w, first // w
    side = min(max(side, 16), w, h)
    left = min(max(cx - side // 2, 0), w - side)
    top = min(max(cy - side // 2, 0), h - side)
    return left, top, side, whole


def crops(pics, w, h, box, prefix):
    """Write the crops of the pictures pics ({label: RGB bytes}, all w x h)
    around box as prefix-LABEL.png; [(file name, label)], and what they
    show: 'the differences', or 'the first difference' when they spread
    wider than a crop."""
    ref, ours = list(pics.values())[:2]
    sq = crop_square(w, h, box, ref, ours)
    if sq is None:
        return [], ''
    left, top, side, whole = sq
    k = max(CROP_MIN_ZOOM, CROP_SCREEN // side)
    out = []
    for label, px in pics.items():
        rows = []
        for y in range(top, top + side):
            row = b''.join(px[3 * (w * y + x):3 * (w * y + x) + 3] * k for x in range(left, left + side))
            rows.extend([row] * k)
        name = '%s-crop-%s.png' % (prefix, re.sub(r'[^a-z]+', '', label.lower()))
        write_png(name, side * k, side * k, b''.join(rows))
        out.append((name, '%s, x %d..%d, y %d..%d, %d times' % (
            label, left, left + side - 1, h - top - side, h - 1 - top, k)))
    return out, 'the differences' if whole else 'the first difference'


def figures(items, flip=None, crop=False):
    """The HTML of labelled pictures side by side: items [(href, label)];
    flip (href, label) makes the first figure flip to that picture."""
    out = ['<div class="pics">']
    for i, (href, label) in enumerate(items):
        cls = ' class="crop"' if crop else ''
        if i == 0 and flip:
            out.append('<figure%s><a href="%s"><img src="%s" alt="%s"><img src="%s" alt="%s" hidden></a>'
                       '<figcaption><span class="label">%s</span><button class="flip" type="button">'
                       'flip</button></figcaption></figure>'
                       % (cls, e(href), e(href), e(label), e(flip[0]), e(flip[1]), e(label)))
        else:
            out.append('<figure%s><a href="%s"><img src="%s" alt="%s"></a><figcaption>'
                       '<span class="label">%s</span></figcaption></figure>'
                       % (cls, e(href), e(href), e(label), e(label)))
    out.append('</div>')
    return '\n'.join(out)


def page(title, summary, summary_class, body):
    """A whole page: the title, the summary at the top, the body (HTML)."""
    return ('<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>%s</title>\n'
            '<style>%s</style>\n</head>\n<body>\n<h1>%s</h1>\n<p class="summary %s">%s</p>\n%s\n'
            '<script>%s</script>\n</body>\n</html>\n'
            % (e(title), STYLE, e(title), e(summary_class), e(summary), body, SCRIPT))
