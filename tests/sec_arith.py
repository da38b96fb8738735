"""tests/sec_arith.py - the reference arithmetic written in the code (tests/arith.py),
and a double build for another machine against the native double build."""
import os
import shutil
import subprocess
import tempfile
import types

import arith
from harness import ARITH, DOUBLE_BUILD, EMU, RAY, REFS, ROOT, result, scene_args, skip


def test_arith():
    """The extended operations of gcc's x87 build are the ext_t ones, and the
    pictures are those of gcc's x87 build (RAY_X87_BUILD, build/387)."""
    t = types.SimpleNamespace(result=result, skip=skip, scene_args=scene_args, refs=REFS, ray_path=RAY)
    arith.run_sites(t)
    if ARITH != 'x87':
        skip('arith pictures: this build computes in double')
        return
    arith.run_pictures(t, os.path.join(ROOT, os.environ.get('RAY_X87_BUILD', 'build/387')),
                       int(os.environ.get('ARITH_EVERY', '1')))


def render(cmd, scene, cwd, out):
    """Render scene with the command cmd (a list) into out; (status, picture bytes, stderr text)."""
    p = subprocess.run(cmd + [scene, out], cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    data = b''
    if p.returncode == 0:
        with open(out, 'rb') as f:
            data = f.read()
    return p.returncode, data, p.stderr.decode(errors='replace')


def differing_pixels(a, b):
    """How many pixels of two PPM pictures of one size differ (None if they cannot be compared)."""
    from pnm import parse_ppm
    try:
        wa, ha, pa = parse_ppm(a)
        wb, hb, pb = parse_ppm(b)
    except ValueError:
        return None
    if (wa, ha) != (wb, hb):
        return None
    return sum(pa[i:i + 3] != pb[i:i + 3] for i in range(0, len(pa), 3))


def same_as_double(what, args, scene, cwd, tmp):
    """One scene rendered by the build under test and by the native double
    build: byte for byte the same picture.  Returns the picture, or None."""
    ours = render(EMU + [RAY, '-s'] + args, scene, cwd, os.path.join(tmp, 'ours.ppm'))
    theirs = render([os.path.join(DOUBLE_BUILD, 'ray'), '-s'] + args, scene, cwd, os.path.join(tmp, 'double.ppm'))
    same = ours[0] == 0 and ours == theirs
    detail = ''
    if not same:
        n = differing_pixels(ours[1], theirs[1])
        detail = 'status %d and %d; %s%s' % (ours[0], theirs[0], '%s pixels differ; ' % n if ours[1] != theirs[1]
                                             else '', ours[2] + theirs[2])
    result(same, 'double %s: the picture of the double build %s' % (what, DOUBLE_BUILD), detail)
    return ours[1] if same else None


def test_double():
    """A build in double arithmetic (make test-arm: aarch64 under qemu)
    against the native double build (RAY_DOUBLE_BUILD, build/double): IEEE
    double without contraction rounds alike on every machine, so the
    pictures are the same bytes on every instructor scene (as refcheck
    renders them) and on random scenes of tests/gen_scenes.py (every
    ARITH_EVERY-th).  The instructor pictures' differences from the
    references are printed: those of the double arithmetic."""
    if not DOUBLE_BUILD or not os.path.isfile(os.path.join(DOUBLE_BUILD, 'ray')):
        result(False, 'double: RAY_DOUBLE_BUILD names a build with a ray (make test-arm sets it)',
               'RAY_DOUBLE_BUILD=%r' % os.environ.get('RAY_DOUBLE_BUILD'))
        return
    if ARITH != 'double':
        skip('double: this build computes in x87, not in double')
        return
    import gen_scenes
    import refcheck
    with tempfile.TemporaryDirectory() as tmp:
        if os.path.isdir(REFS):
            includes = []
            for dirpath, dirs, _ in os.walk(REFS):
                dirs.sort()
                includes += ['-I', os.path.join(dirpath, 'images')] if 'images' in dirs else []
            exact, off = 0, []
            for image, scene, samples in refcheck.jobs(REFS):
                rel = os.path.relpath(image, REFS)
                pic = same_as_double('instructor ' + rel, ['-a', str(samples)] + includes, scene,
                                     os.path.dirname(image), tmp)
                if pic is None:
                    continue
                with open(image, 'rb') as f:
                    n = differing_pixels(pic, f.read())
                if n == 0:
                    exact += 1
                else:
                    off.append('%s %s' % (rel, n))
            print('double: the instructor pictures, %d exact; differing pixels: %s'
                  % (exact, ', '.join(off) or 'none'))
        else:
            skip('double: the instructor scenes: no %s' % REFS)
        shutil.copy(os.path.join(ROOT, 'scenes', 'textures', 'checker.ppm'), tmp)
        for seed in range(1, 301, int(os.environ.get('ARITH_EVERY', '1'))):
            path = os.path.join(tmp, 'random%d.txt' % seed)
            with open(path, 'w') as f:
                f.write(gen_scenes.scene(seed))
            same_as_double('tests/gen_scenes.py %d' % seed, [], path, tmp, tmp)
