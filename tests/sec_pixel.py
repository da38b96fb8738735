"""tests/sec_pixel.py - ray -p X,Y (the trace's last line is the picture's pixel; the kinds
of rays and cuts; bad -p values) and the progress line of a long render.
"""
import os
import re
import shutil
import subprocess
import tempfile

import pnm
from harness import EMU, ROOT, RAY, WRAP, ARITH, OTHER_BUILD, PIXEL_EVERY, result, skip, ray, scene_args, on_terminal


def read_ppm(data):
    """(width, height, pixel bytes) of a P6 picture with the header "P6 W H 255\\n"."""
    assert data[:2] == b'P6'
    return pnm.parse_ppm(data)


def pixel_bytes(picture, x, y):
    """The bytes of pixel (x, y) of a picture, y = 0 at the bottom, as "R G B"."""
    w, h, px = picture
    i = 3 * ((h - 1 - y) * w + x)
    return '%d %d %d' % tuple(px[i:i + 3])


def trace_pixels(picture):
    """The pixels a test traces: the corners, the centre, the brightest, an edge of an object."""
    w, h, px = picture
    pts = [(0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1), (w // 2, h // 2)]
    sums = [sum(px[i:i + 3]) for i in range(0, len(px), 3)]
    best = max(range(len(sums)), key=lambda i: sums[i])
    pts.append((best % w, h - 1 - best // w))
    row = h // 2
    for x in range(1, w):
        if pixel_bytes(picture, x, row) != pixel_bytes(picture, 0, row):
            pts += [(x - 1, row), (x, row)]
            break
    return sorted(set(pts))


def check_trace(what, args, picture, x, y, cwd=ROOT):
    """ray -p x,y with args: status 0, a trace, and the last line the picture's pixel; the trace."""
    rc, so, err = ray(['-s', '-p', '%d,%d' % (x, y)] + args, cwd=cwd)
    text = so.decode('utf-8', 'replace')
    lines = text.splitlines()
    want = 'pixel %d %d: %s' % (x, y, pixel_bytes(picture, x, y))
    ok = rc == 0 and err == '' and len(lines) > 2 and lines[-1] == want and 'camera ray: base' in text
    result(ok, 'trace of %s pixel %d,%d ends with its bytes' % (what, x, y),
           'status %d, stderr %r, last line %r, want %r' % (rc, err, lines[-1] if lines else '', want))
    return text


def render(args, cwd=ROOT):
    """Render with args (no output name) and return the picture, or None."""
    rc, so, err = ray(['-s'] + args, cwd=cwd)
    if rc != 0:
        result(False, 'render %s' % ' '.join(args), err)
        return None
    return read_ppm(so)


# Scenes made for the trace: each shows kinds of rays or a cut.
TRACE_CAM = 'camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 }\n'


TRACE_SCENES = {
    # A glass ball in front of a mirror ball and a wall, a lamp between them, a light below the view
    # and a spotlight aimed aside.
    'kinds': TRACE_CAM + (
        'material glass { diffuse 0 4 1 transparency 0.6 }\n'
        'material mirror { ambient 0.1 0.1 0.1 diffuse 1 1 1 specular 0.8 shininess 30 }\n'
        'material wall { ambient 0.2 0.2 0.2 diffuse 3 3 3 }\n'
        'plane back { material wall normal 0 0 1 point 0 0 -6 }\n'
        'sphere glass { material glass center 4 3 -1.5 radius 0.7 }\n'
        'sphere mirror { material mirror center 4 3 -3 radius 1 }\n'
        'light lamp { location 4 3 -0.5 emissivity 4 4 4 }\n'
        'light low { location 4 -20 -3 emissivity 1 1 1 }\n'
        'spotlight spot { location 4 3 2 emissivity 1 1 1 point 0 0 -6 theta 5 }\n'),
    # Two transparent mirror planes 1 apart: the path grows past MAX_DIST.
    'dist': TRACE_CAM + (
        'material m { ambient 1 1 1 specular 0.5 transparency 0.5 }\n'
        'plane a { material m normal 0 0 1 point 0 0 -2 }\n'
        'plane b { material m normal 0 0 1 point 0 0 -3 }\n'),
    # Two of them 0.005 apart: the ray bounces until MAX_DEPTH.
    'depth': TRACE_CAM + (
        'material m { ambient 1 1 1 specular 0.9 transparency 0.5 }\n'
        'plane a { material m normal 0 0 1 point 0 0 -0.01 }\n'
        'plane b { material m normal 0 0 -1 point 0 0 -0.005 }\n'),
    # A stack of sixteen: every hit spawns two rays, and the work budget runs out.
    'work': TRACE_CAM + 'material m { ambient 1 1 1 specular 0.5 transparency 0.5 }\n' + ''.join(
        'plane p%d { material m normal 0 0 1 point 0 0 %g }\n' % (i, -1 - 0.001 * i) for i in range(16)),
}


def test_pixel():
    """ray -p: the last line is the picture's pixel on every golden scene, with any options; bad values.
    PIXEL_EVERY=N takes every N-th golden scene and every N-th set of options."""
    every = PIXEL_EVERY
    # Every golden scene with its ray-args, at corners, the centre, the brightest pixel and an edge.
    names = sorted(n for n in os.listdir(os.path.join(ROOT, 'scenes')) if n.endswith('.txt'))
    for name in names[::every]:
        scene = os.path.join('scenes', name)
        args = scene_args(scene) + [scene]
        picture = render(args)
        if picture is None:
            continue
        samples = int(args[args.index('-a') + 1]) if '-a' in args else 1
        for x, y in trace_pixels(picture):
            text = check_trace(scene, args, picture, x, y)
            if samples > 1:
                n = len(re.findall(r'^sample \d+ of %d at \(' % samples, text, re.M))
                result(n == samples, 'trace of %s pixel %d,%d tells its %d samples' % (scene, x, y, samples),
                       'found %d' % n)
    # The same picture whatever the options: the trace ends with the bytes of the render with them.
    runs = [('scenes/showcase.txt', opts) for opts in (['-a', '2', '-l'], ['-a', '3', '-t', '1'], ['-q', 'round255'])]
    runs += [('scenes/trans2.txt', opts) for opts in (['-l'], ['-t', '2', '-q', 'trunc256'], ['-a', '2', '-q', 'round255'])]
    runs += [('scenes/dim-trunc.txt', opts) for opts in (['-q', 'trunc256', '-a', '5'], ['-q', 'floor255'])]
    for scene, opts in runs[::every]:
        picture = render(opts + [scene])
        if picture is None:
            continue
        for x, y in trace_pixels(picture)[:5]:
            check_trace('%s %s' % (scene, ' '.join(opts)), opts + [scene], picture, x, y)
    lab4 = os.path.join('scenes', 'lab4.txt')
    showcase = os.path.join('scenes', 'showcase.txt')
    # The trace is the same with one thread or two, and twice the same.
    runs = [ray(['-s', '-p', '200,150', '-a', '4'] + t + [showcase]) for t in ([], ['-t', '1'], ['-t', '2'])]
    result(all(r == runs[0] for r in runs) and runs[0][0] == 0, 'a trace is the same run after run and with -t 1 or 2')
    # -P: every number in full; the same pixel.
    rc, short, _ = ray(['-s', '-p', '257,100', showcase])
    rc2, full, _ = ray(['-s', '-P', '-p', '257,100', showcase])
    digits = re.findall(rb'-?\d\.\d{15,16}(?:e[-+]\d+)?', full)
    result(rc == 0 and rc2 == 0 and short.splitlines()[-1] == full.splitlines()[-1] and len(digits) > 20 and
           not re.findall(rb'\d\.\d{10,}', short), '-P prints the numbers with 17 digits, the short form 6',
           '%d long numbers' % len(digits))
    # The model goes to standard error, the trace alone to standard output; the scene may come on stdin.
    rc, so, err = ray(['-p', '10,20', lab4])
    result(rc == 0 and err.startswith('camera       cam\n') and so.startswith(b'pixel 10 20 (file row 219) of ') and
           b'pixel_dim' not in so, '-p: the model on standard error, the trace on standard output', err[:100])
    with open(os.path.join(ROOT, lab4), 'rb') as f:
        rc2, so2, _ = ray(['-s', '-p', '10,20'], stdin=f.read())
    result(rc2 == 0 and so2.splitlines()[-1] == so.splitlines()[-1] and b'of standard input' in so2,
           '-p traces a scene read from standard input')
    # A trace is no image: a terminal is fine for it.
    rc, err, got = on_terminal(['-s', '-p', '10,20', lab4])
    result(rc == 0 and err == '' and got.replace(b'\r\n', b'\n') == so, 'ray -p prints on a terminal',
           'status %d, stderr %r' % (rc, err))
    # The README's example is what ray prints.
    with open(os.path.join(ROOT, 'README.md')) as f:
        readme = f.read()
    cmd = '    $ ./ray -s -q round255 -p 0,149 scenes/light1.txt\n'
    example = readme[readme.find(cmd) + len(cmd):].split('\n\n')[0] + '\n' if cmd in readme else None
    rc, so, _ = ray(['-s', '-q', 'round255', '-p', '0,149', 'scenes/light1.txt'])
    got = ''.join('    ' + l + '\n' for l in so.decode().splitlines())
    if ARITH != 'x87':
        skip("the README's example of ray -p: it was made in the x87 arithmetic")
    else:
        result(example == got, "the README's example of ray -p is what ray prints", got)
    # The jitter width by sample count (docs/rules.md, "Anti-aliasing"): 12 samples lie in the central
    # 0.8 x 0.8 of the pixel, 16 over the whole of it.  Sample 1 of pixel 0,0 is the generator's first
    # two numbers, u = 1804289383 / (2^31 - 1) and v = 846930886 / (2^31 - 1), at 0.8 (u - 0.5).
    aa3 = os.path.join('scenes', 'aa3.txt')
    for samples, head, width in ((12, 'jittered over the central 0.8 x 0.8 of the pixel', 0.8),
                                 (16, 'jittered over the whole pixel', 1.0)):
        rc, so, err = ray(['-s', '-a', str(samples), '-p', '57,80', aa3])
        text = so.decode()
        at = [(float(a) - 57, float(b) - 80) for a, b in
              re.findall(r'^sample \d+ of %d at \(([-0-9.e]+), ([-0-9.e]+)\)$' % samples, text, re.M)]
        spread = max(max(abs(a), abs(b)) for a, b in at) if at else 0
        result(rc == 0 and len(at) == samples and ('%d samples %s,' % (samples, head)) in text.splitlines()[0] and
               width / 2 - 0.12 < spread <= width / 2, 'ray -p -a %d: the samples lie within %g of the pixel\'s '
               'centre, and the trace says so' % (samples, width / 2), text[:300] + ' spread %g' % spread)
    rc, so, err = ray(['-s', '-a', '12', '-p', '0,0', aa3])
    result(rc == 0 and '\nsample 1 of 12 at (0.27215, -0.0844937)\n' in so.decode(),
           'ray -p -a 12: the first sample at (0.8 (u - 0.5), 0.8 (v - 0.5))', so.decode()[:300])
    # A vase's reflection from the state of a height rejection (docs/rules.md): the trace says its normal is NaN.
    revsurf3 = os.path.join('scenes', 'revsurf3.txt')
    picture = render([revsurf3])
    trace = check_trace(revsurf3, [revsurf3], picture, 103, 68) if picture else ''
    pattern = (r"^  reflection ray: base .* dir \(-?nan, -?nan, -?nan\) .*\n"
               r"    it leaves revsurf 'right' from an unusable \(NaN\) normal, stored when the object's last test "
               r"rejected a ray on height: the direction is NaN\n    hits nothing: adds nothing$")
    result(re.search(pattern, trace, re.M) is not None, "the trace tells a reflection from a height rejection's NaN "
           "normal", trace[-800:])
    test_trace_kinds()
    test_trace_cost()
    test_trace_errors()


def test_trace_kinds():
    """The rays and the cuts of the trace scenes: their kinds, the lights, the cut that ends them."""
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in TRACE_SCENES.items():
            with open(os.path.join(tmp, name + '.txt'), 'w') as f:
                f.write(text)
        picture = render(['kinds.txt'], cwd=tmp)
        trace = check_trace('the kinds scene', ['kinds.txt'], picture, 10, 5, cwd=tmp) if picture else ''
        for what, pattern in (('a transmission ray', r'^  transmission ray: base '),
                              ('the glass ball hit', r"^  hits sphere 'glass' at "),
                              ('a reflection ray', r'^    reflection ray: base '),
                              ('the mirror ball hit through the glass', r"^    hits sphere 'mirror' at "),
                              ('a shadow ray through a transparent ball', r"meets sphere 'glass' at .*transparency 0.6"),
                              ('a light the surface faces away from', r"light 'low' at .*faces away, no light"),
                              ('a point lit', r'nothing before the light: lit'),
                              ('an opaque occluder', r"meets sphere 'mirror' at .*: opaque, shadowed"),
                              ('a point outside a spotlight\'s cone', r"light 'spot' at .*outside its cone or its slide"),
                              ('a diffuse term', r'diffuse \(.*\) \* light \(.*\) \* cos / '),
                              ('a glint', r'glint: \(h \. n\) \^ shininess '),
                              ('the division by the distance', r'colour \(.*\) / total distance '),
                              ('the transparency mix', r'transparency 0.6: t \* transmitted \* tint '),
                              ('the reflection added', r'colour \+ specular \(0.8, 0.8, 0.8\) \* reflected = ')):
            result(re.search(pattern, trace, re.M) is not None, 'the trace tells %s' % what, pattern)
        for name, cut in (('dist', r'cut: the distance so far [0-9.]+ is over MAX_DIST 20: adds nothing'),
                          ('depth', r'cut: depth 65 is over MAX_DEPTH 64: adds nothing'),
                          ('work', r"cut: the camera ray's work budget \(MAX_WORK\) is spent, -?\d+ left: adds nothing")):
            picture = render([name + '.txt'], cwd=tmp)
            trace = check_trace('the %s scene' % name, [name + '.txt'], picture, 10, 5, cwd=tmp) if picture else ''
            result(re.search(cut, trace) is not None, 'the trace tells the cut %s' % name, cut)


def test_trace_cost():
    """A pixel of a 16384 x 16384 picture with 1024 samples: one pixel's work, no picture in memory."""
    import time
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(tmp, 'huge.txt')
        with open(scene, 'w') as f:
            f.write('camera c { pixeldim 16384 16384 worlddim 8 6 viewpoint 4 3 5 }\n'
                    'material m { ambient 1 1 1 }\nsphere s { material m center 16 12 -10 radius 3 }\n')
        limit = None
        if not WRAP and not OTHER_BUILD:
            import resource

            def limit():
                resource.setrlimit(resource.RLIMIT_AS, (256 << 20, 256 << 20))
        start = time.time()
        try:
            p = subprocess.run(EMU + WRAP + [RAY, '-s', '-a', '1024', '-p', '16383,16383', scene], preexec_fn=limit,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=60)
            out, err, rc = p.stdout.decode(), p.stderr.decode(), p.returncode
        except subprocess.TimeoutExpired:
            out, err, rc = '', 'timed out', -1
        took = time.time() - start
        result(rc == 0 and re.search(r'\npixel 16383 16383: \d+ \d+ \d+\n$', out) is not None and
               len(re.findall(r'^sample \d+ of 1024 at ', out, re.M)) == 1024 and
               out.count("    hits sphere 's' at ") == 1024,
               'the last pixel of a 16384 x 16384 picture with -a 1024, in %.1f s%s' %
               (took, ' within 256 MiB' if limit else ''), err)


def test_trace_errors():
    """Bad -p values and companions: a clear message, exit 1, nothing on standard output, no image."""
    lab4 = 'scenes/lab4.txt'
    outside = ('ray: pixel %s is outside the picture of 320 x 240 pixels (x 0 to 319, y 0 to 239, '
               '0 at the bottom)\n')
    needs = "ray: -p needs a pixel X,Y: two whole numbers and a comma, found '%s'\n"
    with tempfile.TemporaryDirectory() as tmp:
        image = os.path.join(tmp, 'x.ppm')
        for value, want in (('320,0', outside % '320,0'), ('0,240', outside % '0,240'),
                            ('-1,5', outside % '-1,5'), ('5,-1', outside % '5,-1'),
                            ('99999,1', needs % '99999,1'), ('abc', needs % 'abc'), ('1', needs % '1'),
                            ('1,', needs % '1,'), (',1', needs % ',1'), ('1,2,3', needs % '1,2,3'),
                            ('1.5,2', needs % '1.5,2'), ('1, 2', needs % '1, 2'), (' 1,2', needs % ' 1,2'),
                            ('0x1,2', needs % '0x1,2'), ('', needs % '')):
            rc, so, err = ray(['-p', value, lab4])
            result(rc == 1 and err == want and so == b'', 'ray -p %r: refused' % value,
                   'status %d, stderr %r, want %r' % (rc, err, want))
        rc, so, err = ray(['-p'])
        result(rc == 1 and err == "ray: -p needs a pixel X,Y\nTry 'ray -h' for more.\n" and so == b'',
               'ray -p without a value', err)
        rc, so, err = ray(['-P', lab4, image])
        result(rc == 1 and err.startswith('ray: -P goes with -p') and so == b'' and not os.path.exists(image),
               '-P without -p is refused', err)
        rc, so, err = ray(['-p', '1,1', lab4, image])
        result(rc == 1 and err.startswith("ray: -p prints a pixel's trace on standard output and writes no image: "
                                          "drop '%s'" % image[:40]) and so == b'' and not os.path.exists(image),
               '-p with an image name is refused, no image written', err)
        # Standard output appended to the scene is refused as for a picture.
        scene = os.path.join(tmp, 'scene.txt')
        shutil.copy(os.path.join(ROOT, lab4), scene)
        with open(scene, 'rb') as f:
            before = f.read()
        with open(scene, 'ab') as out:
            p = subprocess.run(EMU + WRAP + [RAY, '-s', '-p', '1,1', scene], stdout=out, stderr=subprocess.PIPE)
        with open(scene, 'rb') as f:
            same = f.read() == before
        result(p.returncode == 1 and same and p.stderr.decode() == "ray: standard output is the scene '%s' itself\n"
               % scene, '-p onto the scene itself is refused', p.stderr.decode())


def progress_scene(tmp):
    """A scene of 300 spheres and a light."""
    path = os.path.join(tmp, 'slow.txt')
    with open(path, 'w') as f:
        f.write('camera c { pixeldim 400 300 worlddim 8 6 viewpoint 4 3 5 }\n'
                'material m { ambient 1 0.5 0.2 diffuse 1 1 1 }\n'
                'light l { location 4 8 2 emissivity 3 3 3 }\n')
        for i in range(20):
            for j in range(15):
                f.write('sphere s%d_%d { material m center %g %g -3 radius 0.25 }\n'
                        % (i, j, 0.2 + 0.4 * i, 0.2 + 0.4 * j))
    return path


def on_terminal_stderr(args, cwd):
    """Run ray with standard error on a pseudo-terminal; (status, the bytes the terminal got, stdout bytes)."""
    import pty
    import select
    master, slave = pty.openpty()
    got = b''
    with tempfile.TemporaryFile() as fout:
        p = subprocess.Popen(EMU + WRAP + [RAY] + args, cwd=cwd, stdin=subprocess.DEVNULL, stdout=fout, stderr=slave)
        os.close(slave)
        while True:
            ready = select.select([master], [], [], 0.1)[0]
            if ready:
                try:
                    chunk = os.read(master, 65536)
                except OSError:     # the other end is closed: ray has ended
                    break
                if not chunk:
                    break
                got += chunk
            elif p.poll() is not None:
                break
        p.wait()
        os.close(master)
        fout.seek(0)
        return p.returncode, got, fout.read()


def test_progress():
    """The progress line: on a terminal for a long render, updated in place and cleared; never elsewhere."""
    import time
    with tempfile.TemporaryDirectory() as tmp:
        scene = progress_scene(tmp)
        want_dump = ray([scene, '/dev/null'])[2]
        for what, opts in (('one thread', ['-t', '1']), ('two threads', ['-t', '2'])):
            # A render of some 1.6 s, whatever the machine and the build: more samples when it is fast.
            # The time of a sample is told apart from the time of starting and loading by two runs.
            took = []
            for samples in ('1', '3'):
                start = time.time()
                ray(['-s', '-a', samples] + opts + [scene, '/dev/null'])
                took.append(time.time() - start)
            per_sample = max((took[1] - took[0]) / 2, 0.005)
            samples = max(2, min(256, int(round(1.6 / per_sample))))
            out = os.path.join(tmp, 'tty.ppm')
            # The timing runs may have been disturbed (a loaded machine, a
            # sanitizer's start-up): a render that ended within the second
            # shows no progress, and is tried again with more samples.
            for _ in range(4):
                args = opts + ['-a', str(samples)]
                start = time.time()
                rc, got, _ = on_terminal_stderr(args + [scene, out], tmp)
                if b'\rray: ' in got or time.time() - start > 1.5 or samples >= 1024:
                    break
                samples = min(1024, samples * 2)
            text = got.replace(b'\r\n', b'\n')
            dump = text[:text.find(b'\r')] if b'\r' in text else text
            lines = re.findall(rb'\rray: +(\d+)% done, (\d+) of (\d+) rows, ([^\r,]*) so far, ([^\r]*?) *(?=\r)', text)
            done = [int(l[1]) for l in lines]
            tail = re.search(rb'\r( +)\r$', text)
            ok = (rc == 0 and dump.decode() == want_dump and len(lines) >= 1 and
                  len(lines) == text.count(b'\rray: ') and
                  all(l[2] == b'300' and int(l[0]) == 100 * int(l[1]) // 300 for l in lines) and
                  done == sorted(done) and done[-1] <= 300 and
                  all(l[4].endswith(b' left') or l[4] == b'the time left is not known yet' for l in lines) and
                  tail is not None and len(tail.group(1)) >= max(len(l) for l in text.split(b'\r')[1:-2]))
            result(ok, 'progress on a terminal, %s %s: after the model, updated in place, cleared (%d updates)'
                   % (what, ' '.join(args), len(lines)), 'status %d: %r' % (rc, text[-400:]))
        # Without a terminal, the same render: standard error holds the model and nothing else.
        plain = os.path.join(tmp, 'plain.ppm')
        rc, so, err = ray(args + [scene, plain])
        result(rc == 0 and err == want_dump, 'no progress when standard error is no terminal, %s' % ' '.join(args),
               repr(err[-200:]))
        with open(out, 'rb') as f, open(plain, 'rb') as g:
            result(f.read() == g.read(), 'progress on a terminal: the same picture as without')
        # A trace is no render: no progress on the terminal.
        rc, got, so = on_terminal_stderr(['-s', '-p', '10,10', '-a', '64', scene], tmp)
        result(rc == 0 and got == b'' and so.split(b'\n')[-2].startswith(b'pixel 10 10: '),
               'ray -p prints no progress', repr(got[:200]))
