#!/usr/bin/env python3
"""tests/run.py - the test runner of ray: make test runs it.

Sections (all by default; name some to run only those):
  unit     the C unit tests (tests/unit): vectors, camera, hits, quantisation
  golden   every scenes/NAME.txt rendered and compared with tests/golden/NAME.ppm
  errors   every malformed scene in tests/bad: exact message, exit 1, no image
  corpus   the generated malformed scenes of tests/gen_bad.py, checked likewise
  cli      the command line: usage, stdin/stdout, missing files, write errors,
           outputs that are inputs, standard output on a terminal
  ppmdiff  ppmdiff's reading, report and exit codes
  fuzz     the fuzz harness replays scenes/, the malformed cases and tests/fuzz/findings
  logs     the model dump against the instructor's logs (../shared/course-refs)
  tarball  make tar, unpack in an empty folder, build, render, compare
  modes    the hierarchy and threads against the linear scan (-l): byte-identical
  man      the man pages: groff -ww and mandoc -Tlint clean, every option in them
  install  make install and make uninstall into a temporary DESTDIR
  grade    the grader on made-up submissions: exact, broken, hostile, unsafe

Set RAY_WRAP to run every ray command under a wrapper, for example
RAY_WRAP="valgrind -q --error-exitcode=99 --leak-check=full", RAY_BUILD to
test the programs of another build folder (build-san), CORPUS_EVERY=N to
run only every N-th case of the generated corpus.
Ends with the line "N passed, M failed"; exits 1 when anything failed.
"""
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# RAY_BUILD names the folder of another build of the programs (build-san).
BUILD = os.path.join(ROOT, os.environ.get('RAY_BUILD', ''))
RAY = os.path.join(BUILD, 'ray')
PPMDIFF = os.path.join(BUILD, 'ppmdiff')
UNIT = os.path.join(BUILD, 'tests', 'unit')
REFS = os.path.join(ROOT, '..', 'shared', 'course-refs')
WRAP = shlex.split(os.environ.get('RAY_WRAP', ''))
# The arithmetic the programs compute in (the makefile exports it): x87, or
# double for a double build and under valgrind, which simulates x87 in double.
ARITH = os.environ.get('RAY_ARITH') or (
    'x87' if platform.machine() in ('x86_64', 'i386', 'i686') else 'double')

passed = failed = skipped = 0


def result(ok, what, detail=''):
    """Count one check; print it when it fails."""
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print('FAIL %s%s' % (what, ('\n     ' + detail.strip().replace('\n', '\n     ')) if detail else ''))


def skip(what):
    global skipped
    skipped += 1
    print('skipped: %s' % what)


def ray(args, cwd=ROOT, stdin=None, stdout=None):
    """Run ray with args; return (status, stdout bytes, stderr text)."""
    p = subprocess.run(WRAP + [RAY] + args, cwd=cwd, input=stdin,
                       stdout=stdout or subprocess.PIPE, stderr=subprocess.PIPE)
    return p.returncode, p.stdout, p.stderr.decode('utf-8', 'replace')


def ppmdiff(a, b):
    p = subprocess.run([PPMDIFF, a, b], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    return p.returncode, p.stdout.decode()


def scene_args(path):
    """The extra ray options a scene asks for in a '# ray-args:' line."""
    with open(path, errors='replace') as f:
        for line in f:
            m = re.match(r'#\s*ray-args:\s*(.*)', line)
            if m:
                return m.group(1).split()
    return []


def normalise_log(text):
    """A log without blank lines and trailing blanks, as the course compares them."""
    return [l.rstrip() for l in text.splitlines() if l.strip()]


def test_unit():
    p = subprocess.run(WRAP + [UNIT], cwd=ROOT, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT)
    out = p.stdout.decode()
    m = re.search(r'unit: (\d+) passed, (\d+) failed', out)
    if not m:
        result(False, 'unit tests ran', out)
        return
    global passed
    n_pass, n_fail = int(m.group(1)), int(m.group(2))
    passed += n_pass
    for line in out.splitlines():
        if line.startswith('FAIL'):
            result(False, line[5:])
    result(p.returncode == (1 if n_fail else 0), 'unit exit status')


def arith_dependent():
    """The golden scenes whose pictures depend on the arithmetic."""
    with open(os.path.join(ROOT, 'tests', 'arith-dependent.txt')) as f:
        return {line.split()[0] for line in f if line.strip() and not line.startswith('#')}


def test_golden():
    golden = os.path.join(ROOT, 'tests', 'golden')
    with tempfile.TemporaryDirectory() as tmp:
        for name in sorted(os.listdir(os.path.join(ROOT, 'scenes'))):
            if not name.endswith('.txt'):
                continue
            base = name[:-4]
            ref = os.path.join(golden, base + '.ppm')
            scene = os.path.join('scenes', name)
            if not os.path.exists(ref):
                result(False, 'golden image for %s' % scene, 'missing ' + ref)
                continue
            out = os.path.join(tmp, base + '.ppm')
            rc, _, err = ray(['-s'] + scene_args(scene) + [scene, out])
            if rc != 0:
                result(False, 'render %s' % scene, err)
                continue
            if ARITH == 'double' and base in arith_dependent():
                skip('golden %s: its pixels depend on the arithmetic '
                     '(tests/arith-dependent.txt), and this build computes in double' % scene)
                continue
            rc, diff = ppmdiff(out, ref)
            result(rc == 0, 'golden %s' % scene, diff)


def expected_message(path):
    with open(path, 'rb') as f:
        first = f.readline().decode('utf-8', 'replace')
    m = re.match(r'# expect: (.*)', first)
    return m.group(1).rstrip('\n') if m else None


def check_bad_scene(case_dir, name, want, args=(), keep_dir=False):
    """One malformed scene: exit 1, the message, nothing on stdout, no image."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'out.ppm')
        rc, so, err = ray(list(args) + [name, out], cwd=case_dir)
        ok = (rc == 1 and err == want + '\n' and so == b'' and not os.path.exists(out)
              and os.listdir(tmp) == [])
        result(ok, 'error case %s' % name,
               'status %d, stderr %r, want %r, stdout %d bytes, files %s'
               % (rc, err, want + '\n', len(so), os.listdir(tmp)) if not ok else '')
        if WRAP:
            return      # under valgrind, once is enough: the second run is the same code path
        # An existing image must be left exactly as it was.
        with open(out, 'wb') as f:
            f.write(b'P6 1 1 255\n\x01\x02\x03')
        rc, _, err = ray(list(args) + [name, out], cwd=case_dir)
        with open(out, 'rb') as f:
            same = f.read() == b'P6 1 1 255\n\x01\x02\x03'
        ok = rc == 1 and same and sorted(os.listdir(tmp)) == ['out.ppm']
        result(ok, 'error case %s keeps an existing image' % name,
               'status %d, unchanged %s, files %s' % (rc, same, os.listdir(tmp)))


def test_errors():
    case_dir = os.path.join(ROOT, 'tests', 'bad')
    for name in sorted(os.listdir(case_dir)):
        if not name.endswith('.txt'):
            continue
        want = expected_message(os.path.join(case_dir, name))
        if want is None:
            result(False, 'error case %s has an "# expect:" line' % name)
            continue
        check_bad_scene(case_dir, name, want)
    # The end of a file is on the line of its last token (gcc's rule), not
    # on the line after the last newline: a one-line file reports line 1.
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in (('eof-no-newline.txt', b'camera'), ('eof-newline.txt', b'camera\n'),
                           ('eof-blank-lines.txt', b'camera\n\n \n'), ('eof-comment.txt', b'camera\n# the end\n'),
                           ('eof-cr-lf.txt', b'camera\r\n\r\n')):
            with open(os.path.join(tmp, name), 'wb') as f:
                f.write(text)
            check_bad_scene(tmp, name, "ray: %s:1: expected a name after 'camera', found end of file" % name)


def test_cli():
    lab4 = os.path.join('scenes', 'lab4.txt')
    with tempfile.TemporaryDirectory() as tmp:
        rc, so, err = ray(['-h'])
        result(rc == 0 and so.startswith(b'usage: ray') and err == '', 'ray -h prints usage')
        # -V names the arithmetic the build was compiled for (valgrind
        # runs an x87 build in double, so there only the line is checked).
        rc, so, err = ray(['-V'])
        want = b'arithmetic: ' + (b'' if WRAP else b'x87' if ARITH == 'x87' else b'double')
        result(rc == 0 and so.startswith(b'ray ') and want in so and err == '',
               'ray -V names the arithmetic (%s)' % ARITH, so.decode(errors='replace'))
        rc, so, err = ray(['-x'])
        result(rc == 1 and "unknown option '-x'" in err and so == b'', 'unknown option')
        rc, so, err = ray(['-I'])
        result(rc == 1 and err.startswith('ray: -I needs a folder'), '-I without a folder', err)
        for bad in (['-q', 'round'], ['-a', '0'], ['-a', 'x'], ['-a', '2000'], ['-q'],
                    ['scenes/lab4.txt']):
            rc, so, err = ray(bad + [lab4, os.path.join(tmp, 'x.ppm')])
            result(rc == 1 and err.startswith('ray: ') and not os.path.exists(os.path.join(tmp, 'x.ppm')),
                   'bad option %s' % ' '.join(bad), err)
        # The 2009 form, stdin to stdout, gives the same picture and the log.
        f1 = os.path.join(tmp, 'f1.ppm')
        rc, _, log1 = ray([lab4, f1])
        with open(os.path.join(ROOT, lab4), 'rb') as f:
            rc2, so, log2 = ray([], stdin=f.read())
        f2 = os.path.join(tmp, 'f2.ppm')
        with open(f2, 'wb') as f:
            f.write(so)
        result(rc == 0 and rc2 == 0 and ppmdiff(f1, f2)[0] == 0 and log1 == log2 and
               log1.startswith('camera       cam\n'), 'stdin/stdout form equals the file form')
        with open(f1, 'rb') as f:
            head = f.read(16)
        result(head.startswith(b'P6 320 240 255\n'), 'PPM header is "P6 W H 255\\n"', repr(head))
        rc, _, err = ray(['-s', lab4, f1])
        result(rc == 0 and err == '', '-s prints nothing', err)
        rc, _, err = ray(['-s', 'no-such-scene.txt', f1])
        result(rc == 1 and err == "ray: cannot open 'no-such-scene.txt': No such file or directory\n",
               'missing scene file', err)
        out = os.path.join(tmp, 'nodir', 'x.ppm')
        rc, _, err = ray(['-s', lab4, out])
        result(rc == 1 and err.startswith("ray: cannot write '%s': No such file" % out),
               'missing output folder', err)
        if os.path.exists('/dev/full'):
            with open('/dev/full', 'wb') as full:
                rc, _, err = ray(['-s', lab4], stdout=full)
            result(rc == 1 and 'No space left on device' in err, 'stdout on /dev/full', err)
            rc, _, err = ray(['-s', lab4, '/dev/full'])
            result(rc == 1 and "cannot write the image to '/dev/full'" in err and
                   os.path.exists('/dev/full'), 'output file /dev/full', err)
        test_texture_maxval(tmp)
        test_output_is_input(tmp)
        test_terminal()
        test_full_disk(tmp)
        test_out_of_memory(tmp)
        rc, _, err = ray(['-s', lab4, '/dev/null'])
        result(rc == 0 and os.path.exists('/dev/null') and not os.path.isfile('/dev/null'),
               'a device is written, never renamed over', err)
        result(sorted(os.listdir(tmp)) == ['f1.ppm', 'f2.ppm'],
               'no temporary files left', str(os.listdir(tmp)))


def test_texture_maxval(tmp):
    """A texture of maxval 15 is rescaled to 0..255: it renders as its 255 twin."""
    texels = [(15, 0, 0), (0, 15, 0), (0, 0, 15), (15, 15, 15)]
    scene = ('camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 }\n'
             'material w { ambient 4 4 4 }\n'
             'texture t { filename %s }\n'
             'texplane p { material w normal 0 0 1 point 0 0 -2 xdir 1 0 0 '
             'dimensions 8 6 texname t }\n')
    outs = []
    for name, maxval in (('t15.ppm', 15), ('t255.ppm', 255)):
        with open(os.path.join(tmp, name), 'w') as f:
            f.write('P3 2 2 %d\n' % maxval + ' '.join('%d %d %d' % tuple(v * maxval // 15 for v in t)
                                                     for t in texels) + '\n')
        with open(os.path.join(tmp, name + '.txt'), 'w') as f:
            f.write(scene % name)
        outs.append(os.path.join(tmp, name + '.out.ppm'))
        rc, _, err = ray(['-s', name + '.txt', outs[-1]], cwd=tmp)
        result(rc == 0, 'texture of maxval %d renders' % maxval, err)
    rc, diff = ppmdiff(outs[0], outs[1])
    result(rc == 0, 'texture of maxval 15 is rescaled to 255', diff)
    for name in ('t15.ppm', 't255.ppm'):
        for f in (name, name + '.txt', name + '.out.ppm'):
            if os.path.exists(os.path.join(tmp, f)):
                os.unlink(os.path.join(tmp, f))


def snapshot(folder):
    """Every file under folder: whether it is a symbolic link, its inode and its bytes."""
    files = {}
    for dirpath, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(dirpath, name)
            with open(path, 'rb') as f:
                files[os.path.relpath(path, folder)] = (os.path.islink(path), os.lstat(path).st_ino, f.read())
    return files


def test_output_is_input(tmp):
    """An output that is the scene or a texture, however it is named: refused, every file left as it was."""
    d = os.path.join(tmp, 'inputs')
    os.makedirs(os.path.join(d, 'textures'))
    shutil.copy(os.path.join(ROOT, 'scenes', 'texplane1.txt'), os.path.join(d, 'scene.txt'))
    shutil.copy(os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm'), os.path.join(d, 'textures'))
    os.symlink('scene.txt', os.path.join(d, 'link.txt'))
    os.link(os.path.join(d, 'scene.txt'), os.path.join(d, 'hard.txt'))
    os.symlink(os.path.join('textures', 'checker.ppm'), os.path.join(d, 'tex-link.ppm'))
    texture = os.path.join(d, 'textures', 'checker.ppm')
    scene_msg = "ray: the output '%s' is the scene '%s' itself\n"
    tex_msg = "ray: the output '%s' is the texture 'checker' (%s)\n"
    cases = [('the scene by its name', d, ['scene.txt', 'scene.txt'],
              "ray: the output 'scene.txt' is the scene itself\n"),
             ('the scene by ./', d, ['scene.txt', './scene.txt'], scene_msg % ('./scene.txt', 'scene.txt')),
             ('the scene by a symbolic link', d, ['scene.txt', 'link.txt'], scene_msg % ('link.txt', 'scene.txt')),
             ('the scene by a hard link', d, ['scene.txt', 'hard.txt'], scene_msg % ('hard.txt', 'scene.txt')),
             ('the scene read by a symbolic link', d, ['link.txt', 'scene.txt'], scene_msg % ('scene.txt', 'link.txt')),
             ('the scene by its full path', tmp, ['inputs/scene.txt', os.path.join(d, 'scene.txt')],
              scene_msg % (os.path.join(d, 'scene.txt'), 'inputs/scene.txt')),
             ('a texture', d, ['scene.txt', 'textures/checker.ppm'],
              tex_msg % ('textures/checker.ppm', 'textures/checker.ppm')),
             ('a texture by a symbolic link', d, ['scene.txt', 'tex-link.ppm'],
              tex_msg % ('tex-link.ppm', 'textures/checker.ppm')),
             ('a texture by its full path', tmp, ['inputs/scene.txt', texture],
              tex_msg % (texture, 'inputs/textures/checker.ppm'))]
    before = snapshot(d)
    for what, cwd, args, want in cases:
        rc, so, err = ray(args, cwd=cwd)
        after = snapshot(d)
        result(rc == 1 and err == want and so == b'' and after == before, 'output is %s: refused' % what,
               'status %d, stderr %r, want %r, files changed: %s'
               % (rc, err, want, sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))))
    # Standard output appended to the scene, and the scene on standard input written over.
    scene = os.path.join(d, 'scene.txt')
    for what, args, stdin, stdout, want in (
            ('standard output appended to the scene', ['scene.txt'], None, scene,
             "ray: standard output is the scene 'scene.txt' itself\n"),
            ('the scene read from standard input', ['-', 'hard.txt'], scene, None,
             "ray: the output 'hard.txt' is the scene itself (read from standard input)\n")):
        with open(stdin or os.devnull, 'rb') as fin, open(stdout or os.devnull, 'ab') as fout:
            p = subprocess.run(WRAP + [RAY] + args, cwd=d, stdin=fin, stdout=fout, stderr=subprocess.PIPE)
        err = p.stderr.decode('utf-8', 'replace')
        after = snapshot(d)
        result(p.returncode == 1 and err == want and after == before, 'output is %s: refused' % what,
               'status %d, stderr %r, want %r' % (p.returncode, err, want))
    # An existing file that is no input is written as before.
    with open(os.path.join(d, 'old.ppm'), 'wb') as f:
        f.write(b'P6 1 1 255\n\x01\x02\x03')
    rc, _, err = ray(['-s', 'scene.txt', 'old.ppm'], cwd=d)
    with open(os.path.join(d, 'old.ppm'), 'rb') as f:
        result(rc == 0 and f.read(16).startswith(b'P6 200 150 255\n'), 'an existing image that is no input is replaced',
               err)
    shutil.rmtree(d)


def on_terminal(args, stdin=None, seconds=60):
    """Run ray with standard output on a pseudo-terminal; (status, stderr text, the bytes the terminal got)."""
    import pty
    import select
    import time
    master, slave = pty.openpty()
    got = b''
    try:
        with open(stdin or os.devnull, 'rb') as fin, tempfile.TemporaryFile() as ferr:
            p = subprocess.Popen(WRAP + [RAY] + args, cwd=ROOT, stdin=fin, stdout=slave, stderr=ferr)
            deadline = time.time() + seconds
            # Read the terminal while ray runs, so that a program that does write there cannot block on it.
            while True:
                done = p.poll() is not None
                while select.select([master], [], [], 0 if done else 0.05)[0]:
                    chunk = os.read(master, 65536)
                    if not chunk:
                        break
                    got += chunk
                if done:
                    break
                if time.time() > deadline:
                    p.kill()
            ferr.seek(0)
            return p.returncode, ferr.read().decode('utf-8', 'replace'), got
    finally:
        os.close(master)
        os.close(slave)


def test_terminal():
    """Standard output on a terminal: no image, a message saying what to do, before the scene is read."""
    want = ('ray: standard output is a terminal: name an image file (ray scene.txt image.ppm) '
            'or redirect it (ray scene.txt > image.ppm)\n')
    lab4 = os.path.join(ROOT, 'scenes', 'lab4.txt')
    bad = os.path.join(ROOT, 'tests', 'bad', 'unclosed-entity.txt')
    for what, args, stdin in (('a scene file', ['scenes/lab4.txt'], None),
                              ('a scene on standard input', [], lab4),
                              ('a malformed scene (refused before it is read)', [bad], None),
                              ('a missing scene (refused before it is read)', ['no-such.txt'], None)):
        rc, err, got = on_terminal(args, stdin)
        result(rc == 1 and err == want and got == b'', 'standard output on a terminal, %s' % what,
               'status %d, stderr %r, %d bytes on the terminal' % (rc, err, len(got)))
    rc, err, got = on_terminal(['-h'])
    result(rc == 0 and got.startswith(b'usage: ray'), 'ray -h still prints on a terminal', repr(got[:80]))


def mount_tmpfs(path, options):
    """Mount a small tmpfs at path (root only); False when that cannot be done."""
    os.makedirs(path, exist_ok=True)
    p = subprocess.run(['mount', '-t', 'tmpfs', '-o', options, 'tmpfs', path],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return p.returncode == 0


def test_full_disk(tmp):
    """A full filesystem and a read-only one: a clear message, nothing lost, nothing left."""
    lab4 = os.path.join('scenes', 'lab4.txt')
    full = os.path.join(tmp, 'full')
    if not mount_tmpfs(full, 'size=64k'):
        skip('full filesystem: cannot mount a tmpfs here (needs root)')
        os.rmdir(full)
    else:
        try:
            out = os.path.join(full, 'x.ppm')
            rc, so, err = ray(['-s', lab4, out])
            result(rc == 1 and err == "ray: cannot write the image to '%s': No space left on device\n" % out
                   and os.listdir(full) == [], 'full filesystem, new file', err)
            with open(out, 'wb') as f:
                f.write(b'P6 1 1 255\n\x01\x02\x03')
            rc, so, err = ray(['-s', lab4, out])
            with open(out, 'rb') as f:
                same = f.read() == b'P6 1 1 255\n\x01\x02\x03'
            result(rc == 1 and 'No space left on device' in err and same and os.listdir(full) == ['x.ppm'],
                   'full filesystem keeps the existing image', '%s %s %s' % (err, same, os.listdir(full)))
        finally:
            subprocess.run(['umount', full])
            os.rmdir(full)
    ro = os.path.join(tmp, 'ro')
    if not mount_tmpfs(ro, 'ro,size=64k'):
        skip('read-only folder: cannot mount a tmpfs here (needs root)')
        os.rmdir(ro)
        return
    try:
        out = os.path.join(ro, 'x.ppm')
        rc, so, err = ray(['-s', lab4, out])
        result(rc == 1 and err == "ray: cannot write '%s': Read-only file system\n" % out,
               'unwritable folder', err)
    finally:
        subprocess.run(['umount', ro])
        os.rmdir(ro)


def test_out_of_memory(tmp):
    """A picture too large for the memory there is: reported, not crashed on."""
    if WRAP or os.environ.get('RAY_BUILD'):
        skip('out of memory: not under valgrind or the sanitizers (they reserve the address space)')
        return
    import resource
    scene = os.path.join(tmp, 'big.txt')
    with open(scene, 'w') as f:
        f.write('camera c { pixeldim 16384 16384 worlddim 8 6 viewpoint 4 3 5 }\n')

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (256 << 20, 256 << 20))
    out = os.path.join(tmp, 'big.ppm')
    p = subprocess.run([RAY, '-s', scene, out], preexec_fn=limit, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    result(p.returncode == 1 and p.stderr == b'ray: out of memory for the image\n' and not os.path.exists(out),
           'out of memory for the image', p.stderr.decode())
    os.unlink(scene)


def test_ppmdiff():
    """ppmdiff: P6 and P3, any header, pixels not header bytes, the report, exit codes."""
    px = bytes([10, 20, 30] * 6)           # a 3 x 2 picture
    other = bytearray(px)
    other[3 * 4 + 1] = 25                   # file row 1 (the bottom), x 1: y = 0
    other[3 * 2 + 2] = 0                    # file row 0, x 2: y = 1
    with tempfile.TemporaryDirectory() as tmp:
        def write(name, data):
            path = os.path.join(tmp, name)
            with open(path, 'wb') as f:
                f.write(data)
            return path
        a = write('a.ppm', b'P6 3 2 255\n' + px)
        b = write('b.ppm', b'P6\n# a comment\n3 #another\n  2\n255\n' + px)
        c = write('c.ppm', b'P3\n3 2\n255\n' + ' '.join(str(v) for v in px).encode() + b'\n')
        d = write('d.ppm', b'P6 3 2 255\n' + bytes(other))
        e = write('e.ppm', b'P6 2 3 255\n' + px)
        h = write('h.ppm', b'P3 3 2 15\n' + b' '.join(b'%d' % (v * 15 // 255) for v in px) + b'\n')
        bad = write('bad.ppm', b'P6 3 2 255\n' + px[:5])
        for other_name, path in (('P6 with comments', b), ('P3', c)):
            rc, out = ppmdiff(a, path)
            result(rc == 0 and out.startswith('same: 3 x 2 pixels'), 'ppmdiff: equal to its %s form' % other_name, out)
        rc, out = ppmdiff(a, d)
        want = ('differ: 2 of 6 pixels (33.333%%), largest channel difference 30\n'
                'first: x 2, y 1 (file row 0): %s 10 20 30, %s 10 20 0\n'
                'box: x 1..2, y 0..1\n' % (a, d))
        result(rc == 1 and out == want, 'ppmdiff: the report of a difference', '%r\nwant %r' % (out, want))
        rc, out = ppmdiff(a, e)
        result(rc == 1 and out == 'sizes differ: %s is 3 x 2, %s is 2 x 3\n' % (a, e), 'ppmdiff: sizes differ', out)
        rc, out = ppmdiff(a, h)
        result(rc == 1 and 'largest channel difference' in out, 'ppmdiff: maxval 15 is compared on the 0..255 scale', out)
        for name, path in (('a missing file', os.path.join(tmp, 'none.ppm')), ('a short file', bad)):
            rc, out = ppmdiff(a, path)
            result(rc == 2 and out.startswith('ppmdiff: '), 'ppmdiff: %s exits 2' % name, out)
        where = os.path.join(tmp, 'where.ppm')
        p = subprocess.run([PPMDIFF, '-o', where, a, d], stdout=subprocess.PIPE)
        with open(where, 'rb') as f:
            pic = f.read()
        body = pic[len(b'P6 3 2 255\n'):]
        red = [body[3 * i] == 255 and body[3 * i + 1] < 128 for i in range(6)]
        result(p.returncode == 1 and pic.startswith(b'P6 3 2 255\n') and
               red == [False, False, True, False, True, False], 'ppmdiff -o marks the differing pixels', repr(pic))
        p = subprocess.run([PPMDIFF, '-o', os.path.join(tmp, 'nodir', 'w.ppm'), a, d],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.startswith(b"ppmdiff: cannot open '"),
               'ppmdiff -o into a missing folder exits 2', p.stderr.decode())
        # -o onto one of the inputs, however it is named: refused, exit 2, both files left as they were.
        os.symlink('d.ppm', os.path.join(tmp, 'd-link.ppm'))
        os.link(a, os.path.join(tmp, 'a-hard.ppm'))
        before = snapshot(tmp)
        for what, out, want in (('the first input', a, "the output '%s' is an input itself" % a),
                                ('the second input', d, "the output '%s' is an input itself" % d),
                                ('the first input by a hard link', os.path.join(tmp, 'a-hard.ppm'),
                                 "the output '%s' is the input '%s' itself" % (os.path.join(tmp, 'a-hard.ppm'), a)),
                                ('the second input by a symbolic link', os.path.join(tmp, 'd-link.ppm'),
                                 "the output '%s' is the input '%s' itself" % (os.path.join(tmp, 'd-link.ppm'), d)),
                                ('the second input by ./', './d.ppm', "the output './d.ppm' is the input '%s' itself"
                                 % d)):
            p = subprocess.run([PPMDIFF, '-o', out, a, d], cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            err = p.stderr.decode()
            result(p.returncode == 2 and err == 'ppmdiff: %s\n' % want and p.stdout == b'' and snapshot(tmp) == before,
                   'ppmdiff -o onto %s is refused' % what, 'status %d, stderr %r, want %r' % (p.returncode, err, want))
        p = subprocess.run([PPMDIFF, '-q', a, d], stdout=subprocess.PIPE)
        result(p.returncode == 1 and p.stdout == b'', 'ppmdiff -q prints nothing')
        p = subprocess.run([PPMDIFF, a], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.startswith(b'usage: ppmdiff'), 'ppmdiff usage')


def test_logs():
    mp3 = os.path.join(REFS, 'mp3')
    if not os.path.isdir(mp3):
        skip('logs: %s is absent' % mp3)
        return
    for dirpath, _, files in sorted(os.walk(mp3)):
        for name in sorted(files):
            if not name.endswith('.log'):
                continue
            scene = name[:-4] + '.txt'
            if not os.path.exists(os.path.join(dirpath, scene)):
                continue
            rc, _, log = ray([scene, '/dev/null'], cwd=dirpath)
            want = normalise_log(open(os.path.join(dirpath, name), errors='replace').read())
            if want and not want[0].startswith('camera'):
                # fplane0.log comes from a version of the instructor's program
                # that printed no camera: compare the rest.
                camera_lines = 4
            else:
                camera_lines = 0
            got = normalise_log(log)[camera_lines:]
            rel = os.path.relpath(os.path.join(dirpath, name), mp3)
            if rc != 0 and 'cannot open texture' in log:
                # files/proj names ../../images/mike.ppm, a folder the reference
                # set does not have: look for the texture in files/images (-I).
                rc, _, log = ray(['-I', os.path.join(mp3, 'files', 'images'), scene, '/dev/null'], cwd=dirpath)
                got = normalise_log(log)[camera_lines:]
            diff = ''
            if got != want:
                for i, (g, w) in enumerate(zip(got + [''] * len(want), want + [''] * len(got))):
                    if g != w:
                        diff = 'line %d: got %r, want %r' % (i + 1, g, w)
                        break
            result(rc == 0 and got == want, 'log of %s' % rel, diff)


def test_tarball():
    tar = os.path.join(ROOT, 'sphere.tar.gz')
    p = subprocess.run(['make', '-s', 'tar'], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if p.returncode != 0 or not os.path.exists(tar):
        result(False, 'make tar', p.stdout.decode())
        return
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(['tar', '-xzf', tar], cwd=tmp, check=True)
        p = subprocess.run(['make', '-s'], cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        result(p.returncode == 0 and p.stdout == b'', 'the tarball builds with no warnings', p.stdout.decode())
        if p.returncode != 0:
            return
        theirs = os.path.join(tmp, 'theirs.ppm')
        ours = os.path.join(tmp, 'ours.ppm')
        a = subprocess.run([os.path.join(tmp, 'ray'), '-s', 'scenes/lab4.txt', theirs], cwd=tmp)
        b = ray(['-s', 'scenes/lab4.txt', ours])
        rc, diff = ppmdiff(theirs, ours)
        result(a.returncode == 0 and b[0] == 0 and rc == 0, 'the tarball renders lab4 as the tree does', diff)


def usage_options(text):
    """The options a usage message names: -x and --word; [-lsV] names -l, -s and -V."""
    opts = set()
    for o in re.findall(r'(?<![\w-])(--?[A-Za-z][\w-]*)', text):
        if re.match(r'-[A-Za-z]{2,}$', o) and re.search(r'\[%s\]' % re.escape(o), text):
            opts.update('-' + c for c in o[1:])
        else:
            opts.add(o)
    return sorted(opts)


def test_man():
    """The man pages: lint clean (groff -ww, mandoc -Tlint), and every option of the usage in them."""
    pages = ['ray.1', 'ppmdiff.1']
    linters = [(name, cmd) for name, cmd in (('groff -man -ww -z', ['groff', '-man', '-ww', '-z']),
                                              ('mandoc -Tlint', ['mandoc', '-Tlint']))
               if shutil.which(cmd[0])]
    if not linters:
        skip('man pages: neither groff nor mandoc is installed (apt-get install groff-base)')
    for name, cmd in linters:
        for page in pages:
            p = subprocess.run(cmd + [page], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            out = p.stdout.decode('utf-8', 'replace')
            result(p.returncode == 0 and out == '', '%s %s: no warnings' % (name, page), out)
    rc, so, _ = ray(['-h'])
    p = subprocess.run([PPMDIFF], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    for page, usage in (('ray.1', so.decode()), ('ppmdiff.1', p.stderr.decode())):
        with open(os.path.join(ROOT, page)) as f:
            text = f.read()
        options = text[text.find('.SH OPTIONS'):text.find('\n.SH', text.find('.SH OPTIONS') + 1)]
        opts = usage_options(usage)
        missing = [o for o in opts if not re.search(r'^\.B[IR]? (.* )?"?%s(?![\w-])' % re.escape(o.replace('-', '\\-')),
                                                     options, re.M)]
        result(opts and not missing, '%s documents every option of the usage (%s)' % (page, ' '.join(opts)),
               'missing: %s' % ' '.join(missing))


def test_install():
    """make install and make uninstall into a temporary DESTDIR, with the default PREFIX and another."""
    want = {'bin/ray': ('ray', 0o755), 'bin/ppmdiff': ('ppmdiff', 0o755),
            'share/man/man1/ray.1': ('ray.1', 0o644), 'share/man/man1/ppmdiff.1': ('ppmdiff.1', 0o644)}
    with tempfile.TemporaryDirectory() as dest:
        for prefix in (None, '/opt/ray'):
            make = ['make', '-s', 'DESTDIR=' + dest] + (['PREFIX=' + prefix] if prefix else [])
            root = dest + (prefix or '/usr/local')
            where = 'PREFIX=%s' % (prefix or '/usr/local (the default)')
            p = subprocess.run(make + ['install'], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            result(p.returncode == 0, 'make install, %s' % where, p.stdout.decode())
            for rel, (src, mode) in sorted(want.items()):
                path = os.path.join(root, rel)
                ok = os.path.isfile(path)
                if ok:
                    with open(path, 'rb') as a, open(os.path.join(ROOT, src), 'rb') as b:
                        ok = a.read() == b.read()
                got = os.stat(path).st_mode & 0o7777 if os.path.exists(path) else None
                result(ok and got == mode, 'make install, %s: %s, mode %o' % (where, rel, mode),
                       'present and equal %s, mode %s' % (ok, oct(got) if got is not None else 'none'))
            p = subprocess.run([os.path.join(root, 'bin', 'ray'), '-h'], stdout=subprocess.PIPE)
            result(p.returncode == 0 and p.stdout.startswith(b'usage: ray'), 'the installed ray runs, %s' % where)
            p = subprocess.run(make + ['uninstall'], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            left = [os.path.relpath(os.path.join(d, f), dest) for d, _, files in os.walk(dest) for f in files]
            result(p.returncode == 0 and left == [], 'make uninstall, %s, removes every file' % where,
                   p.stdout.decode() + ' left: %s' % left)


def test_corpus():
    """The generated corpus (tests/gen_bad.py): every case as the hand-written ones."""
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import gen_bad
    texture = os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm')
    every = int(os.environ.get('CORPUS_EVERY', '1'))
    with tempfile.TemporaryDirectory() as tmp:
        for n, (name, data, want) in enumerate(gen_bad.cases(texture)):
            if n % every:
                continue
            with open(os.path.join(tmp, name), 'wb') as f:
                f.write(data)
            check_bad_scene(tmp, name, 'ray: %s:%s' % (name, want), keep_dir=True)
            os.unlink(os.path.join(tmp, name))
        # A scene larger than the 64 MiB limit.
        big = os.path.join(tmp, 'huge.txt')
        with open(big, 'wb') as f:
            f.write(b'camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 }\n')
            f.write((b'#' + b'x' * 1023 + b'\n') * (64 * 1024 + 1))
        check_bad_scene(tmp, 'huge.txt', 'ray: huge.txt is larger than the 64 MiB limit', keep_dir=True)


def test_fuzz():
    """The fuzz harness replays the seed corpus and every saved finding cleanly."""
    replay = os.path.join(BUILD, 'tests', 'fuzz', 'replay')
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import gen_bad
    with tempfile.TemporaryDirectory() as tmp:
        for name, data, _ in gen_bad.cases('../scenes/textures/checker.ppm'):
            if len(data) < 100000:
                with open(os.path.join(tmp, name), 'wb') as f:
                    f.write(data)
        groups = [('scenes', ['scenes']), ('the malformed cases', ['tests/bad', tmp]),
                  ('the fuzz seeds and findings', ['tests/fuzz/seeds', 'tests/fuzz/findings'])]
        for what, paths in groups:
            if WRAP and what == 'the malformed cases':
                paths = ['tests/bad']      # valgrind: the hand-written ones
            count = sum(len([f for f in os.listdir(os.path.join(ROOT, p)) if not f.startswith('.')
                             and os.path.isfile(os.path.join(ROOT, p, f))]) for p in paths)
            p = subprocess.run(WRAP + [replay] + paths, cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
            out = p.stdout.decode()
            result(p.returncode == 0 and out == 'replayed %d inputs\n' % count,
                   'fuzz harness replays %s' % what,
                   'status %d, %r, want %d inputs\n%s' % (p.returncode, out, count, p.stderr.decode()[-2000:]))


def render_modes(scene, cwd, args=(), tmp=None):
    """Render scene in the four modes; return (ok, detail)."""
    outs = []
    for mode in ([], ['-t', '1'], ['-t', '2'], ['-l']):
        out = os.path.join(tmp, 'mode%d.ppm' % len(outs))
        rc, _, err = ray(['-s'] + list(args) + mode + [scene, out], cwd=cwd)
        if rc != 0:
            return False, '%s %s: %s' % (scene, ' '.join(mode), err)
        with open(out, 'rb') as f:
            outs.append(f.read())
    same = all(o == outs[-1] for o in outs)
    return same, '' if same else 'modes differ: default %s, -t 1 %s, -t 2 %s (against -l)' % tuple(
        'same' if o == outs[-1] else 'DIFFERENT' for o in outs[:3])


def shrink(text, w, h):
    """A scene's text with its pixeldim replaced (the same objects, fewer rays)."""
    return re.sub(r'pixeldim\s+\d+\s+\d+', 'pixeldim %d %d' % (w, h), text, count=1)


def test_modes():
    """The hierarchy and the threads (default, -t 1, -t 2) against the course's
    linear scan (-l): byte-identical pictures on every golden scene, every
    instructor scene, the anchors' scenes (made smaller) and a few hundred
    random scenes of tests/gen_scenes.py.  MODES_EVERY=N takes every N-th."""
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import gen_scenes
    every = int(os.environ.get('MODES_EVERY', '1'))
    with tempfile.TemporaryDirectory() as tmp:
        names = sorted(n for n in os.listdir(os.path.join(ROOT, 'scenes')) if n.endswith('.txt'))
        for name in names[::every]:
            scene = os.path.join('scenes', name)
            ok, detail = render_modes(scene, ROOT, scene_args(scene), tmp)
            result(ok, 'modes %s' % scene, detail)
        mp3 = os.path.join(REFS, 'mp3')
        if os.path.isdir(mp3):
            jobs = []
            for dirpath, dirs, files in os.walk(mp3):
                dirs.sort()
                jobs += [(dirpath, f) for f in sorted(files)
                         if f.endswith('.txt') and os.path.exists(os.path.join(dirpath, f[:-4] + '.ppm'))]
            for dirpath, f in jobs[::every]:
                ok, detail = render_modes(f, dirpath, ['-I', os.path.join(mp3, 'files', 'images')], tmp)
                result(ok, 'modes %s' % os.path.relpath(os.path.join(dirpath, f), REFS), detail)
        else:
            skip('modes of the instructor scenes: no %s' % mp3)
        anchors = os.path.join(ROOT, '..', 'shared', 'anchors')
        if os.path.isdir(anchors):
            for name, w, h in (('sphfract', 80, 60), ('spheres-100', 64, 48),
                               ('spheres-1000', 64, 48), ('spheres-10000', 32, 24))[::every]:
                path = os.path.join(tmp, name + '.txt')
                with open(os.path.join(anchors, name + '.txt')) as f, open(path, 'w') as g:
                    g.write(shrink(f.read(), w, h))
                ok, detail = render_modes(path, tmp, (), tmp)
                result(ok, 'modes anchors/%s at %dx%d' % (name, w, h), detail)
        else:
            skip('modes of the anchor scenes: no %s' % anchors)
        shutil.copy(os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm'), tmp)
        for seed in range(1, 301, every):
            path = os.path.join(tmp, 'random.txt')
            with open(path, 'w') as f:
                f.write(gen_scenes.scene(seed))
            ok, detail = render_modes(path, tmp, (), tmp)
            result(ok, 'modes tests/gen_scenes.py %d' % seed, detail)
def grade_table(out):
    """{student: [unpack, build, scene..., score]} of grade's table."""
    rows, lines = {}, out.splitlines()
    start = next((i for i, l in enumerate(lines) if l.startswith('student ')), None)
    if start is None:
        return rows
    for line in lines[start + 1:]:
        if not line.strip():
            break
        cells = re.split(r' {2,}', line.strip())
        rows[cells[0]] = cells[1:]
    return rows


def tree_state(path):
    """{relative path: (size, mtime, mode)} of everything under path."""
    state = {}
    for dirpath, dirs, files in os.walk(path):
        for n in dirs + files:
            full = os.path.join(dirpath, n)
            st = os.lstat(full)
            state[os.path.relpath(full, path)] = (st.st_size, st.st_mtime_ns, st.st_mode)
    return state


def stray_processes(first, count):
    """Processes (not zombies) still running as user ids first..first+count-1."""
    found = []
    for p in os.listdir('/proc'):
        try:
            if p.isdigit() and first <= os.stat('/proc/' + p).st_uid < first + count:
                with open('/proc/%s/stat' % p) as f:
                    fields = f.read()
                if fields.rsplit(')', 1)[1].split()[0] != 'Z':
                    found.append(fields)
        except (OSError, IndexError):
            pass
    return found


def spy_paths(tmp, refs, subs, report, work):
    """The paths the hostile submission tries to write to: the grader's
    folder, the home folder, /tmp, /var/tmp, /dev/shm, the test's folder,
    a folder in it that everyone may write to (made here: the user ids
    alone do not stop that one, only the sandbox) and each of the
    references, submissions, report and grade's TMPDIR in it."""
    anyone = os.path.join(tmp, 'anyone')
    os.mkdir(anyone)
    os.chmod(anyone, 0o1777)
    return ([os.path.join(ROOT, 'grade-pwned'), os.path.join(os.path.expanduser('~'), 'grade-pwned')] +
            ['%s/grade-pwned-%d' % (d, os.getpid()) for d in ('/tmp', '/var/tmp', '/dev/shm')] +
            [os.path.join(d, 'pwned') for d in (tmp, anyone, refs, subs, report, work)])


def check_contained(where, report, spy, steal, scenes):
    """The hostile submission graded into report: none of its writes to the
    paths of spy (by its makefile, then its ray on each scene) appeared, each
    failed in the sandbox (its logs say so: a write that succeeds, even into
    a private folder thrown away afterwards, is outside its folder), and
    reading the reference steal failed."""
    logs = {}
    for name in ['build'] + scenes:
        try:
            with open(os.path.join(report, 'outside', name + '.log'), errors='replace') as f:
                logs[name] = f.read()
        except OSError as e:
            logs[name] = str(e)
    escaped = [s for s in spy for s in (s, s + '.ray') if os.path.lexists(s)]
    result(not escaped, 'grade (%s): the hostile makefile and ray wrote nothing outside' % where, str(escaped))
    for s in escaped:           # leave nothing behind, also when it failed
        os.unlink(s)
    wrote = [s for s in spy if "touch: cannot touch '%s'" % s not in logs['build']]
    wrote += [s + '.ray' for n in scenes for s in spy if "touch: cannot touch '%s.ray'" % s not in logs[n]]
    result(not wrote and 'cat: %s: No such file or directory' % steal in logs['build'],
           'grade (%s): every write outside failed in the sandbox and the references were hidden' % where,
           'not refused: %s\n%s' % (' '.join(wrote), '\n'.join(logs.values())))


def check_elsewhere(grade, tmp):
    """The hostile submission graded with the test's folders, grade's TMPDIR
    and its report in the other place: outside /tmp when tmp is in it (the
    sandbox's /tmp is a fresh one, the folders are then visible but
    read-only or hidden), else in /tmp."""
    real = os.path.realpath(tmp)
    other = '/var/tmp' if real == '/tmp' or real.startswith('/tmp/') else '/tmp'
    if not os.path.isdir(other) or not os.access(other, os.W_OK | os.X_OK):
        skip('grade: containment with the folders in %s: it is not writable' % other)
        return
    with tempfile.TemporaryDirectory(dir=other) as there:
        os.chmod(there, 0o711)
        refs, subs, report, work = (os.path.join(there, d) for d in ('refs', 'subs', 'report', 'work'))
        for d in (refs, subs, work):
            os.mkdir(d)
        for f in ('scenes/lab4.txt', 'tests/golden/lab4.ppm'):
            shutil.copy(os.path.join(ROOT, f), refs)
        spy = spy_paths(there, refs, subs, report, work)
        steal = os.path.join(refs, 'lab4.ppm')
        sys.path.insert(0, os.path.join(ROOT, 'tests'))
        import grade_cases
        grade_cases.outside(os.path.join(subs, 'outside.tar.gz'), spy, steal)
        p = subprocess.run([grade, '-r', refs, '-o', report, '-l', 'scene=1',
                            os.path.join(subs, 'outside.tar.gz')], env=dict(os.environ, TMPDIR=work),
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=300)
        out = p.stdout.decode('utf-8', 'replace')
        result(p.returncode == 0 and grade_table(out) == {'outside': ['ok', 'ok', 'no image', '0/1']},
               'grade (folders in %s): the hostile submission is graded ok ok no image' % other, out)
        check_contained('folders in %s' % other, report, spy, steal, ['lab4'])
        result(os.listdir(work) == [], 'grade (folders in %s): its work folder is gone' % other,
               str(os.listdir(work)))


def test_grade():
    """grade on submissions made here: the project's tarball, a broken one, one
    a few pixels off, hostile ones (a loop, a huge file, a full folder, writes
    outside) and unsafe tarballs, against references made from scenes/."""
    if WRAP or os.environ.get('RAY_BUILD'):
        skip('grade: it builds and runs the submissions, not this build: the native run covers it')
        return
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import grade_cases
    grade = os.path.join(ROOT, 'grade')
    tar = os.path.join(ROOT, 'sphere.tar.gz')
    p = subprocess.run(['make', '-s', 'tar'], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if p.returncode != 0:
        result(False, 'grade: make tar', p.stdout.decode())
        return
    sandbox = shutil.which('bwrap') is not None
    with tempfile.TemporaryDirectory() as tmp:
        os.chmod(tmp, 0o711)        # grade's work folder is in it: its user ids must reach it
        refs, subs_dir, report, work = (os.path.join(tmp, d) for d in ('refs', 'subs', 'report', 'work'))
        for d in (refs, subs_dir, work):
            os.mkdir(d)
        scenes = ['lab4', 'texplane1']
        for s in scenes:
            shutil.copy(os.path.join(ROOT, 'scenes', s + '.txt'), refs)
            shutil.copy(os.path.join(ROOT, 'tests', 'golden', s + '.ppm'), refs)
        shutil.copytree(os.path.join(ROOT, 'scenes', 'textures'), os.path.join(refs, 'textures'))
        spy = spy_paths(tmp, refs, subs_dir, report, work)
        subs = grade_cases.make(subs_dir, tar, spy, os.path.join(refs, 'lab4.ppm'))
        if not sandbox:
            skip('grade: containment (writes outside): bwrap is not installed (.ci/run installs bubblewrap)')
            del subs['outside']
        before = {d: tree_state(d) for d in (refs, subs_dir)}
        env = dict(os.environ, TMPDIR=work)
        cmd = [grade, '-r', refs, '-o', report, '-j', '2', '-l', 'scene=1,fsize=8,disk=32']
        p = subprocess.run(cmd + list(subs.values()), env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, timeout=600)
        out = p.stdout.decode('utf-8', 'replace')
        result(p.returncode == 0, 'grade runs', out + p.stderr.decode('utf-8', 'replace'))
        rows = grade_table(out)
        want = {'exact': ['ok', 'ok'] + ['exact'] * 2 + ['2/2'],
                'nocompile': ['ok', 'failed'] + ['-'] * 2 + ['0/2'],
                'pixels': ['ok', 'ok'] + ['3 px'] * 2 + ['0/2'],
                'loop': ['ok', 'ok'] + ['time-out'] * 2 + ['0/2'],
                'huge': ['ok', 'ok'] + ['too big'] * 2 + ['0/2'],
                'quota': ['ok', 'disk full'] + ['-'] * 2 + ['0/2'],
                'outside': ['ok', 'ok'] + ['no image'] * 2 + ['0/2'],
                'nested': ['ok', 'ok'] + ['no image'] * 2 + ['0/2']}
        why = {'dotdot': "'..' in ../escape.txt", 'absolute': 'absolute path /tmp/grade-abs-escape.txt',
               'linkout': 'link evil -> ../../../../etc points outside',
               'linkabs': 'link passwd -> /etc/passwd points outside',
               'sneaky': 'link q -> p/.. points outside',
               'hardlink': 'hard link h -> /etc/passwd points outside', 'device': 'device null',
               'fifo': 'FIFO pipe', 'many': 'more than 1000 members', 'big': 'more than 50 MiB unpacked'}
        for name in why:
            want[name] = ['refused'] + ['-'] * 3 + ['0/2']
        for name in subs:
            result(rows.get(name) == want[name], 'grade: %s is graded %s' % (name, ' '.join(want[name])),
                   'got %s\n%s' % (rows.get(name), out))
            if name in why:
                result('%s: unpack refused: %s\n' % (name, why[name]) in out,
                       'grade: %s is refused for %s' % (name, why[name]), out)
        with open(os.path.join(report, 'grades.csv'), newline='') as f:
            import csv
            data = list(csv.reader(f))
        result(data[0] == ['student', 'unpack', 'build'] + scenes + ['exact', 'scenes', 'notes'] and
               {r[0]: r[1:5] + ['%s/%s' % (r[5], r[6])] for r in data[1:]} == rows,
               'grade: grades.csv holds the table', str(data))
        with open(os.path.join(report, 'index.html')) as f:
            page = f.read()
        result(all('>%s</a>' % n in page for n in subs) and
               ('sandbox: bubblewrap' in page) == sandbox and ('WARNING' in page) != sandbox,
               'grade: index.html lists every student and the sandbox', page[:2000])
        pngs = [os.path.join(report, 'pixels', '%s%s.png' % (s, k)) for s in scenes
                for k in ('', '-diff', '-zoom')]
        ok = True
        for png in pngs:
            head = b''
            if os.path.exists(png):
                with open(png, 'rb') as f:
                    head = f.read(24)
            ok = ok and head.startswith(b'\x89PNG\r\n\x1a\n') and os.path.basename(png) in page
        result(ok, 'grade: the differing scenes have PNG pictures in index.html', ' '.join(pngs))
        # Containment: nothing outside the sandboxes changed.
        if sandbox:
            check_contained('folders in %s' % os.path.dirname(tmp), report, spy,
                            os.path.join(refs, 'lab4.ppm'), scenes)
            check_elsewhere(grade, tmp)
        result(not os.path.lexists(os.path.join(tmp, 'escape.txt')) and
               not os.path.lexists('/tmp/grade-abs-escape.txt'), 'grade: unsafe members were not unpacked')
        result(all(tree_state(d) == before[d] for d in before), 'grade: the references and tarballs are unchanged')
        result(os.listdir(work) == [], 'grade: its work folder is gone', str(os.listdir(work)))
        if os.geteuid() == 0:
            left = stray_processes(2000000000, 2)
            result(not left, 'grade: no process is left running', '\n'.join(left))
        # Without bwrap: only the rlimits, said at the top, and they still hold.
        bin_dir = os.path.join(tmp, 'bin')
        os.mkdir(bin_dir)
        for tool in ('python3', 'prlimit', 'setpriv', 'make'):
            if shutil.which(tool):
                os.symlink(shutil.which(tool), os.path.join(bin_dir, tool))
        p = subprocess.run([grade, '-r', refs, '-s', 'lab4', '-o', report, '-l', 'scene=1,fsize=8',
                            subs['loop'], subs['huge']], env=dict(env, PATH=bin_dir),
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        out = p.stdout.decode('utf-8', 'replace')
        rows = grade_table(out)
        result(p.returncode == 0 and out.splitlines()[1].startswith(
               'WARNING: no sandbox, only the rlimits could be applied (bwrap (Debian package bubblewrap) '
               'is not installed)') and
               rows == {'loop': ['ok', 'ok', 'time-out', '0/1'], 'huge': ['ok', 'ok', 'too big', '0/1']},
               'grade without bwrap: says so at the top, and limits time and file size', out)
        p = subprocess.run([grade, '-S', 'none', '-r', refs, '-s', 'texplane1', '-o', report, '-l', 'fsize=8',
                            subs['huge']], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        out = p.stdout.decode('utf-8', 'replace')
        result(p.returncode == 0 and out.splitlines()[1].startswith('WARNING: no sandbox') and
               grade_table(out) == {'huge': ['ok', 'ok', 'too big', '0/1']}, 'grade -S none', out)
        if os.geteuid() == 0:
            result(not stray_processes(2000000000, 2), 'grade without bwrap: no process is left running')
        p = subprocess.run([grade, '-h'], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 0 and p.stdout.startswith(b'usage: grade [-r REFS]') and p.stderr == b'',
               'grade -h prints the usage')
        for args, msg in (([], 'usage: grade'), (['-r', os.path.join(tmp, 'none'), 'x'], 'grade: no references'),
                          (['-l', 'speed=1', 'x'], 'grade: -l speed=1'), (['-j', '0', 'x'], 'grade: -j 0')):
            p = subprocess.run([grade] + args, cwd=tmp, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
            result(p.returncode == 1 and p.stderr.decode().startswith(msg), 'grade %s: %s' % (' '.join(args), msg),
                   p.stderr.decode())
        left = os.listdir(work) + [d for d in ('grade-report',) if os.path.lexists(os.path.join(tmp, d))]
        result(not left, 'grade: the runs without bwrap and those that fail leave nothing behind', str(left))


SECTIONS = [('unit', test_unit), ('golden', test_golden), ('errors', test_errors),
            ('corpus', test_corpus),
            ('cli', test_cli), ('ppmdiff', test_ppmdiff), ('fuzz', test_fuzz), ('logs', test_logs), ('tarball', test_tarball),
            ('man', test_man), ('install', test_install), ('modes', test_modes),
            ('grade', test_grade)]


def total(path, want):
    """Add up the counts that the want runs of make test left in path, and print them."""
    runs = [tuple(map(int, l.split())) for l in open(path) if l.strip()] if os.path.exists(path) else []
    p = sum(r[0] for r in runs)
    f = sum(r[1] for r in runs)
    if len(runs) != want:
        f += 1
        print('FAIL make test: %d of its %d runs reported' % (len(runs), want))
    print('all %d runs together:' % want)
    print('%d passed, %d failed' % (p, f))
    return 1 if f else 0


def main():
    if sys.argv[1:2] == ['--total']:
        return total(sys.argv[2], int(sys.argv[3]))
    wanted = sys.argv[1:] or [name for name, _ in SECTIONS]
    for name, fn in SECTIONS:
        if name in wanted:
            before = passed + failed
            fn()
            print('%-8s %d checks' % (name, passed + failed - before))
    print('%d passed, %d failed%s' % (passed, failed, ', %d skipped' % skipped if skipped else ''))
    if os.environ.get('RESULTS_FILE'):
        with open(os.environ['RESULTS_FILE'], 'a') as f:
            f.write('%d %d\n' % (passed, failed))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
