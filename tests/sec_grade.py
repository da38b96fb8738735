"""tests/sec_grade.py - the grader on made-up submissions: exact, broken, hostile, unsafe.
The functions are those of the grader's author, moved here as they were.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import types

from harness import ARITH, REFS, ROOT, WRAP, browser_check, result, skip
from sec_png import png_decode
from sec_refcheck import check_page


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


def box_uids(out):
    """The user ids that grade's header says its boxes ran as (root)."""
    line = next((l for l in out.splitlines() if l.startswith('sandbox:')), '')
    if 'as user ids ' not in line:
        return set()
    return {int(w.strip(',')) for w in line.split('as user ids ')[1].split(' (')[0].split()}


def stray_processes(uids):
    """Processes (not zombies) still running as one of uids."""
    found = []
    for p in os.listdir('/proc'):
        try:
            if p.isdigit() and os.stat('/proc/' + p).st_uid in uids:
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
        result(p.returncode == 0 and grade_table(out) == {'outside': ['ok', 'ok', 'native', 'no image', '0/1']},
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
    grade = os.path.join(ROOT, "tools", "grade")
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
        want = {'exact': ['ok', 'ok', 'native'] + ['exact'] * 2 + ['2/2'],
                'nocompile': ['ok', 'failed', 'native'] + ['-'] * 2 + ['0/2'],
                'pixels': ['ok', 'ok', 'native'] + ['3 px'] * 2 + ['0/2'],
                'loop': ['ok', 'ok', 'native'] + ['time-out'] * 2 + ['0/2'],
                'huge': ['ok', 'ok', 'native'] + ['too big'] * 2 + ['0/2'],
                'quota': ['ok', 'disk full', 'native'] + ['-'] * 2 + ['0/2'],
                'outside': ['ok', 'ok', 'native'] + ['no image'] * 2 + ['0/2'],
                'nested': ['ok', 'ok', 'native'] + ['no image'] * 2 + ['0/2']}
        why = {'dotdot': "'..' in ../escape.txt", 'absolute': 'absolute path /tmp/grade-abs-escape.txt',
               'linkout': 'link evil -> ../../../../etc points outside',
               'linkabs': 'link passwd -> /etc/passwd points outside',
               'sneaky': 'link q -> p/.. points outside',
               'hardlink': 'hard link h -> /etc/passwd points outside', 'device': 'device null',
               'fifo': 'FIFO pipe', 'many': 'more than 1000 members', 'big': 'more than 50 MiB unpacked'}
        for name in why:
            want[name] = ['refused'] + ['-'] * 4 + ['0/2']
        for name in subs:
            result(rows.get(name) == want[name], 'grade: %s is graded %s' % (name, ' '.join(want[name])),
                   'got %s\n%s' % (rows.get(name), out))
            if name in why:
                result('%s: unpack refused: %s\n' % (name, why[name]) in out,
                       'grade: %s is refused for %s' % (name, why[name]), out)
        with open(os.path.join(report, 'grades.csv'), newline='') as f:
            import csv
            data = list(csv.reader(f))
        result(data[0] == ['student', 'unpack', 'build', 'arith'] + scenes + ['exact', 'scenes', 'notes'] and
               {r[0]: r[1:6] + ['%s/%s' % (r[6], r[7])] for r in data[1:]} == rows,
               'grade: grades.csv holds the table', str(data))
        with open(os.path.join(report, 'index.html')) as f:
            page = f.read()
        result(all('>%s</a>' % n in page for n in subs) and
               ('sandbox: bubblewrap' in page) == sandbox and ('WARNING' in page) != sandbox,
               'grade: index.html lists every student and the sandbox', page[:2000])
        pngs = [os.path.join(report, 'students', 'pixels', '%s%s.png' % (s, k)) for s in scenes
                for k in ('', '-diff', '-crop-reference', '-crop-submitted', '-crop-differences')]
        ok = True
        for png in pngs:
            head = b''
            if os.path.exists(png):
                with open(png, 'rb') as f:
                    head = f.read(24)
            ok = ok and head.startswith(b'\x89PNG\r\n\x1a\n') and os.path.basename(png) in page
        result(ok, 'grade: the differing scenes have PNG pictures in index.html', ' '.join(pngs))
        order = [n for n in subs if rows.get(n, [''])[-1] != '2/2'] + [n for n in subs if rows.get(n, [''])[-1] == '2/2']
        # Both scenes have ray -k's masks where ./ray makes their golden
        # pictures (x87): the differences are then drawn with the knife edges.
        labels = {'reference', 'submitted'} | ({'differences (red), knife edges (blue)', 'knife edges (white)'}
                                               if ARITH == 'x87' else set())
        check_page('grade report', os.path.join(report, 'index.html'), order, [labels])
        result(re.search(r'<pre>[^<]*main\.c:\d+:\d+: error: [^<]*</pre>', page) is not None,
               "grade report: a build's errors are shown in the page", page[:3000])
        browser_check('grade report', os.path.join(report, 'index.html'), tmp, png_decode)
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
            left = stray_processes(box_uids(out))
            result(not left, 'grade: no process is left running', '\n'.join(left))
        p = subprocess.run([grade, '-h'], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 0 and p.stdout.startswith(b'usage: grade [-r REFS]') and p.stderr == b'',
               'grade -h prints the usage')
        for flag in ('--help', '--version', '-V'):
            p = subprocess.run([grade, flag], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            want = b'usage: grade [-r REFS]' if flag == '--help' else b'grade (ray 1.'
            result(p.returncode == 0 and p.stdout.startswith(want) and p.stderr == b'',
                   'grade %s' % flag, p.stdout.decode()[:200] + p.stderr.decode())
        p = subprocess.run([grade, '--bogus'], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        result(p.returncode == 1 and p.stderr.decode().strip().count('\n') == 0 and "try 'grade -h'" in p.stderr.decode(),
               'grade: a mistake is one line and the hint', p.stderr.decode())
        for args, msg in (([], 'usage: grade'), (['-r', os.path.join(tmp, 'none'), 'x'], 'grade: no references'),
                          (['-l', 'speed=1', 'x'], 'grade: -l speed=1'), (['-j', '0', 'x'], 'grade: -j 0')):
            p = subprocess.run([grade] + args, cwd=tmp, env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE)
            result(p.returncode == 1 and p.stderr.decode().startswith(msg), 'grade %s: %s' % (' '.join(args), msg),
                   p.stderr.decode())
        left = os.listdir(work) + [d for d in ('grade-report',) if os.path.lexists(os.path.join(tmp, d))]
        result(not left, 'grade: the runs that fail leave nothing behind', str(left))
    # The attacks on the box (tests/grade_box.py), the knife edges and the
    # reference arithmetic (tests/grade_knife.py).
    import grade_box
    import grade_knife
    t = types.SimpleNamespace(result=result, skip=skip, grade_table=grade_table, box_uids=box_uids,
                              grade=grade, root=ROOT, refs=REFS, tarball=tar)
    grade_box.run(t)
    grade_knife.run(t)
