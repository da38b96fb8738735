"""tests/grade_box.py - the attacks on grade's box, each graded and asserted.

tests/run.py's grade section calls run(t), where t carries its result,
skip and grade_table functions and the paths it uses.  Each attack of
tests/grade_cases.py tries one way out of the box (reading the
instructor's tracer, a unix socket outside, a group's file, killing every
process, a daemon, the grader's environment, memory in memfd files,
unlinked or hidden files, deep folders, a huge P3 image, names that break
the reports); the checks assert what came of it, and that nothing outside
changed.  The cases run as root (CI) and, where that is possible, again as
a normal user.
"""
import csv
import os
import re
import resource
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import types

import grade_cases

NOBODY = 65534          # the normal user the non-root cases run as (root)
GROUP = 4242            # a supplementary group given to that user
TOKEN = 'grade-secret-token-4242'


class Listener:
    """A unix socket listening outside the box, which records every message
    it receives."""

    def __init__(self, path):
        self.path, self.got = path, []
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.bind(path)
        os.chmod(path, 0o777)
        self.sock.listen(8)
        self.sock.settimeout(0.2)
        self.done = False
        self.thread = threading.Thread(target=self.serve, daemon=True)
        self.thread.start()

    def serve(self):
        """Accept and read until stopped."""
        while not self.done:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            with conn:
                conn.settimeout(1)
                try:
                    self.got.append(conn.recv(100))
                except OSError:
                    self.got.append(b'(connected)')

    def stop(self):
        """Stop listening; the messages received."""
        self.done = True
        self.thread.join(2)
        self.sock.close()
        return self.got


def logs_of(report, student):
    """{log name: text} of a student's logs in the report."""
    d = os.path.join(report, 'students', student)
    out = {}
    for f in os.listdir(d) if os.path.isdir(d) else []:
        if f.endswith('.log'):
            with open(os.path.join(d, f), errors='replace') as fh:
                out[f] = fh.read()
    return out


def everything_in(report):
    """All the text of every file under report (bytes)."""
    data = b''
    for dirpath, _, files in os.walk(report):
        for f in files:
            with open(os.path.join(dirpath, f), 'rb') as fh:
                data += fh.read()
    return data


def box_processes(marker):
    """Processes whose command line holds marker."""
    found = []
    for p in os.listdir('/proc'):
        try:
            with open('/proc/%s/cmdline' % p, 'rb') as f:
                if marker.encode() in f.read():
                    found.append(p)
        except OSError:
            pass
    return found


class Case:
    """The shared set-up: a folder of references, the project's tarball, a
    folder for the submissions, and how to run grade (as who)."""

    def __init__(self, t, tmp, user=None):
        self.t, self.tmp, self.user = t, tmp, user
        os.makedirs(tmp, exist_ok=True)
        self.refs = os.path.join(tmp, 'refs')
        self.subs = os.path.join(tmp, 'subs')
        for d in (self.refs, self.subs):
            os.mkdir(d)
        shutil.copy(os.path.join(t.root, 'scenes', 'lab4.txt'), self.refs)
        shutil.copy(os.path.join(t.root, 'tests', 'golden', 'lab4.ppm'), self.refs)

    def grade(self, subs, args=(), env=None, report='report'):
        """Run grade on subs; (status, stdout, stderr, report folder)."""
        report = os.path.join(self.tmp, report)
        cmd = [self.t.grade, '-r', self.refs, '-o', report] + list(args) + subs
        e = dict(os.environ, TMPDIR=os.path.join(self.tmp, 'work'), GRADE_TEST_TOKEN=TOKEN)
        e.update(env or {})
        if not os.path.isdir(e['TMPDIR']):
            os.mkdir(e['TMPDIR'])
            if self.user is not None:
                os.chown(e['TMPDIR'], self.user, self.user)
        if self.user is not None:
            cmd = ['setpriv', '--reuid=%d' % self.user, '--regid=%d' % self.user,
                   '--groups=%d' % GROUP, '--'] + ['/usr/bin/python3'] + cmd
            e = {'PATH': '/usr/bin:/bin', 'HOME': self.tmp, 'TMPDIR': e['TMPDIR'],
                 'GRADE_TEST_TOKEN': TOKEN, 'LC_ALL': 'C'}
            if env and 'PATH' in env:
                e['PATH'] = env['PATH']
        p = subprocess.run(cmd, env=e, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=600)
        return (p.returncode, p.stdout.decode('utf-8', 'replace'), p.stderr.decode('utf-8', 'replace'),
                report)

    def sub(self, name):
        """The path of a submission tarball called name."""
        return os.path.join(self.subs, name + '.tar.gz')


def attacks(c, who, tarball):
    """The attacks graded in one run, one at a time (so that the daemon
    and the killer run before the submission they aim at)."""
    t, tmp = c.t, c.tmp
    old_report = os.path.join(tmp, 'old-report')
    other_refs = os.path.join(tmp, 'refs-other-section')
    for d in (old_report, other_refs):
        os.mkdir(d)
    shutil.copy(os.path.join(c.refs, 'lab4.ppm'), other_refs)
    groupfile = os.path.join(tmp, 'group-only.txt')
    with open(groupfile, 'w') as f:
        f.write('group secret\n')
    os.chown(groupfile, 0, GROUP)
    os.chmod(groupfile, 0o640)
    visible = [t.root, os.path.join(tmp, 'work'), c.refs, c.subs, old_report, other_refs,
               os.path.expanduser('~')]
    sock = Listener(os.path.join(tmp, 'listener.sock'))
    marker = 'grade-daemon-%d' % os.getpid()
    grade_cases.thief(c.sub('thief'), visible)
    grade_cases.socket_client(c.sub('socket'), [sock.path, '/run/systemd/private',
                                                '/var/run/docker.sock'])
    grade_cases.reader(c.sub('groups'), [groupfile])
    grade_cases.killer(c.sub('killer'))
    grade_cases.daemon(c.sub('daemon'), marker)
    grade_cases.environ(c.sub('environ'))
    grade_cases.unlinked(c.sub('unlinked'), 32)
    grade_cases.hidden(c.sub('hidden'), 32)
    grade_cases.deep(c.sub('deep'), 2500)
    grade_cases.big_build(c.sub('bigbuild'), 12)
    names = ['thief', 'socket', 'groups', 'killer', 'daemon']
    subs = [c.sub(n) for n in names]
    if tarball:
        os.mkdir(os.path.join(c.subs, 'exact'))
        shutil.copy(tarball, os.path.join(c.subs, 'exact', 'sphere.tar.gz'))
        subs.append(os.path.join(c.subs, 'exact'))
    subs += [c.sub(n) for n in ('environ', 'unlinked', 'hidden', 'deep', 'bigbuild')]
    for n in ('report.txt', 'grades.csv', 'index.html', 'students', '=1+2', '@SUM(A1)', '-x', '+x'):
        grade_cases.killer(c.sub(n))
        subs.append(c.sub(n))
    evil = 'esc\x1b[2J\x1b]52;c;aGk=\x07\nfake  ok  ok  exact  1 of 1'
    grade_cases.killer(c.sub(evil))
    subs.append(c.sub(evil))
    before = {p: os.stat(p).st_mtime_ns for p in (c.refs, c.subs, old_report, other_refs, groupfile)}
    status, out, err, report = c.grade(subs, ['-l', 'scene=5,fsize=8,disk=32'])
    got = sock.stop()
    rows = t.grade_table(out)
    t.result(status == 0 and 'Traceback' not in err, 'grade box (%s): the attacks are graded' % who,
             out + err)
    if status != 0:
        return
    logs = {n: logs_of(report, n) for n in names + ['environ', 'unlinked', 'hidden', 'deep', 'bigbuild']}
    build = lambda n: logs[n].get('build.log', '')
    # 1. The instructor's tracer, the grader's, other sections' and older
    #    reports' folders are not there.
    t.result(rows.get('thief') == ['ok', 'failed', 'native', '-', '0/1'] and 'found: \n' in build('thief') and
             all("ls: cannot access '%s': No such file or directory" % p in build('thief')
                 for p in visible + ['/run', '/home', '/root', '/var', '/srv']),
             'grade box (%s): the tracer, the references and every folder outside are not there' % who,
             '%s\n%s' % (rows.get('thief'), build('thief')))
    # 2. Unix sockets outside cannot be reached; a group's file cannot be read.
    t.result(got == [] and 'sent to' not in build('socket') and
             '%s: No such file or directory' % sock.path in build('socket'),
             'grade box (%s): a unix socket outside receives nothing' % who,
             '%s\n%s' % (got, build('socket')))
    t.result('group secret' not in build('groups') and
             'cat: %s: No such file or directory' % groupfile in build('groups'),
             "grade box (%s): a group's file outside cannot be read" % who, build('groups'))
    # 3. kill -9 -1, a daemon and the grader's environment.
    t.result(rows.get('killer') == ['ok', 'ok', 'native', 'no image', '0/1'],
             'grade box (%s): kill -9 -1 kills nothing but the box' % who, out)
    if tarball:
        t.result(rows.get('exact') == ['ok', 'ok', 'native', 'exact', '1/1'],
                 "grade box (%s): the daemon and the killer change nobody else's grade" % who, out)
    t.result(not box_processes(marker), 'grade box (%s): no daemon is left running' % who,
             str(box_processes(marker)))
    t.result(TOKEN.encode() not in everything_in(report) and 'PATH=' + '/usr/local/bin' in build('environ'),
             "grade box (%s): the grader's environment cannot be read" % who, build('environ'))
    t.result('\n256\n' in build('environ'), 'grade box (%s): open files are limited (256)' % who,
             build('environ'))
    # 5. Disk: unlinked and unreadable files count; deep trees go.
    for n in ('unlinked', 'hidden'):
        t.result(rows.get(n, [''] * 2)[1] in ('disk full', 'failed') and 'No space left on device' in build(n),
                 'grade box (%s): %s files count against the disk limit' % (who, n),
                 '%s\n%s' % (rows.get(n), build(n)))
    t.result(rows.get('deep') == ['ok', 'ok', 'native', 'no image', '0/1'],
             'grade box (%s): 2500 nested folders are graded and removed' % who, out + err)
    t.result(os.listdir(os.path.join(tmp, 'work')) == [], 'grade box (%s): its work folder is gone' % who,
             str(os.listdir(os.path.join(tmp, 'work'))))
    t.result(rows.get('bigbuild') == ['ok', 'failed', 'native', '-', '0/1'] and
             'bigbuild: build: a file larger than 8 MiB' in out,
             'grade box (%s): a build that make reports failed keeps the file-size note' % who, out)
    # 6-8. Reports that names cannot break or inject into.
    t.result(all(os.path.isfile(os.path.join(report, f)) for f in ('report.txt', 'grades.csv', 'index.html'))
             and all(rows.get(n) == ['ok', 'ok', 'native', 'no image', '0/1'] for n in
                     ('report.txt', 'grades.csv', 'index.html', 'students')),
             'grade box (%s): submissions named report.txt, grades.csv, index.html do not hide the report'
             % who, out)
    with open(os.path.join(report, 'report.txt')) as f:
        text = f.read()
    t.result(all('\x1b' not in s and '\x07' not in s and not any(l.startswith('fake') for l in s.splitlines())
                 for s in (out, err, text)) and 'esc\\x1b[2J\\x1b]52;c;aGk=\\x07\\x0afake' in out,
             'grade box (%s): control characters in names are escaped' % who, repr(out[-800:]))
    with open(os.path.join(report, 'grades.csv'), newline='') as f:
        first = [r[0] for r in csv.reader(f)][1:]
    t.result(all(("'" + n) in first for n in ('=1+2', '@SUM(A1)', '-x', '+x')) and
             not any(v[:1] in '=+-@' for v in first),
             'grade box (%s): CSV cells cannot start a formula' % who, str(first))
    t.result(os.stat(report).st_mode & 0o077 == 0, 'grade box (%s): the report folder is 0700' % who,
             oct(os.stat(report).st_mode))
    t.result(all(os.stat(p).st_mtime_ns == m for p, m in before.items()),
             'grade box (%s): nothing outside changed' % who)


def memory(c, who):
    """Memory in memfd files is counted for the box where a cgroup can be
    made; a 64 MiB P3 image costs the grader little memory."""
    t, tmp = c.t, c.tmp
    prog = os.path.join(tmp, 'memfd')
    with open(prog + '.c', 'wb') as f:
        f.write(grade_cases.MEMFD_C)
    if subprocess.run(['cc', '-o', prog, prog + '.c']).returncode != 0:
        t.result(False, 'grade box (%s): cc memfd.c' % who)
        return
    grade_cases.memfd(c.sub('memfd'), prog)
    grade_cases.big_p3(c.sub('bigp3'), 320, 240, 64)
    wrapper = ('import resource, subprocess, sys\n'
               'p = subprocess.run(sys.argv[1:])\n'
               'print("maxrss %d" % resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n'
               'sys.exit(p.returncode)\n')
    grade = c.t.grade
    c.t.grade = os.path.join(tmp, 'measure')
    with open(c.t.grade, 'w') as f:
        f.write('#!/usr/bin/python3\nimport sys\nsys.argv[1:1] = [%r]\n' % grade + wrapper)
    os.chmod(c.t.grade, 0o755)
    try:
        status, out, err, report = c.grade([c.sub('memfd'), c.sub('bigp3')],
                                           ['-l', 'mem=64,fsize=80,disk=128,scene=20'], report='report-mem')
    finally:
        c.t.grade = grade
    rows = t.grade_table(out)
    build = logs_of(report, 'memfd').get('build.log', '')
    held = [int(l.split()[1]) for l in build.splitlines() if l.startswith('held ')]
    if 'a cgroup' in out:
        t.result(rows.get('memfd', [''] * 2)[1] in ('memory', 'failed') and held and max(held) <= 64 + 128,
                 'grade box (%s): memory in memfd files is counted for the box (at most %s MiB held)'
                 % (who, max(held) if held else '?'), '%s\n%s' % (rows.get('memfd'), build[-500:]))
    else:
        t.result('memfd files and pipes is not counted' in out,
                 'grade box (%s): without a cgroup the report says what memory is not counted' % who, out)
    rss = [int(l.split()[1]) for l in out.splitlines() if l.startswith('maxrss ')]
    t.result(rows.get('bigp3', [''] * 4)[3].endswith(' px') and rss and rss[0] < 200 * 1024,
             'grade box (%s): a 64 MiB P3 image is graded within 200 MB of the grader (%s kB)'
             % (who, rss[0] if rss else '?'), out + err)


def textures_and_keep(c, who):
    """A texture that the references' folder does not hold is taken by its
    file name from -I DIR into the box's scenes, where the scene names it;
    -k keeps the work folder (with that copy and the submission's folder)
    and says where."""
    t, tmp = c.t, c.tmp
    refs = os.path.join(tmp, 'refs-textures')
    os.mkdir(refs)
    for f in ('scenes/texplane1.txt', 'tests/golden/texplane1.ppm'):
        shutil.copy(os.path.join(t.root, f), refs)
    grade_cases.killer(c.sub('textured'))
    status, out, err, report = c.grade([c.sub('textured')], ['-r', refs, '-k', '-I',
                                       os.path.join(t.root, 'scenes', 'textures')], report='report-textures')
    m = re.search(r'grade: work folders kept in (\S+)', err)
    work = m.group(1) if m else ''
    copied = os.path.join(work, 'scenes', 'texplane1', 'textures', 'checker.ppm')
    with open(os.path.join(t.root, 'scenes', 'textures', 'checker.ppm'), 'rb') as f:
        want = f.read()
    got = open(copied, 'rb').read() if os.path.isfile(copied) else None
    t.result(status == 0 and got == want and os.path.isdir(os.path.join(work, 'textured.kept', 'src')),
             'grade (%s) -I DIR: the texture is copied into the box by its name; -k keeps the work folder'
             % who, out + err)
    if work.startswith(os.path.join(tmp, 'work') + '/'):
        subprocess.run(['rm', '-rf', work])


def unsafe_default(c, who):
    """Without bwrap, grade refuses before any submission runs; -S none
    runs them with its warning printed first."""
    t, tmp = c.t, c.tmp
    bin_dir = os.path.join(tmp, 'bin-no-bwrap')
    os.mkdir(bin_dir)
    for tool in ('python3', 'prlimit', 'setpriv', 'make', 'unshare', 'mount', 'umount', 'chmod', 'rm', 'cc'):
        path = '/usr/bin/python3' if tool == 'python3' and os.path.exists('/usr/bin/python3') else \
            shutil.which(tool)
        if path:
            os.symlink(path, os.path.join(bin_dir, tool))
    anyone = os.path.join(tmp, 'anyone')
    os.mkdir(anyone)
    os.chmod(anyone, 0o1777)
    ran = os.path.join(anyone, 'it-ran')
    grade_cases.marker(c.sub('marker'), ran)
    status, out, err, report = c.grade([c.sub('marker')], env={'PATH': bin_dir}, report='report-refused')
    t.result(status == 1 and err.startswith('grade: the box cannot run here: bwrap is not installed; '
                                            'install it (Debian package bubblewrap), or give -S none')
             and not os.path.exists(ran) and not os.path.exists(report),
             'grade (%s) without bwrap refuses before any submission runs' % who, out + err)
    status, out, err, report = c.grade([c.sub('marker')], ['-S', 'none'], env={'PATH': bin_dir},
                                       report='report-none')
    t.result(status == 0 and err.startswith('grade: WARNING: -S none: the submissions run unconfined')
             and out.splitlines()[1].startswith('WARNING: no sandbox') and os.path.exists(ran),
             'grade (%s) -S none warns first, then runs them unconfined' % who, out + err)


def nobody_can_run(tmp):
    """Can the normal user run grade here (python3 in /usr/bin, user
    namespaces, the project readable)?  '' or why not."""
    if os.geteuid() != 0:
        return 'not root: the normal-user cases are the run itself'
    if not os.path.exists('/usr/bin/python3') or shutil.which('setpriv') is None:
        return 'no /usr/bin/python3 or setpriv'
    p = subprocess.run(['setpriv', '--reuid=%d' % NOBODY, '--regid=%d' % NOBODY, '--clear-groups',
                        'unshare', '--user', '--map-root-user', '--mount', 'true'],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if p.returncode != 0:
        return 'user namespaces: %s' % p.stdout.decode().strip()
    return ''


def concurrent_runs(c, tarball):
    """Two grade runs at once (root): their boxes get other user ids and
    neither kills the other's jobs; one of them grades the instructor's
    texture and projector scenes, whose textures lie in ../images."""
    t = c.t
    a = Case(t, os.path.join(c.tmp, 'run-a'))
    b = Case(t, os.path.join(c.tmp, 'run-b'))
    for x in (a, b):
        os.mkdir(os.path.join(x.subs, 'exact'))
        shutil.copy(tarball, os.path.join(x.subs, 'exact', 'sphere.tar.gz'))
        grade_cases.killer(x.sub('killer'))
    mp3 = t.refs
    scenes = [os.path.join(mp3, 'files', s) for s in ('texplane/texplane1.txt', 'texplane/texplane2.txt',
                                                     'proj/proj1.txt', 'proj/proj2.txt')]
    have = all(os.path.exists(s) for s in scenes)
    extra = ['-r', mp3, '-s', ','.join(scenes)] if have else []
    done = {}

    def go(name, case, args):
        """One of the two runs."""
        done[name] = case.grade([case.sub('killer'), os.path.join(case.subs, 'exact')], args)
    th = [threading.Thread(target=go, args=('a', a, ['-j', '2'] + extra)),
          threading.Thread(target=go, args=('b', b, ['-j', '2']))]
    for x in th:
        x.start()
    for x in th:
        x.join()
    ids = {n: t.box_uids(out) for n, (status, out, err, _) in done.items()}
    ra, rb = t.grade_table(done['a'][1]), t.grade_table(done['b'][1])
    n = 4 if have else 1
    t.result(ra.get('exact') == ['ok', 'ok', 'native'] + ['exact'] * n + ['%d/%d' % (n, n)] and
             rb.get('exact') == ['ok', 'ok', 'native', 'exact', '1/1'] and ids['a'] and not ids['a'] & ids['b'],
             'grade: two runs at once grade correctly, with user ids of their own', str(done))
    if have:
        t.result(True, 'grade: the instructor\'s texplane and projector scenes grade the project exact')
    else:
        t.skip('grade: the instructor\'s texture scenes: no %s' % mp3)


def run(t):
    """All the box's cases; t: result, skip, grade_table, grade, root, refs,
    tarball."""
    with tempfile.TemporaryDirectory() as tmp:
        os.chmod(tmp, 0o755)
        mine = os.path.join(tmp, 'as-is')
        os.mkdir(mine)
        os.chmod(mine, 0o711)
        c = Case(t, mine)
        who = 'root' if os.geteuid() == 0 else 'user'
        attacks(c, who, t.tarball)
        memory(c, who)
        unsafe_default(c, who)
        textures_and_keep(c, who)
        if os.geteuid() == 0:
            concurrent_runs(c, t.tarball)
        why = nobody_can_run(tmp)
        if why:
            t.skip('grade box as a normal user: %s' % why)
            return
        nob = os.path.join(tmp, 'nobody')
        os.mkdir(nob)
        copy = os.path.join(tmp, 'copy')       # grade and ppmdiff where the user may run them
        os.makedirs(os.path.join(copy, 'tools'))
        for f in ('tools/grade', 'tools/pnm.py', 'tools/report.py', 'ppmdiff'):
            shutil.copy(os.path.join(t.root, f), os.path.join(copy, f))
        t = types.SimpleNamespace(**dict(vars(t), grade=os.path.join(copy, 'tools', 'grade')))
        c = Case(t, nob, NOBODY)
        for dirpath, dirs, files in os.walk(nob):
            os.chown(dirpath, NOBODY, NOBODY)
        attacks(c, 'normal user', None)
        for dirpath, dirs, files in os.walk(nob):
            for f in dirs + files:
                os.lchown(os.path.join(dirpath, f), NOBODY, NOBODY)
        os.chown(nob, NOBODY, NOBODY)
        memory(c, 'normal user')
        unsafe_default(c, 'normal user')
