"""tests/sec_cli.py - the command line: usage, standard input and output, missing files,
write errors, outputs that are inputs, a terminal, a full disk, no memory.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

from harness import EMU, ROOT, RAY, WRAP, ARITH, OTHER_BUILD, result, skip, ray, ppmdiff, snapshot, on_terminal, tmpfs, read_only_output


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
        result(rc == 1 and err == "ray: -t needs a number\nTry 'ray -h' for more.\n" and so == b'',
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
        test_dump_buffered(tmp)
        # Each in a folder of its own, which they check file by file.
        for fn in (test_options, test_output_checked_early, test_extensions, test_terminal_input, test_signals):
            sub = os.path.join(tmp, fn.__name__)
            os.mkdir(sub)
            fn(sub)
            shutil.rmtree(sub)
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
            p = subprocess.run(EMU + WRAP + [RAY] + args, cwd=d, stdin=fin, stdout=fout, stderr=subprocess.PIPE)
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
    if WRAP or OTHER_BUILD:
        skip('out of memory: not under valgrind or the sanitizers (they reserve the address space)')
        return
    import resource
    scene = os.path.join(tmp, 'big.txt')
    with open(scene, 'w') as f:
        f.write('camera c { pixeldim 16384 16384 worlddim 8 6 viewpoint 4 3 5 }\n')

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (256 << 20, 256 << 20))
    out = os.path.join(tmp, 'big.ppm')
    p = subprocess.run(EMU + [RAY, '-s', scene, out], preexec_fn=limit, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    result(p.returncode == 1 and p.stderr == b'ray: out of memory for the image\n' and not os.path.exists(out),
           'out of memory for the image', p.stderr.decode())
    os.unlink(scene)


def test_dump_buffered(tmp):
    """The model dump of a large scene goes out in few writes (standard error
    is unbuffered: one write a line would be some 5 a sphere), whole and the
    same as the one of a closed-then-reopened standard error; a closed
    standard error still gets the picture."""
    scene = os.path.join(tmp, 'many.txt')
    with open(scene, 'w') as f:
        subprocess.run([sys.executable, os.path.join(ROOT, 'tests', 'gen_spheres.py'), '2000', '1', '4x4'],
                       stdout=f, check=True)
    out = os.path.join(tmp, 'many.ppm')
    rc, _, plain = ray([scene, out])
    rc_s, _, silent = ray(['-s', scene, out])
    lines = plain.count('\n')
    result(rc == 0 and rc_s == 0 and silent == '' and plain.startswith('camera') and
           plain.count('sphere ') == 2000, 'the dump of 2000 spheres is whole', '%d %d' % (rc, lines))
    # Not under the wrapper: valgrind itself needs its standard error.
    p = subprocess.run(EMU + [RAY, scene, out], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                       preexec_fn=lambda: os.close(2))
    result(p.returncode == 0 and os.path.getsize(out) > 0, 'closed standard error: the picture still made',
           str(p.returncode))
    strace = shutil.which('strace')
    if strace is None or WRAP:
        skip('the dump\'s writes: no strace here (or under a wrapper)')
        for name in (scene, out):
            os.unlink(name)
        return
    trace = os.path.join(tmp, 'writes.txt')
    # LeakSanitizer does not run under ptrace: the sanitizers' build checks its writes without it.
    env = dict(os.environ, ASAN_OPTIONS='detect_leaks=0')
    p = subprocess.run([strace, '-f', '-e', 'trace=write', '-o', trace] + EMU + [RAY, scene, out],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    with open(trace) as f:
        writes = sum(1 for l in f if ' write(' in l or l.startswith('write('))
    result(p.returncode == 0 and p.stderr.decode() == plain and writes < lines // 50,
           'the dump of %d lines in few writes' % lines, '%d writes, status %d, %s' % (
               writes, p.returncode, p.stderr.decode()[-300:] if p.stderr.decode() != plain else 'the dump'))
    for name in (scene, out, trace):
        os.unlink(name)


def test_options(tmp):
    """getopt's conventions: grouped flags, attached values, --, options after the files, --help, --version."""
    lab4 = os.path.join(ROOT, 'scenes', 'lab4.txt')
    plain = os.path.join(tmp, 'plain.ppm')
    ray(['-s', '-l', '-a', '4', lab4, plain])
    with open(plain, 'rb') as f:
        want = f.read()
    got = os.path.join(tmp, 'got.ppm')
    for args in (['-ls', '-a4'], ['-lsa4'], ['-sla', '4'], ['-l', '-a4', '-s'], ['-t2', '-ls', '-a', '4'],
                 ['-ls', '-a4', '--'], [lab4, '-ls', got, '-a4']):
        if os.path.exists(got):
            os.unlink(got)
        files = [] if lab4 in args else [lab4, got]
        rc, so, err = ray(args + files)
        same = os.path.exists(got) and open(got, 'rb').read() == want
        result(rc == 0 and err == '' and same, 'options %s: the picture of -s -l -a 4' % ' '.join(
            a for a in args if a not in (lab4, got)), err)
    os.unlink(got)
    # After --, a name that begins with '-' is a file.
    shutil.copy(lab4, os.path.join(tmp, '-scene.txt'))
    rc, _, err = ray(['-ls', '-a4', '--', '-scene.txt', 'dash.ppm'], cwd=tmp)
    result(rc == 0 and err == '' and open(os.path.join(tmp, 'dash.ppm'), 'rb').read() == want,
           "ray -- -scene.txt: a file named with a leading '-'", err)
    os.unlink(os.path.join(tmp, '-scene.txt'))
    os.unlink(os.path.join(tmp, 'dash.ppm'))
    rc, so, err = ray(['-p3,4', '-s', lab4])
    rc2, so2, _ = ray(['-s', '-p', '3,4', lab4])
    result(rc == 0 and so == so2 and so.split(b'\n')[-2].startswith(b'pixel 3 4: '), 'ray -p3,4 is ray -p 3,4', err)
    rc, so, err = ray(['-sp', '3,4', lab4])
    result(rc == 0 and so == so2, 'ray -sp 3,4: a value after a group', err)
    for long, short in (('--help', '-h'), ('--version', '-V')):
        rc, so, err = ray([long])
        rc2, so2, _ = ray([short])
        result(rc == 0 and so == so2 and so != b'' and err == '', 'ray %s is ray %s' % (long, short), err)
    rc, so, _ = ray(['-h'])
    result(b'--help' in so and b'--version' in so and b'-ls' in so, 'ray -h names --help, --version and the grouping')
    # A mistake: one line, and where to find more; not the whole usage.
    hint = "Try 'ray -h' for more.\n"
    for args, msg in ((['-x'], "unknown option '-x'"), (['-lx', lab4], "unknown option '-x'"),
                      (['--bogus'], "unknown option '--bogus'"), (['--verbose', lab4], "unknown option '--verbose'"),
                      (['-a'], '-a needs a number'), (['-sI'], '-I needs a folder'),
                      (['-q'], '-q needs a rule'), ([lab4, 'a.ppm', 'b.ppm'], 'too many file names')):
        rc, so, err = ray(args, cwd=tmp)
        result(rc == 1 and err == 'ray: %s\n%s' % (msg, hint) and so == b'' and os.listdir(tmp) == ['plain.ppm'],
               'mistake %s: one line and the hint' % ' '.join(a if a != lab4 else 'lab4.txt' for a in args),
               'status %d, %r' % (rc, err))
    os.unlink(plain)


def test_output_checked_early(tmp):
    """An output that cannot be written is refused before the scene is read or rendered."""
    import time
    slow = os.path.join(tmp, 'slow.txt')
    with open(slow, 'w') as f:     # hours of work
        f.write('camera c { pixeldim 16384 16384 worlddim 8 6 viewpoint 4 3 5 }\n'
                'material m { ambient 1 1 1 }\nsphere s { material m center 4 3 -3 radius 2 }\n')
    os.mkdir(os.path.join(tmp, 'folder'))
    with open(os.path.join(tmp, 'file'), 'w') as f:
        f.write('x')
    for what, out, why in (('a missing folder', 'nodir/x.ppm', 'No such file or directory'),
                           ('a folder', 'folder', 'Is a directory'),
                           ('a folder, with a slash', 'folder/', 'Is a directory'),
                           ('a file as the folder', 'file/x.ppm', 'Not a directory'),
                           ('a missing folder, PNG', 'nodir/x.png', 'No such file or directory')):
        start = time.time()
        rc, so, err = ray(['-a', '1024', slow, out], cwd=tmp)
        took = time.time() - start
        result(rc == 1 and err == "ray: cannot write '%s': %s\n" % (out, why) and so == b'' and took < 20 and
               sorted(os.listdir(tmp)) == ['file', 'folder', 'slow.txt'] and os.listdir(os.path.join(tmp, 'folder')) == [],
               'output in %s: refused before the render, nothing written' % what,
               'status %d in %.1f s: %r' % (rc, took, err))
    # Before the scene is read: a malformed or a missing scene is not even looked at.
    rc, _, err = ray([os.path.join(ROOT, 'tests', 'bad', 'unclosed-entity.txt'), 'nodir/x.ppm'], cwd=tmp)
    result(rc == 1 and err == "ray: cannot write 'nodir/x.ppm': No such file or directory\n",
           'output in a missing folder: said before the scene is read', err)
    if os.geteuid() != 0:
        os.chmod(os.path.join(tmp, 'folder'), 0o555)
        rc, _, err = ray([slow, 'folder/x.ppm'], cwd=tmp)
        result(rc == 1 and err == "ray: cannot write 'folder/x.ppm': Permission denied\n",
               'output in a folder without write permission: refused before the render', err)
        os.chmod(os.path.join(tmp, 'folder'), 0o755)
    for name in ('slow.txt', 'file'):
        os.unlink(os.path.join(tmp, name))
    os.rmdir(os.path.join(tmp, 'folder'))


def test_extensions(tmp):
    """.png gives a PNG, .ppm, .pnm or no extension a PPM; any other extension is refused, before anything."""
    lab4 = os.path.join(ROOT, 'scenes', 'lab4.txt')
    for name, magic in (('x.png', b'\x89PNG'), ('x.PNG', b'\x89PNG'), ('x.ppm', b'P6 320'), ('x.PPM', b'P6 320'),
                        ('x.pnm', b'P6 320'), ('noext', b'P6 320'), ('.hidden', b'P6 320'),
                        ('dir.d/x', b'P6 320')):
        os.makedirs(os.path.join(tmp, 'dir.d'), exist_ok=True)
        rc, _, err = ray(['-s', lab4, name], cwd=tmp)
        path = os.path.join(tmp, name)
        ok = os.path.exists(path) and open(path, 'rb').read(len(magic)) == magic
        result(rc == 0 and ok and err == '', "output '%s': %s" % (name, 'a PNG' if b'PNG' in magic else 'a PPM'), err)
        os.unlink(path)
    os.rmdir(os.path.join(tmp, 'dir.d'))
    with open(os.path.join(tmp, 'old.jpg'), 'wb') as f:
        f.write(b'JFIF, say')
    for name in ('x.jpg', 'x.gif', 'x.ppm.bak', 'x.', 'old.jpg', 'x.pngx'):
        rc, so, err = ray(['-s', lab4, name], cwd=tmp)
        ext = name[name.rfind('.'):]
        want = ("ray: cannot write '%s': ray writes PPM (.ppm, .pnm or no extension) and PNG (.png), not '%s'\n"
                % (name, ext))
        result(rc == 1 and err == want and so == b'' and sorted(os.listdir(tmp)) == ['old.jpg'] and
               open(os.path.join(tmp, 'old.jpg'), 'rb').read() == b'JFIF, say',
               "output '%s': refused, nothing written" % name, 'status %d, %r' % (rc, err))
    os.unlink(os.path.join(tmp, 'old.jpg'))


def default_signals():
    """In a child, before ray: SIGINT and SIGTERM as a terminal's shell gives them (make test runs the suite
    in the background, where the shell ignores SIGINT, and ray leaves an ignored signal ignored)."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def pty_run(args, cwd, stdin_tty=False, stdout_tty=False, stderr_tty=False, feed=b'', ctty=False,
            on_output=None, seconds=60, stdout=None):
    """Run ray with some of its standard streams on one pseudo-terminal (with ctty: its controlling
    terminal, so that a Ctrl-C typed there is a SIGINT). feed is typed first; on_output(bytes so far,
    process, master) is called as the terminal gets output. Returns (status, terminal bytes, stderr
    bytes when not on the terminal)."""
    import fcntl
    import pty
    import select
    import termios
    import time
    master, slave = pty.openpty()
    got = b''

    def setup():
        default_signals()
        if ctty:
            os.setsid()
            fcntl.ioctl(slave, termios.TIOCSCTTY, 0)
    with tempfile.TemporaryFile() as ferr, open(os.devnull, 'rb') as null:
        p = subprocess.Popen(EMU + WRAP + [RAY] + args, cwd=cwd, stdin=slave if stdin_tty else null,
                             stdout=slave if stdout_tty else (stdout or subprocess.DEVNULL),
                             stderr=slave if stderr_tty else ferr, preexec_fn=setup)
        # The slave stays open here until ray has ended and its output is read: once
        # the last one closes, Linux may drop what the master has not read yet.
        if feed:
            os.write(master, feed)
        deadline = time.time() + seconds
        ended = None
        while True:
            ready = select.select([master], [], [], 0.02)[0]
            if ready:
                try:
                    chunk = os.read(master, 65536)
                except OSError:     # hung up
                    break
                got += chunk
                if on_output:
                    on_output(got, p, master)
            elif ended is not None and time.time() > ended + 0.3:
                break
            if ended is None and p.poll() is not None:
                ended = time.time()
            if time.time() > deadline:
                p.kill()
        p.wait()
        os.close(slave)
        os.close(master)
        ferr.seek(0)
        return p.returncode, got, ferr.read()


def test_terminal_input(tmp):
    """Plain ray on a terminal shows the usage; a scene read from a terminal is announced, and read."""
    short = ('usage: ray [-lsV] [-q floor255|round255|trunc256] [-a N] [-t N] [-I dir]\n'
             '           [-M MiB] [-A x87|double] [-k mask.pgm|mask.png]\n'
             '           [scene.txt [image.ppm|image.png]]\n'
             '       ray -p X,Y [-P] [options] [scene.txt]\n'
             "Try 'ray -h' for more.\n")
    rc, got, _ = pty_run([], tmp, stdin_tty=True, stdout_tty=True, stderr_tty=True, seconds=20)
    result(rc == 1 and got.replace(b'\r\n', b'\n').decode() == short, 'plain ray on a terminal: the usage, at once',
           'status %d, %r' % (rc, got))
    lab4 = os.path.join(ROOT, 'scenes', 'lab4.txt')
    with open(lab4, 'rb') as f:
        scene = f.read()
    want = os.path.join(tmp, 'want.ppm')
    ray(['-s', lab4, want])
    out = os.path.join(tmp, 'typed.ppm')
    with open(out, 'wb') as fout:
        # The scene typed at the terminal, then Ctrl-D at the start of a line.
        rc, got, err = pty_run(['-s'], tmp, stdin_tty=True, feed=scene + b'\x04', stdout=fout, seconds=30)
    result(rc == 0 and err == b'ray: reading the scene from standard input (end it with Ctrl-D)\n' and
           open(out, 'rb').read() == open(want, 'rb').read(),
           'ray > x.ppm with a terminal for standard input: says so, reads the scene until Ctrl-D',
           'status %d, %r' % (rc, err))
    os.unlink(out)
    os.unlink(want)


def test_signals(tmp):
    """Ctrl-C or SIGTERM while rendering or writing: no temporary file, the old picture kept, the progress line cleared."""
    import signal
    import time
    if WRAP:
        skip('signals: not under valgrind (its renders of these pictures take minutes)')
        return
    scene = os.path.join(tmp, 'sig.txt')
    with open(scene, 'w') as f:
        f.write('camera c { pixeldim 3000 2250 worlddim 8 6 viewpoint 4 3 5 }\n'
                'material m { ambient 1 0.5 0.2 diffuse 1 1 1 }\n'
                'light l { location 4 8 2 emissivity 3 3 3 }\n'
                'sphere s { material m center 4 3 -3 radius 2 }\n')
    old = b'P6 1 1 255\n\x01\x02\x03'
    for name in ('old.ppm', 'old.png'):
        with open(os.path.join(tmp, name), 'wb') as f:
            f.write(old)
    files = sorted(os.listdir(tmp))

    # Ctrl-C typed at the terminal during a long render (-a 64), once the progress line shows.
    def interrupt(got, p, master):
        if b'% done' in got and not interrupt.sent:
            interrupt.sent = True
            os.write(master, b'\x03')
    for what, opts in (('one thread', ['-t', '1']), ('two threads', ['-t', '2'])):
        interrupt.sent = False
        rc, got, _ = pty_run(['-s', '-a', '64'] + opts + [scene, 'old.ppm'], tmp, stderr_tty=True, ctty=True,
                             on_output=interrupt, seconds=120)
        lines = [l.replace(b'^C', b'') for l in got.split(b'\r') if b'% done' in l]
        tail = re.search(rb'\r( +)\r$', got)
        result(interrupt.sent and rc == -signal.SIGINT and sorted(os.listdir(tmp)) == files and
               open(os.path.join(tmp, 'old.ppm'), 'rb').read() == old and tail is not None and lines and
               len(tail.group(1)) >= max(len(l) for l in lines) + (2 if b'^C' in got else 0),
               'Ctrl-C on the terminal while rendering, %s: ray dies of SIGINT, the progress line cleared, '
               'the old picture kept' % what,
               'sent %s, status %s, files %s, terminal %r' % (interrupt.sent, rc, os.listdir(tmp), got[-300:]))
    # SIGINT and SIGTERM while the picture is written (no terminal): caught once the temporary file is there.
    # The PPM is written in some milliseconds: on a busy machine the poll
    # can miss that window, and the render then ends with the new picture;
    # such a try says nothing of the signal, and is made again (five at most).
    for sig, name in ((signal.SIGINT, 'old.png'), (signal.SIGTERM, 'old.png'), (signal.SIGINT, 'old.ppm')):
        seen = False
        for _ in range(5):
            with open(os.path.join(tmp, name), 'wb') as f:
                f.write(old)
            with open(os.devnull, 'rb') as null:
                p = subprocess.Popen(EMU + WRAP + [RAY, '-s', scene, name], cwd=tmp, stdin=null,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=default_signals)
                deadline = time.time() + 120
                while p.poll() is None and time.time() < deadline:
                    if any(n.startswith('.ray-') for n in os.listdir(tmp)):
                        seen = True
                        p.send_signal(sig)
                        break
                _, err = p.communicate()
            if seen:
                break
        result(seen and p.returncode == -sig and sorted(os.listdir(tmp)) == files and
               open(os.path.join(tmp, name), 'rb').read() == old and err == b'',
               '%s while writing %s: no temporary file left, the old picture kept' % (signal.Signals(sig).name, name),
               'temporary file seen %s, status %s, files %s, %r' % (seen, p.returncode, os.listdir(tmp), err))
    # A signal ignored by whoever started ray (nohup, a background job) stays ignored: the render goes on.
    small = os.path.join(tmp, 'small.txt')
    with open(small, 'w') as f:
        f.write('camera c { pixeldim 400 300 worlddim 8 6 viewpoint 4 3 5 }\n'
                'material m { ambient 1 0.5 0.2 }\nsphere s { material m center 4 3 -3 radius 2 }\n')

    def ignore_int():
        default_signals()
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    p = subprocess.Popen(EMU + WRAP + [RAY, '-s', '-a', '16', small, 'new.ppm'], cwd=tmp, stdin=subprocess.DEVNULL,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=ignore_int)
    time.sleep(0.2)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate()
    result(p.returncode == 0 and os.path.exists(os.path.join(tmp, 'new.ppm')) and err == b'',
           'an ignored SIGINT stays ignored: the picture is written', 'status %s, %r' % (p.returncode, err))
    for name in files:
        os.unlink(os.path.join(tmp, name))
