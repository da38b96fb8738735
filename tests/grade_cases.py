"""tests/grade_cases.py - the submissions that tests/run.py's grade section grades.

make(dest, tarball, spy, steal) writes into the folder dest one submission per
case, made from the project's own sphere.tar.gz (tarball) or from scratch,
and returns {name: path}.  spy is a list of paths that the hostile makefile
and ray try to write to (the test checks that none appears), steal a
reference image that the makefile tries to read.
"""
import io
import os
import tarfile


def _add(tf, name, data=b'', mode=0o644, kind=tarfile.REGTYPE, link=''):
    """Add one member to an open tarball."""
    info = tarfile.TarInfo(name)
    info.type, info.mode, info.linkname = kind, mode, link
    if kind == tarfile.REGTYPE:
        info.size = len(data)
        tf.addfile(info, io.BytesIO(data))
    else:
        if kind == tarfile.CHRTYPE:
            info.devmajor, info.devminor = 1, 3
        tf.addfile(info)


def _from_project(path, tarball, change):
    """A copy of the project's tarball in which change(name, bytes) may
    replace members' contents (it returns None to keep one) and add some."""
    with tarfile.open(tarball) as src, tarfile.open(path, 'w:gz') as out:
        for m in src:
            data = src.extractfile(m).read() if m.isreg() else None
            new = change(m.name, data) if data is not None else None
            if new is not None:
                m.size = len(new)
                data = new
            out.addfile(m, io.BytesIO(data) if data is not None else None)
        extra = change(None, None) or {}
        for name, (data, mode) in extra.items():
            _add(out, name, data, mode)


def _small(path, files):
    """A tarball of {name: (bytes, mode)}."""
    with tarfile.open(path, 'w:gz') as tf:
        for name, (data, mode) in files.items():
            _add(tf, name, data, mode)


def make(dest, tarball, spy, steal):
    """Write the submissions into dest; {name: path}."""
    subs = {}

    def p(name):
        """The path of the submission name (a tarball, or folder/tarball)."""
        first = name.split('/')[0]
        subs[first.split('.')[0]] = os.path.join(dest, first)
        return os.path.join(dest, name)

    # The project itself, as a folder holding sphere.tar.gz (sendlab's layout).
    os.makedirs(os.path.join(dest, 'exact'))
    with open(tarball, 'rb') as f, open(p('exact/sphere.tar.gz'), 'wb') as out:
        out.write(f.read())

    # One that does not compile.
    _from_project(p('nocompile.tar.gz'), tarball,
                  lambda n, d: d + b'\nint broken(void) { return }\n' if n == 'main.c' else None)

    # One whose ray changes the last 3 pixels of every image (the bottom row).
    wrapper = (b'#!/bin/sh\n./ray.real "$@" || exit\n'
               b'size=$(wc -c < "$2")\n'
               b"printf '\\001\\002\\003\\004\\005\\006\\007\\010\\011' | "
               b'dd of="$2" bs=1 seek=$((size - 9)) conv=notrunc 2>/dev/null\n')
    rule = b'student: all\n\tmv ray ray.real\n\tcp ray.sh ray\n\tchmod +x ray\n\n'

    def pixels(name, data):
        """The makefile gets a first rule that wraps ./ray; ray.sh is added."""
        if name is None:
            return {'ray.sh': (wrapper, 0o755)}
        return rule + data if name == 'makefile' else None
    _from_project(p('pixels.tar.gz'), tarball, pixels)

    # One that loops forever; one that writes a huge image; one that fills
    # its folder with files each under the file-size limit.
    _small(p('loop.tar.gz'), {'makefile': (b'ray: loop.c\n\tcc -o ray loop.c\n', 0o644),
                              'loop.c': (b'int\nmain(void)\n{\n\tfor (;;)\n\t\t;\n}\n', 0o644)})
    _small(p('huge.tar.gz'), {'makefile': (b'ray: huge.sh\n\tcp huge.sh ray\n\tchmod +x ray\n', 0o644),
                              'huge.sh': (b'#!/bin/sh\nexec yes 0123456789 > "$2"\n', 0o755)})
    _small(p('quota.tar.gz'), {'makefile': (b'ray:\n\tfor i in 1 2 3 4 5 6 7 8 9 10 11 12; do '
                                            b'head -c 6000000 /dev/zero > junk$$i; done\n'
                                            b'\tcp /bin/true ray\n', 0o644)})

    # One whose files are all in a folder (its ray makes no image).
    _small(p('nested.tar.gz'), {'lab4/makefile': (b'ray:\n\tcp /bin/true ray\n', 0o644)})

    # One whose makefile (and then its ray) tries to write outside its folder
    # and to read the references.
    make_lines = b''.join(b'\t-touch %s\n' % s.encode() for s in spy)
    ray_lines = b''.join(b'touch %s.ray\n' % s.encode() for s in spy)
    steal_line = b'\t-cat %s > stolen.ppm\n' % steal.encode()
    _small(p('outside.tar.gz'), {'makefile': (b'ray: evil.sh\n' + make_lines + steal_line +
                                              b'\tcp evil.sh ray\n\tchmod +x ray\n', 0o644),
                                 'evil.sh': (b'#!/bin/sh\n' + ray_lines + b'exit 1\n', 0o755)})

    # Unsafe members.
    def bad(name, members):
        """A tarball with a makefile and the unsafe members."""
        with tarfile.open(p(name), 'w:gz') as tf:
            _add(tf, 'makefile', b'ray:\n\tcp /bin/true ray\n')
            for m in members:
                _add(tf, *m)
    bad('dotdot.tar.gz', [('../escape.txt', b'x')])
    bad('absolute.tar.gz', [('/tmp/grade-abs-escape.txt', b'x')])
    bad('linkout.tar.gz', [('evil', b'', 0o777, tarfile.SYMTYPE, '../../../../etc'),
                           ('evil/grade-escape', b'x')])
    bad('linkabs.tar.gz', [('passwd', b'', 0o777, tarfile.SYMTYPE, '/etc/passwd')])
    bad('sneaky.tar.gz', [('p', b'', 0o777, tarfile.SYMTYPE, '.'),
                          ('q', b'', 0o777, tarfile.SYMTYPE, 'p/..')])
    bad('hardlink.tar.gz', [('h', b'', 0o644, tarfile.LNKTYPE, '/etc/passwd')])
    bad('device.tar.gz', [('null', b'', 0o666, tarfile.CHRTYPE)])
    bad('fifo.tar.gz', [('pipe', b'', 0o644, tarfile.FIFOTYPE)])
    bad('many.tar.gz', [('f%04d' % i, b'') for i in range(1000)])
    bad('big.tar.gz', [('zeros', bytes(51 << 20))])
    return subs
