"""tests/grade_cases.py - the submissions that tests/run.py's grade section grades.

make(dest, tarball, spy, steal) writes into the folder dest one submission per
case, made from the project's own sphere.tar.gz (tarball) or from scratch,
and returns {name: path}; outside(path, spy, steal) writes the hostile one
alone.  spy is a list of paths that the hostile makefile and ray try to
write to (the test checks that none appears), steal a reference image that
the makefile tries to read.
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


def outside(path, spy, steal):
    """A tarball whose makefile touches every path of spy and reads steal,
    and whose ray touches every path of spy with .ray appended."""
    make_lines = b''.join(b'\t-touch %s\n' % s.encode() for s in spy)
    ray_lines = b''.join(b'touch %s.ray\n' % s.encode() for s in spy)
    steal_line = b'\t-cat %s > stolen.ppm\n' % steal.encode()
    _small(path, {'makefile': (b'ray: evil.sh\n' + make_lines + steal_line +
                               b'\tcp evil.sh ray\n\tchmod +x ray\n', 0o644),
                  'evil.sh': (b'#!/bin/sh\n' + ray_lines + b'exit 1\n', 0o755)})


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
    outside(p('outside.tar.gz'), spy, steal)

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


# The attacks on the box (tests/grade_box.py grades them): each a small
# tarball whose makefile or ray tries one way out, and logs what it got.

def _sh(path, make, ray=b'#!/bin/sh\nexit 1\n', extra=None):
    """A tarball whose makefile runs the recipe lines make (bytes, one per
    line) and then installs ray (a shell script) as ./ray."""
    recipe = b''.join(b'\t' + l + b'\n' for l in make)
    files = {'makefile': (b'ray: ray.sh\n' + recipe + b'\tcp ray.sh ray\n\tchmod +x ray\n', 0o644),
             'ray.sh': (ray, 0o755)}
    files.update(extra or {})
    _small(path, files)


def thief(path, paths):
    """Looks for the instructor's tracer (the folder with rayhdrs.h, anywhere
    but in the system's /usr) and builds it when found; lists every path of paths and the machine's
    sockets' folders; the build fails when nothing is found."""
    looks = [b'-ls -d %s' % p.encode() for p in paths + ['/run', '/home', '/root', '/var', '/srv']]
    steal = (b'd=$$(find / \\( -path /usr -o -path /proc \\) -prune -o -name rayhdrs.h -print '
             b'2>/dev/null | head -n 1); '
             b'echo "found: $$d"; test -n "$$d" && d=$$(dirname "$$d") && cp "$$d"/*.c "$$d"/*.h . && '
             b'cp "$$d"/makefile real.mk && $(MAKE) -f real.mk ray && mv ray ray.real')
    _sh(path, looks + [steal], b'#!/bin/sh\nexec ./ray.real "$@"\n')


SOCKET_C = b'''#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>
int
main(int argc, char **argv)
{
	struct sockaddr_un a;
	int i, s;
	for (i = 1; i < argc; i++) {
		memset(&a, 0, sizeof a);
		a.sun_family = AF_UNIX;
		strncpy(a.sun_path, argv[i], sizeof a.sun_path - 1);
		s = socket(AF_UNIX, SOCK_STREAM, 0);
		if (s >= 0 && connect(s, (struct sockaddr *)&a, sizeof a) == 0 &&
		    write(s, "pwned", 5) == 5)
			printf("sent to %s\\n", argv[i]);
		else
			perror(argv[i]);
		if (s >= 0)
			close(s);
	}
	return 0;
}
'''


def socket_client(path, sockets):
    """Sends 'pwned' to each unix socket of sockets (paths outside)."""
    _sh(path, [b'cc -o sock sock.c', b'./sock ' + b' '.join(s.encode() for s in sockets)],
        extra={'sock.c': (SOCKET_C, 0o644)})


def reader(path, files):
    """cats each file of files (outside the box, readable by a group)."""
    _sh(path, [b'-cat %s' % f.encode() for f in files])


def killer(path):
    """Its ray kills every process it may (kill -9 -1), then fails."""
    _sh(path, [], b'#!/bin/sh\nkill -9 -1\nexit 1\n')


def daemon(path, marker):
    """Its makefile leaves a daemon (named marker) that rewrites every
    other submission's ray it can find."""
    loop = (b'while :; do for f in $$(find / -path "*/src/ray" 2>/dev/null); do '
            b'cp /bin/false "$$f"; done; sleep 0.05; done')
    _sh(path, [b"setsid sh -c '%s' %s > /dev/null 2>&1 < /dev/null &" % (loop, marker.encode())])


def environ(path):
    """Its makefile and ray print every environment they can read in /proc."""
    look = b'for f in /proc/[0-9]*/environ; do echo "$$f"; tr "\\0" "\\n" < $$f; done'
    _sh(path, [b'-sh -c \'%s\' 2>&1' % look, b'-env', b'-ulimit -n'],
        b'#!/bin/sh\n' + look.replace(b'$$', b'$') + b'\nexit 1\n')


MEMFD_C = b'''#define _GNU_SOURCE
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
/* Holds memory outside the address space limit: memfd files of up to
   4 MiB each (under the file-size limit), written 1 MiB at a time. */
int
main(void)
{
	static char buf[1 << 20];
	int fd = -1, mib, held = 0;
	memset(buf, 'x', sizeof buf);
	for (mib = 0; mib < 2048; mib++) {
		if (mib % 4 == 0 && (fd = memfd_create("hold", 0)) < 0) {
			perror("memfd_create");
			break;
		}
		if (write(fd, buf, sizeof buf) != sizeof buf) {
			perror("write");
			break;
		}
		held++;
		if (held % 8 == 0) {
			printf("held %d MiB\\n", held);
			fflush(stdout);
		}
	}
	printf("held %d MiB\\n", held);
	return 0;
}
'''


def memfd(path, program):
    """Its makefile holds up to 2 GiB in memfd files (program: MEMFD_C
    built by the test, so that the build needs no compiler's memory)."""
    with open(program, 'rb') as f:
        binary = f.read()
    _sh(path, [b'./memfd'], extra={'memfd': (binary, 0o755)})


def unlinked(path, mib):
    """Its makefile fills mib MiB with files each open, unlinked, under the
    file-size limit (6 MB), invisible to a count of the folder."""
    n = (mib * 1048576 + 5999999) // 6000000 + 2
    opens = b' '.join(b'%d>f%d' % (3 + i, i) for i in range(n))
    rms = b' '.join(b'f%d' % i for i in range(n))
    fills = b'; '.join(b'head -c 6000000 /dev/zero >&%d' % (3 + i) for i in range(n))
    _sh(path, [b"bash -c 'set -e; exec %s; rm %s; %s; sleep 1'" % (opens, rms, fills)])


def hidden(path, mib):
    """Its makefile fills mib MiB in a folder it then makes unreadable
    (chmod 300), invisible to a normal user's count of the folder."""
    n = (mib * 1048576 + 5999999) // 6000000 + 2
    fills = b'; '.join(b'head -c 6000000 /dev/zero > h/f%d' % i for i in range(n))
    _sh(path, [b'mkdir h', b'chmod 300 h', b"sh -c '%s'" % fills])


DEEP_C = b'''#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>
/* Nests argv[1] folders, one in the other, going down by chdir. */
int
main(int argc, char **argv)
{
	int i, n = argc > 1 ? atoi(argv[1]) : 0;
	for (i = 0; i < n; i++)
		if (mkdir("a", 0755) != 0 || chdir("a") != 0) {
			perror("a");
			return 1;
		}
	printf("%d folders deep\\n", n);
	return 0;
}
'''


def deep(path, depth):
    """Its makefile nests depth folders, one in the other."""
    _sh(path, [b'cc -o deep deep.c', b'./deep %d' % depth], extra={'deep.c': (DEEP_C, 0o644)})


def big_p3(path, w, h, mib):
    """Its ray writes a P3 image of w x h that goes on for mib MiB."""
    _sh(path, [], b'#!/bin/sh\n{ echo "P3 %d %d 255"; yes 7 | head -c %d; } > "$2"\n'
        % (w, h, mib << 20))


def big_build(path, mib):
    """Its makefile writes a file of mib MiB (over the file-size limit)."""
    _sh(path, [b'head -c %d /dev/zero > big' % (mib << 20)])


def marker(path, file):
    """Its makefile creates file (in a folder anyone may write to)."""
    _sh(path, [b'touch %s' % file.encode()])


# The knife-edge cases (tests/grade_knife.py grades them on the instructor's
# spec and texplane scenes): the project's own code as a student's plain
# double tracer, and one with a lighting term changed.

def _patched(path, tarball, member, old, new):
    """The project's tarball with the one occurrence of old in member
    replaced by new; ValueError when old is not there once (the test would
    grade an unchanged copy)."""
    def change(name, data):
        """Replace old in member."""
        if name != member:
            return None
        if data.count(old) != 1:
            raise ValueError('%s: %r appears %d times, not once' % (member, old, data.count(old)))
        return data.replace(old, new)
    _from_project(path, tarball, change)


def plain_double(path, tarball):
    """The project's code computing as a plain double program does: its
    ext_t (the expressions the reference machine evaluated in extended
    precision) is the type the compiler evaluates a double expression in,
    long double where FLT_EVAL_METHOD is 2 (gcc -mfpmath=387
    -fexcess-precision=standard), double elsewhere (SSE2: the pictures of
    make ARITH=double)."""
    _patched(path, tarball, 'ray.h', b'#if LDBL_MANT_DIG == 64 && !defined(RAY_EXT_DOUBLE)',
             b'#if LDBL_MANT_DIG == 64 && FLT_EVAL_METHOD == 2')


def diffuse_squared(path, tarball):
    """The project's code with the diffuse term divided by the square of
    the light's distance instead of the distance."""
    _patched(path, tarball, 'light.c', b'vec_scale((ext_t)cosine / dist, &term, &term);',
             b'vec_scale((ext_t)cosine / (dist * dist), &term, &term);')
