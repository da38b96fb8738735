"""tests/sec_cli.py - the command line: usage, standard input and output, missing files,
write errors, outputs that are inputs, a terminal, a full disk, no memory.
"""
import os
import shutil
import subprocess
import tempfile

from harness import ROOT, RAY, WRAP, ARITH, OTHER_BUILD, result, skip, ray, ppmdiff, snapshot, on_terminal, tmpfs, read_only_output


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
    p = subprocess.run([RAY, '-s', scene, out], preexec_fn=limit, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    result(p.returncode == 1 and p.stderr == b'ray: out of memory for the image\n' and not os.path.exists(out),
           'out of memory for the image', p.stderr.decode())
    os.unlink(scene)
