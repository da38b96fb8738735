"""tests/harness.py - what every section of the tests shares: the
environment, read once here; the one results object; running ray and
ppmdiff; a few helpers of more than one section.

The environment (tests/run.py's usage says what each variable does):
RAY_BUILD, RAY_EMU, RAY_WRAP, RAY_ARITH, RAY_DOUBLE_BUILD, CORPUS_EVERY,
MODES_EVERY, PIXEL_EVERY and RESULTS_FILE.
"""
import contextlib
import os
import platform
import re
import shlex
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'tools'))
sys.path.insert(0, os.path.join(ROOT, 'tests'))
# RAY_BUILD names the folder of another build of the programs (build/san);
# the test programs are in that folder, or in build/ for the top folder's.
OTHER_BUILD = os.environ.get('RAY_BUILD', '')
BUILD = os.path.join(ROOT, OTHER_BUILD)
RAY = os.path.join(BUILD, 'ray')
PPMDIFF = os.path.join(BUILD, 'ppmdiff')
TESTBIN = os.path.join(ROOT, OTHER_BUILD or 'build')
UNIT = os.path.join(TESTBIN, 'tests', 'unit')
# The instructor's test set (NAME.txt with NAME.ppm, files/...): RAY_REFS
# (make test REFS=DIR sets it), or where the course's folder lies beside
# the project.  Where it is missing the checks that need it say skipped.
REFS = os.path.abspath(os.environ.get('RAY_REFS') or
                       os.path.join(ROOT, '..', 'shared', 'course-refs', 'mp3'))
NO_REFS = 'no reference folder %s (make test REFS=DIR names one)' % REFS
WRAP = shlex.split(os.environ.get('RAY_WRAP', ''))
# RAY_EMU runs the programs of a build for another machine: the emulator
# (make test-arm: qemu-aarch64 for the aarch64 build, explicitly, for a
# kernel may have no binfmt entry for it).  Every program of the build goes
# through it: ray, ppmdiff, the unit test and the fuzz replay.  Unlike
# RAY_WRAP, which checks the programs and is slow, no check is skipped for it.
EMU = shlex.split(os.environ.get('RAY_EMU', ''))
# The arithmetic the programs compute in (the makefile exports it): x87, or
# double for a double build and under valgrind, which simulates x87 in double.
ARITH = os.environ.get('RAY_ARITH') or (
    'x87' if platform.machine() in ('x86_64', 'i386', 'i686') else 'double')
# The native double build (make test-arm: build/double): the pictures of
# the golden scenes that depend on the arithmetic (tests/arith-dependent.txt)
# are compared with its, where the build under test computes in double.
DOUBLE_BUILD = os.environ.get('RAY_DOUBLE_BUILD') and os.path.join(ROOT, os.environ['RAY_DOUBLE_BUILD'])
# Every N-th case only, of the generated corpus, the modes and the pixels.
CORPUS_EVERY = int(os.environ.get('CORPUS_EVERY', '1'))
MODES_EVERY = int(os.environ.get('MODES_EVERY', '1'))
PIXEL_EVERY = int(os.environ.get('PIXEL_EVERY', '1'))
# Where a run adds its counts, for make test's total.
RESULTS_FILE = os.environ.get('RESULTS_FILE')


class Results:
    """The counts of a run: checks passed, failed and skipped."""

    def __init__(self):
        self.passed = self.failed = self.skipped = 0

    def result(self, ok, what, detail=''):
        """Count one check; print it when it fails."""
        if ok:
            self.passed += 1
        else:
            self.failed += 1
            print('FAIL %s%s' % (what, ('\n     ' + detail.strip().replace('\n', '\n     ')) if detail else ''))

    def skip(self, what):
        """Count a check that cannot run here, and say why."""
        self.skipped += 1
        print('skipped: %s' % what)


RESULTS = Results()
result = RESULTS.result
skip = RESULTS.skip


def ray(args, cwd=ROOT, stdin=None, stdout=None):
    """Run ray with args; return (status, stdout bytes, stderr text)."""
    p = subprocess.run(EMU + WRAP + [RAY] + args, cwd=cwd, input=stdin,
                       stdout=stdout or subprocess.PIPE, stderr=subprocess.PIPE)
    return p.returncode, p.stdout, p.stderr.decode('utf-8', 'replace')


def ppmdiff(a, b):
    """Run ppmdiff on two pictures; return (status, its report)."""
    p = subprocess.run(EMU + [PPMDIFF, a, b], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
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


def snapshot(folder):
    """Every file under folder: whether it is a symbolic link, its inode and its bytes."""
    files = {}
    for dirpath, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(dirpath, name)
            with open(path, 'rb') as f:
                files[os.path.relpath(path, folder)] = (os.path.islink(path), os.lstat(path).st_ino, f.read())
    return files


def on_terminal(args, stdin=None, seconds=60):
    """Run ray with standard output on a pseudo-terminal; (status, stderr text, the bytes the terminal got)."""
    import pty
    import select
    import time
    master, slave = pty.openpty()
    got = b''
    try:
        with open(stdin or os.devnull, 'rb') as fin, tempfile.TemporaryFile() as ferr:
            p = subprocess.Popen(EMU + WRAP + [RAY] + args, cwd=ROOT, stdin=fin, stdout=slave, stderr=ferr)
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


# Where the browser's screenshots of the report pages go, for a person to
# look at (build/ is the build's folder, ignored by git).
SHOTS = os.path.join(ROOT, 'build', 'screenshots')
BROWSER_PYTHON = '/usr/bin/python3'     # Debian's, which has python3-selenium


def browser_check(what, index, tmp, png_decode):
    """Open the report page index in headless Chromium (tests/browser.py)
    and check it as a reader sees it: every picture loads, every link of
    the page leads somewhere, the figures are labelled, the flip shows the
    other picture and back, and the crop of the differences, as drawn,
    shows a single differing pixel (red, or blue on a knife edge) as a
    square of 8 x 8 screen pixels at the least.  Writes a screenshot of the page into SHOTS.  Skipped where
    Chromium, chromedriver or python3-selenium are missing."""
    import base64
    import json
    have = all(os.path.exists(p) for p in ('/usr/bin/chromium', '/usr/bin/chromedriver', BROWSER_PYTHON))
    if not have or subprocess.run([BROWSER_PYTHON, '-c', 'import selenium'], stderr=subprocess.DEVNULL).returncode:
        skip('%s in a browser: no chromium, chromedriver or python3-selenium '
             '(.ci/run installs chromium chromium-driver python3-selenium)' % what)
        return
    os.makedirs(SHOTS, exist_ok=True)
    shot = os.path.join(SHOTS, what.replace(' ', '-') + '.png')
    profile = tempfile.mkdtemp(dir=tmp)
    p = subprocess.run([BROWSER_PYTHON, os.path.join(ROOT, 'tests', 'browser.py'), os.path.abspath(index),
                        shot, profile], stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=300)
    try:
        got = json.loads(p.stdout.decode().strip().splitlines()[-1])
    except (ValueError, IndexError):
        result(False, '%s in a browser: the page opens' % what, p.stderr.decode()[-2000:])
        return
    unloaded = [src for src, width in got['images'] if not width]
    result(got['images'] and not unloaded, '%s in a browser: every picture loads (%d)' % (what, len(got['images'])),
           '%r' % unloaded)
    result(not got['missing'], '%s in a browser: every link of the page leads to a section' % what,
           '%r' % got['missing'])
    result(got['labels'] and all(l.strip() for l in got['labels']),
           '%s in a browser: every figure is labelled' % what, '%r' % got['labels'])
    flip = got['flip']
    result(len(flip) == 3 and flip[0][0] == 'reference' and flip[0][1] == ['reference'] and
           flip[1][0] != 'reference' and flip[1][1] == [flip[1][0]] and flip[2] == flip[0],
           '%s in a browser: flip shows the other picture in place, and back' % what, '%r' % flip)
    marked = 0
    if got['crop']:         # red off the knife edges, blue on them (refcheck's ppmdiff -k)
        w, h, px = png_decode(base64.b64decode(got['crop']), alpha=True)[:3]
        marked = sum(1 for j in range(0, len(px), 3) if max(px[j], px[j + 2]) > 200 and px[j + 1] < 100 and
                     min(px[j], px[j + 2]) < 100)
    result(marked >= 64, '%s in a browser: the crop shows the differing pixel (%d red or blue screen pixels)'
           % (what, marked))
    result(os.path.exists(shot), '%s in a browser: a screenshot of the page is in %s' % (what, shot))
