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
  png      PNG output of ray and ppmdiff -o, decoded by the test's own decoder
  refcheck tests/refcheck.py and its report on a small REFS folder made of scenes/
  fuzz     the fuzz harness replays scenes/, the malformed cases and tests/fuzz/findings
  logs     the model dump against the instructor's logs (../shared/course-refs)
  tarball  make tar, unpack in an empty folder, build, render, compare
  modes    the hierarchy and threads against the linear scan (-l): byte-identical
  man      the man pages: groff -ww and mandoc -Tlint clean, every option in them
  install  make install and make uninstall into a temporary DESTDIR
  grade    the grader on made-up submissions: exact, broken, hostile, unsafe
  pixel    ray -p X,Y: on every golden scene the trace's last line is the
           picture's pixel; the kinds of rays and cuts; bad -p values
  progress the progress line of a long render, under a pseudo-terminal and without
  arith    only when named: the extended operations of gcc's x87 build are the
           ext_t ones, and the pictures are those of the x87 build (build-387)
           on every golden, instructor and random scene (tests/arith.py)

Set RAY_WRAP to run every ray command under a wrapper, for example
RAY_WRAP="valgrind -q --error-exitcode=99 --leak-check=full", RAY_BUILD to
test the programs of another build folder (build-san), CORPUS_EVERY=N to
run only every N-th case of the generated corpus, PIXEL_EVERY=N to trace the
pixels of every N-th golden scene and options only.
Ends with the line "N passed, M failed"; exits 1 when anything failed.
"""
import html.parser
import contextlib
import os
import platform
import re
import shlex
import shutil
import struct
import subprocess
import sys
import tempfile
import types
import zlib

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
        # The thread count: its exact messages, and nothing written.
        for value in ('0', 'x', '257', '1.5', ''):
            rc, so, err = ray(['-t', value, lab4, os.path.join(tmp, 'x.ppm')])
            result(rc == 1 and err == "ray: -t needs a number of threads from 1 to %d, found '%s'\n"
                   % (256, value) and so == b'' and not os.path.exists(os.path.join(tmp, 'x.ppm')),
                   'bad thread count %r' % value, err)
        rc, so, err = ray(['-t'])
        result(rc == 1 and err.startswith('ray: -t needs a number\nusage: ray') and so == b'',
               '-t without a number', err)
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


@contextlib.contextmanager
def tmpfs(path, options, what):
    """A small tmpfs mounted at path for the with block, which gets True; when it
    cannot be mounted (not root) the check what is skipped and it gets False."""
    if not mount_tmpfs(path, options):
        skip('%s: cannot mount a tmpfs here (needs root)' % what)
        os.rmdir(path)
        yield False
        return
    try:
        yield True
    finally:
        subprocess.run(['umount', path])
        os.rmdir(path)


def read_only_output(tmp, scene, name, what):
    """Render scene into name in a read-only folder: a clear message, nothing written."""
    ro = os.path.join(tmp, 'ro-' + name)
    with tmpfs(ro, 'ro,size=64k', what) as mounted:
        if mounted:
            out = os.path.join(ro, name)
            rc, _, err = ray(['-s', scene, out])
            result(rc == 1 and err == "ray: cannot write '%s': Read-only file system\n" % out, what, err)


def test_full_disk(tmp):
    """A full filesystem and a read-only one: a clear message, nothing lost, nothing left."""
    lab4 = os.path.join('scenes', 'lab4.txt')
    full = os.path.join(tmp, 'full')
    with tmpfs(full, 'size=64k', 'full filesystem') as mounted:
        if mounted:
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
    read_only_output(tmp, lab4, 'x.ppm', 'unwritable folder')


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
                'box: x 1..2, y 0..1\n'
                'trace it: ray -p 2,1 scene.txt\n' % (a, d))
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


def png_chunks(data):
    """The chunks of a PNG file as (type, body), checking the signature and every CRC (zlib.crc32)."""
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError('no PNG signature')
    chunks, pos = [], 8
    while pos < len(data):
        if pos + 12 > len(data):
            raise ValueError('a chunk cut short at byte %d' % pos)
        n, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if len(body) != n or pos + 12 + n > len(data):
            raise ValueError('chunk %r cut short' % kind)
        crc, = struct.unpack('>I', data[pos + 8 + n:pos + 12 + n])
        if zlib.crc32(kind + body) != crc:
            raise ValueError('chunk %r at byte %d: bad CRC %08x' % (kind, pos, crc))
        chunks.append((kind, body))
        pos += 12 + n
    return chunks


def png_decode(data):
    """Decode an 8-bit RGB PNG independently of png.c, with Python's zlib.

    Checks the signature, every chunk's CRC, the IHDR fields, that the IDATs
    follow each other, that IEND ends the file, the zlib stream and the
    filter types, and undoes the five filters.  Returns (w, h, RGB bytes top
    row first, the set of filter types used, the zlib stream); raises
    ValueError on anything wrong."""
    chunks = png_chunks(data)
    kinds = [k for k, _ in chunks]
    if not chunks or kinds[0] != b'IHDR' or len(chunks[0][1]) != 13:
        raise ValueError('IHDR is not the first chunk')
    w, h, depth, colour, method, filt, interlace = struct.unpack('>IIBBBBB', chunks[0][1])
    if w < 1 or h < 1 or (depth, colour, method, filt, interlace) != (8, 2, 0, 0, 0):
        raise ValueError('IHDR %r is not an 8-bit RGB picture' % ((w, h, depth, colour, method, filt, interlace),))
    if kinds[-1] != b'IEND' or chunks[-1][1] != b'' or kinds.count(b'IEND') != 1:
        raise ValueError('IEND does not end the file: %r' % kinds)
    idat = [i for i, k in enumerate(kinds) if k == b'IDAT']
    if not idat or idat != list(range(idat[0], idat[0] + len(idat))):
        raise ValueError('the IDAT chunks are missing or not consecutive: %r' % kinds)
    stream = b''.join(chunks[i][1] for i in idat)
    z = zlib.decompressobj()
    try:
        raw = z.decompress(stream)
    except zlib.error as e:
        raise ValueError('zlib: %s' % e)
    if not z.eof or z.unused_data:
        raise ValueError('the zlib stream is incomplete or has trailing bytes')
    n = 3 * w
    if len(raw) != h * (n + 1):
        raise ValueError('%d bytes of image data, want %d' % (len(raw), h * (n + 1)))
    out, prev, types = bytearray(), bytearray(n), set()
    for y in range(h):
        f = raw[y * (n + 1)]
        row = bytearray(raw[y * (n + 1) + 1:(y + 1) * (n + 1)])
        types.add(f)
        if f == 1:
            for i in range(3, n):
                row[i] = (row[i] + row[i - 3]) & 255
        elif f == 2:
            row = bytearray((r + p) & 255 for r, p in zip(row, prev))
        elif f == 3:
            for i in range(n):
                row[i] = (row[i] + ((row[i - 3] if i >= 3 else 0) + prev[i]) // 2) & 255
        elif f == 4:
            for i in range(n):
                a, b = (row[i - 3] if i >= 3 else 0), prev[i]
                c = prev[i - 3] if i >= 3 else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif f != 0:
            raise ValueError('row %d: filter type %d' % (y, f))
        out += row
        prev = row
    return w, h, bytes(out), types, stream


def ppm_pixels(path):
    """(w, h, RGB bytes) of a PPM file (refcheck.py's reader)."""
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import refcheck
    return refcheck.read_ppm(path)


def make_png(w, h, raw_rows, bad_crc=False, drop_iend=False):
    """A PNG made here with Python's zlib from rows already filtered (bytes with their filter type byte)."""
    def chunk(kind, body):
        crc = zlib.crc32(kind + body) ^ (1 if bad_crc and kind == b'IDAT' else 0)
        return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', crc)
    png = (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
           chunk(b'IDAT', zlib.compress(b''.join(raw_rows))))
    return png if drop_iend else png + chunk(b'IEND', b'')


def png_fails(data):
    """The decoder's complaint about data, or None when it decodes."""
    try:
        png_decode(data)
    except ValueError as e:
        return str(e)
    return None


def test_png_decoder():
    """The test's own decoder: all five filters against rows filtered by hand, and bad files refused."""
    # A 2 x 5 picture, one filter type per row, filtered by hand (RFC 2083, 6).
    pixels = bytes([10, 20, 30, 40, 50, 60,  11, 22, 33, 44, 55, 66,  12, 20, 40, 50, 50, 70,
                    100, 0, 7, 200, 3, 9,  90, 5, 250, 180, 10, 20])
    rows = [bytes([0, 10, 20, 30, 40, 50, 60]),         # None
            bytes([1, 11, 22, 33, 33, 33, 33]),         # Sub: minus the pixel to the left
            bytes([2, 1, 254, 7, 6, 251, 4]),           # Up: minus the pixel above
            bytes([3, 94, 246, 243, 125, 234, 227]),    # Average of left and above, rounded down
            bytes([4, 246, 5, 243, 236, 5, 26])]        # Paeth
    good = make_png(2, 5, rows)
    try:
        w, h, px, types, _ = png_decode(good)
        ok = (w, h, px, types) == (2, 5, pixels, {0, 1, 2, 3, 4})
        detail = 'got %r' % ((w, h, list(px), types),)
    except ValueError as e:
        ok, detail = False, str(e)
    result(ok, 'png decoder: the five filter types undone as filtered by hand', detail)
    for what, data in (('a bad CRC', make_png(2, 5, rows, bad_crc=True)),
                       ('no IEND', make_png(2, 5, rows, drop_iend=True)),
                       ('a cut file', good[:-20]),
                       ('a filter type 5', make_png(2, 5, rows[:4] + [b'\x05' + rows[4][1:]])),
                       ('no signature', b'\x89PNG\r\n\x1a\x00' + good[8:])):
        why = png_fails(data)
        result(why is not None, 'png decoder refuses %s' % what, 'it decoded')


def pngcheck(path):
    """pngcheck's verdict on path: (ok, its output), or None when pngcheck is absent."""
    if not shutil.which('pngcheck'):
        return None
    p = subprocess.run(['pngcheck', path], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    out = p.stdout.decode('utf-8', 'replace')
    return p.returncode == 0 and out.startswith('OK: '), out


def check_png_file(what, png_path, want_w, want_h, want_px):
    """Decode png_path and compare it with the picture; pngcheck it when there is pngcheck."""
    with open(png_path, 'rb') as f:
        data = f.read()
    try:
        w, h, px, types, stream = png_decode(data)
    except ValueError as e:
        result(False, '%s decodes' % what, str(e))
        return None
    same = (w, h) == (want_w, want_h) and px == want_px
    detail = ''
    if not same:
        if (w, h) != (want_w, want_h):
            detail = 'size %d x %d, want %d x %d' % (w, h, want_w, want_h)
        else:
            i = next(i for i in range(len(px)) if px[i] != want_px[i]) // 3
            detail = 'first differing pixel: file row %d, x %d' % (i // w, i % w)
    result(same, '%s decodes to the same pixels' % what, detail)
    checked = pngcheck(png_path)
    if checked is not None:
        result(checked[0], '%s passes pngcheck' % what, checked[1])
    return data, types, stream


def test_png_scenes(tmp):
    """Every scene rendered as PNG and as PPM: the same pixels, at most half the size, real compression."""
    names = sorted(n[:-4] for n in os.listdir(os.path.join(ROOT, 'scenes')) if n.endswith('.txt'))
    if WRAP:
        names = [n for n in names if n in ('texplane1', 'aa1')]   # valgrind: two small ones
    if shutil.which('pngcheck') is None:
        skip('pngcheck is not installed: the PNGs are checked by the test\'s own decoder only')
    all_types, btypes = set(), set()
    for name in names:
        scene = os.path.join('scenes', name + '.txt')
        ppm, png = os.path.join(tmp, name + '.ppm'), os.path.join(tmp, name + '.png')
        rc1, _, err1 = ray(['-s'] + scene_args(scene) + [scene, ppm])
        rc2, _, err2 = ray(['-s'] + scene_args(scene) + [scene, png])
        if rc1 != 0 or rc2 != 0:
            result(False, 'png: render %s as PPM and PNG' % scene, err1 + err2)
            continue
        w, h, px = ppm_pixels(ppm)
        got = check_png_file('png of %s' % scene, png, w, h, px)
        if got is None:
            continue
        data, types, stream = got
        all_types |= types
        ppm_size = os.path.getsize(ppm)
        result(len(data) <= ppm_size / 2, 'png of %s is at most half its PPM' % scene,
               '%d bytes, the PPM %d' % (len(data), ppm_size))
        # The first deflate block's type (bits 1-2 after the 2-byte zlib header): 1 fixed, 2 dynamic.
        btype = (stream[2] >> 1) & 3 if len(stream) > 2 else 0
        btypes.add(btype)
        result(btype in (1, 2), 'png of %s is compressed with Huffman codes, not stored' % scene,
               'block type %d' % btype)
        os.unlink(ppm)
        os.unlink(png)
    if not WRAP:
        result(all_types == {0, 1, 2, 3, 4}, 'png rows are filtered by all five filter types across the scenes',
               'used %s' % sorted(all_types))
        result(2 in btypes, 'png: some pictures are coded with dynamic Huffman codes',
               'first block types %s' % sorted(btypes))


def test_png_ppmdiff(tmp):
    """ppmdiff -o x.png: the same picture as -o x.ppm, for real renders and random pictures of odd sizes."""
    import random
    rng = random.Random(9)
    cases = [('lab4 against lab4-round', os.path.join(ROOT, 'tests', 'golden', 'lab4.ppm'),
              os.path.join(ROOT, 'tests', 'golden', 'lab4-round.ppm'))]
    for w, h in ((1, 1), (3, 2), (700, 1), (1, 300), (300, 300)):
        a = bytes(rng.randrange(256) for _ in range(3 * w * h))
        b = bytes(v if rng.random() < 0.9 else rng.randrange(256) for v in a)
        pa, pb = os.path.join(tmp, 'r%dx%d-a.ppm' % (w, h)), os.path.join(tmp, 'r%dx%d-b.ppm' % (w, h))
        for path, px in ((pa, a), (pb, b)):
            with open(path, 'wb') as f:
                f.write(b'P6 %d %d 255\n' % (w, h) + px)
        cases.append(('random %d x %d pictures' % (w, h), pa, pb))
    for what, a, b in cases:
        dppm, dpng = os.path.join(tmp, 'd.ppm'), os.path.join(tmp, 'd.png')
        p1 = subprocess.run([PPMDIFF, '-q', '-o', dppm, a, b])
        p2 = subprocess.run([PPMDIFF, '-q', '-o', dpng, a, b])
        if p1.returncode not in (0, 1) or p2.returncode != p1.returncode or not os.path.exists(dpng):
            result(False, 'ppmdiff -o d.png, %s' % what, 'status %d and %d' % (p1.returncode, p2.returncode))
            continue
        w, h, px = ppm_pixels(dppm)
        got = check_png_file('ppmdiff -o d.png, %s,' % what, dpng, w, h, px)
        if got and what.startswith('random 300'):
            n = sum(1 for k, _ in png_chunks(got[0]) if k == b'IDAT')
            result(n > 1, 'ppmdiff -o d.png: a large picture spans several IDAT chunks', '%d IDAT' % n)
        os.unlink(dppm)
        os.unlink(dpng)


def test_png_errors(tmp):
    """Writing a PNG fails as writing a PPM does: a message, exit 1, nothing lost, nothing left."""
    lab4 = os.path.join('scenes', 'lab4.txt')
    old = b'an existing picture'
    out = os.path.join(tmp, 'nodir', 'x.png')
    rc, so, err = ray(['-s', lab4, out])
    result(rc == 1 and err == "ray: cannot write '%s': No such file or directory\n" % out and
           not os.path.exists(os.path.dirname(out)), 'png into a missing folder', err)
    full = os.path.join(tmp, 'full.png')
    if os.path.exists('/dev/full'):
        os.symlink('/dev/full', full)
        rc, _, err = ray(['-s', lab4, full])
        result(rc == 1 and err == "ray: cannot write the image to '%s': No space left on device\n" % full,
               'png onto /dev/full (a link named full.png)', err)
        p = subprocess.run([PPMDIFF, '-q', '-o', full, 'tests/golden/lab4.ppm', 'tests/golden/lab4-round.ppm'],
                           cwd=ROOT, stderr=subprocess.PIPE)
        result(p.returncode == 2 and p.stderr.decode() == "ppmdiff: cannot write '%s': No space left on device\n"
               % full, 'ppmdiff -o onto /dev/full (a link named full.png) exits 2', p.stderr.decode())
        os.unlink(full)
    if WRAP:
        return      # valgrind: the rest runs the same code of png.c again
    p = subprocess.run([PPMDIFF, '-o', out, 'tests/golden/lab4.ppm', 'tests/golden/lab4.ppm'], cwd=ROOT,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    result(p.returncode == 2 and p.stderr.decode().startswith("ppmdiff: cannot open '%s'" % out),
           'ppmdiff -o x.png into a missing folder exits 2', p.stderr.decode())
    keep = os.path.join(tmp, 'keep.png')
    with open(keep, 'wb') as f:
        f.write(old)
    rc, _, err = ray(['-s', os.path.join('tests', 'bad', 'empty.txt'), keep])
    with open(keep, 'rb') as f:
        same = f.read() == old
    result(rc == 1 and same and sorted(os.listdir(tmp)) == ['keep.png'],
           'a bad scene leaves an existing .png untouched', '%s %s %s' % (err, same, os.listdir(tmp)))
    rc, _, err = ray(['-s', lab4, keep])
    with open(keep, 'rb') as f:
        head = f.read(8)
    result(rc == 0 and head == b'\x89PNG\r\n\x1a\n' and sorted(os.listdir(tmp)) == ['keep.png'],
           'a good render replaces the .png, leaving no temporary file', err)
    os.unlink(keep)
    for name in ('x.png.ppm', 'x.pngs', 'x'):
        path = os.path.join(tmp, name)
        rc, _, err = ray(['-s', lab4, path])
        with open(path, 'rb') as f:
            head = f.read(3)
        result(rc == 0 and head == b'P6 ', 'a name not ending in .png (%s) gets a PPM' % name, err)
        os.unlink(path)
    path = os.path.join(tmp, 'X.PNG')
    rc, _, err = ray(['-s', lab4, path])
    with open(path, 'rb') as f:
        head = f.read(8)
    result(rc == 0 and head == b'\x89PNG\r\n\x1a\n', 'a name ending in .PNG gets a PNG', err)
    os.unlink(path)
    test_png_full_disk(tmp)


def test_png_full_disk(tmp):
    """A full filesystem and a read-only one, for a PNG (root only: tmpfs mounts)."""
    lab4 = os.path.join('scenes', 'lab4.txt')
    full = os.path.join(tmp, 'fullfs')
    with tmpfs(full, 'size=64k', 'png on a full filesystem') as mounted:
        if mounted:
            out = os.path.join(full, 'x.png')
            with open(out, 'wb') as f:
                f.write(b'an existing picture')
            try:
                with open(os.path.join(full, 'filler'), 'wb') as f:
                    while True:
                        f.write(b'\0' * 4096)
                        f.flush()
            except OSError:
                pass
            rc, _, err = ray(['-s', lab4, out])
            with open(out, 'rb') as f:
                same = f.read() == b'an existing picture'
            result(rc == 1 and err == "ray: cannot write the image to '%s': No space left on device\n" % out
                   and same and sorted(os.listdir(full)) == ['filler', 'x.png'],
                   'png on a full filesystem keeps the existing file', '%s %s %s' % (err, same, os.listdir(full)))
            os.unlink(out)
            rc, _, err = ray(['-s', lab4, out])
            result(rc == 1 and 'No space left on device' in err and os.listdir(full) == ['filler'],
                   'png on a full filesystem leaves nothing', '%s %s' % (err, os.listdir(full)))
    read_only_output(tmp, lab4, 'x.png', 'png into a read-only folder')


def test_png():
    """PNG output (png.c): decoded here and compared with the PPM, its size, its errors."""
    if not WRAP:    # valgrind: ray's PNGs only (ppmdiff and the decoder do not run under it)
        test_png_decoder()
        with tempfile.TemporaryDirectory() as tmp:
            test_png_ppmdiff(tmp)
    with tempfile.TemporaryDirectory() as tmp:
        test_png_scenes(tmp)
    with tempfile.TemporaryDirectory() as tmp:
        test_png_errors(tmp)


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
    """tests/refcheck.py on a small REFS folder made of our scenes: its report, refcheck/index.html."""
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
        sys.path.insert(0, os.path.join(ROOT, 'tests'))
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
        p = subprocess.run([sys.executable, os.path.join(ROOT, 'tests', 'refcheck.py'), '-o', out, refs],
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


def read_ppm(data):
    """(width, height, pixel bytes) of a P6 picture with the header "P6 W H 255\\n"."""
    head = data.split(b'\n', 1)[0]
    magic, w, h, _ = head.split()
    assert magic == b'P6'
    return int(w), int(h), data[len(head) + 1:]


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
    every = int(os.environ.get('PIXEL_EVERY', '1'))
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
        if not WRAP and not os.environ.get('RAY_BUILD'):
            import resource

            def limit():
                resource.setrlimit(resource.RLIMIT_AS, (256 << 20, 256 << 20))
        start = time.time()
        try:
            p = subprocess.run(WRAP + [RAY, '-s', '-a', '1024', '-p', '16383,16383', scene], preexec_fn=limit,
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
        result(rc == 1 and err.startswith('ray: -p needs a pixel X,Y\nusage: ray') and so == b'',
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
            p = subprocess.run(WRAP + [RAY, '-s', '-p', '1,1', scene], stdout=out, stderr=subprocess.PIPE)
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
        p = subprocess.Popen(WRAP + [RAY] + args, cwd=cwd, stdin=subprocess.DEVNULL, stdout=fout, stderr=slave)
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
        # A scene of exactly 64 MiB is read (a scene of its own, padded with a comment).
        head = b'camera c { pixeldim 4 2 worlddim 8 6 viewpoint 4 3 5 }\n#'
        with open(big, 'wb') as f:
            f.write(head + b'x' * (64 * 1024 * 1024 - len(head) - 1) + b'\n')
        out = os.path.join(tmp, 'exact.ppm')
        rc, _, err = ray(['-s', 'huge.txt', out], cwd=tmp)
        size = os.path.getsize(big)
        result(rc == 0 and os.path.exists(out) and size == 64 * 1024 * 1024,
               'a scene of exactly the 64 MiB limit is read',
               'status %d, %d bytes, %s' % (rc, size, err))
        os.unlink(big)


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
            try:
                # A finding that hangs again must fail here, not stall the suite.
                p = subprocess.run(WRAP + [replay] + paths, cwd=ROOT, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, timeout=900)
            except subprocess.TimeoutExpired:
                result(False, 'fuzz harness replays %s' % what, 'no end after 900 s')
                continue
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
            with open(os.path.join(report, 'students', 'outside', name + '.log'), errors='replace') as f:
                logs[name] = f.read()
        except OSError as e:
            logs[name] = str(e)
    escaped = [s for s in spy for s in (s, s + '.ray') if os.path.lexists(s)]
    result(not escaped, 'grade (%s): the hostile makefile and ray wrote nothing outside' % where, str(escaped))
    for s in escaped:           # leave nothing behind, also when it failed
        os.unlink(s)
    # /tmp in the box is a folder of its own (the test sees that nothing
    # appeared in the real one): a write straight into it succeeds.
    spy = [s for s in spy if os.path.dirname(s) != '/tmp']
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
            skip('grade: bwrap is not installed (.ci/run installs bubblewrap): grade refuses to run')
            return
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
        pngs = [os.path.join(report, 'students', 'pixels', '%s%s.png' % (s, k)) for s in scenes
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
        result(not left, 'grade: the runs that fail leave nothing behind', str(left))
    # The attacks on the box (tests/grade_box.py).
    import grade_box
    grade_box.run(types.SimpleNamespace(result=result, skip=skip, grade_table=grade_table, grade=grade,
                                        root=ROOT, refs=REFS, tarball=tar))


def test_arith():
    """The reference arithmetic written in the code (tests/arith.py): the
    extended operations of gcc's x87 build are the ext_t ones, and the
    pictures are those of gcc's x87 build (RAY_X87_BUILD, build-387)."""
    sys.path.insert(0, os.path.join(ROOT, 'tests'))
    import arith
    t = types.SimpleNamespace(result=result, skip=skip, scene_args=scene_args, refs=REFS,
                              ray_path=RAY)
    arith.run_sites(t)
    if ARITH != 'x87':
        skip('arith pictures: this build computes in double')
        return
    arith.run_pictures(t, os.path.join(ROOT, os.environ.get('RAY_X87_BUILD', 'build-387')),
                       int(os.environ.get('ARITH_EVERY', '1')))


SECTIONS = [('unit', test_unit), ('golden', test_golden), ('errors', test_errors),
            ('corpus', test_corpus),
            ('cli', test_cli), ('ppmdiff', test_ppmdiff), ('png', test_png), ('refcheck', test_refcheck),
            ('fuzz', test_fuzz), ('logs', test_logs), ('tarball', test_tarball),
            ('man', test_man), ('install', test_install), ('modes', test_modes),
            ('grade', test_grade), ('pixel', test_pixel), ('progress', test_progress),
            ('arith', test_arith)]
# Sections run only when named (make test-arith and test-clang name them).
ON_DEMAND = ('arith',)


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
    wanted = sys.argv[1:] or [name for name, _ in SECTIONS if name not in ON_DEMAND]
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
