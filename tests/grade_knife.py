"""tests/grade_knife.py - grade's knife edges and its reference-arithmetic
builds (-A x87), on the instructor's spec1-3 and texplane1-2.

tests/run.py's grade section calls run(t), where t carries its result,
skip and grade_table functions and the paths it uses.  The made-up
submissions (tests/grade_cases.py) are the project's own code as a plain
double tracer (its ext_t the compiler's evaluation type of a double
expression: double under SSE2, long double on the x87) and the same code
with the diffuse term divided by the distance squared.  Built natively, the
plain one differs from the references in 53, 53, 53, 7 and 119 pixels, all
on knife edges: "exact but N knife-edge px", a pass, a fail with --strict;
built with -A x87 it is exact; the lighting change is "N px" either way.

The masks are the project's ray -k's, compared by ppmdiff -k.  A copy of
grade's folder whose ray is ray -A double (grade finds ray beside it: its
pictures are not the references, as ray's are not on a machine without the
x87) checks that grade then uses no mask.
"""
import csv
import os
import platform
import re
import shlex
import shutil
import subprocess
import tempfile

import grade_cases
from harness import ARITH

SCENES = ['spec/spec1', 'spec/spec2', 'spec/spec3', 'texplane/texplane1', 'texplane/texplane2']
# The pixels make ARITH=double gets wrong (docs/arithmetic.md).
KNIFE = {'spec1': 53, 'spec2': 53, 'spec3': 53, 'texplane1': 7, 'texplane2': 119}
X87_CC = 'gcc -mfpmath=387 -fexcess-precision=standard -ffp-contract=off'

def double_grader(t, tmp):
    """A copy of grade's folder whose ray is ./ray -A double; the path of
    its grade, or None when this ray has no double arithmetic."""
    ray = os.path.join(t.root, 'ray')
    p = subprocess.run([ray, '-V'], stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if not re.search(rb'^arithmetics:.* double\b', p.stdout, re.M):
        t.skip('grade knife edges without masks: this ray has no -A double')
        return None
    copy = os.path.join(tmp, 'grader-double')
    os.makedirs(os.path.join(copy, 'tools'))
    for f in ('tools/grade', 'tools/pnm.py', 'tools/report.py', 'ppmdiff'):
        shutil.copy(os.path.join(t.root, f), os.path.join(copy, f))
    with open(os.path.join(copy, 'ray'), 'w') as f:
        f.write('#!/bin/sh\nexec %s -A double "$@"\n' % shlex.quote(ray))
    os.chmod(os.path.join(copy, 'ray'), 0o755)
    return os.path.join(copy, 'tools', 'grade')


def run_grade(grade, tmp, refs, scenes, subs, args, report):
    """grade with the scenes on subs; (status, stdout, stderr, report folder)."""
    report = os.path.join(tmp, report)
    work = os.path.join(tmp, 'work')
    os.makedirs(work, exist_ok=True)
    p = subprocess.run([grade, '-r', refs, '-s', ','.join(scenes), '-o', report, '-j', '2'] + args + subs,
                       env=dict(os.environ, TMPDIR=work), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       timeout=600)
    return p.returncode, p.stdout.decode('utf-8', 'replace'), p.stderr.decode('utf-8', 'replace'), report


def csv_rows(report):
    """{student: {column: cell}} of report's grades.csv."""
    with open(os.path.join(report, 'grades.csv'), newline='') as f:
        rows = list(csv.reader(f))
    return {r[0]: dict(zip(rows[0], r)) for r in rows[1:]}


def page_of(report):
    """The text of report's index.html."""
    with open(os.path.join(report, 'index.html')) as f:
        return f.read()


def native(t, grade, tmp, refs, scenes, subs):
    """The submissions built as they are: the plain double one is exact but
    for its knife-edge pixels, which pass, and --strict fails them; the
    lighting change is N px."""
    knife = ['exact but %d knife-edge px' % KNIFE[s] for s in KNIFE]
    status, out, err, report = run_grade(grade, tmp, refs, scenes, [subs['plain'], subs['diffuse']], [],
                                         'report-native')
    rows = t.grade_table(out)
    t.result(status == 0 and rows.get('plain') == ['ok', 'ok', 'native'] + knife + ['5/5'],
             'grade knife edges: the plain double tracer built natively is exact but 53, 53, 53, 7 and 119 '
             'knife-edge px, a pass', '%s\n%s%s' % (rows.get('plain'), out, err))
    diffuse = rows.get('diffuse', [])
    page = page_of(report)
    off = [int(n) for n in re.findall(r'^off the knife edges: (?:all )?(\d+)', page, re.M)]
    t.result(diffuse[:3] == ['ok', 'ok', 'native'] and diffuse[-1] == '0/5' and
             all(re.fullmatch(r'\d+ px', c) and int(c.split()[0]) > KNIFE[s]
                 for c, s in zip(diffuse[3:-1], KNIFE)) and len(off) == 5 and all(off),
             'grade knife edges: a changed lighting term is N px, most of them off the knife edges',
             '%s\n%s\n%s' % (diffuse, off, out))
    data = csv_rows(report)
    t.result(data.get('plain', {}).get('arith') == 'native' and data['plain'].get('exact') == '5' and
             [data['plain'].get(s) for s in KNIFE] == knife and data.get('diffuse', {}).get('exact') == '0',
             'grade knife edges: grades.csv has the arithmetic, the verdicts and the knife-edge passes',
             str(data))
    with open(os.path.join(report, 'report.txt')) as f:
        text = f.read()
    page = page_of(report)
    pngs = [os.path.join(report, 'refs', s + '-knife.png') for s in KNIFE]
    t.result(text == out and 'a pass (--strict: a fail)' in text and 'no mask' not in text and
             all(os.path.isfile(p) for p in pngs) and 'class="known"><a href="#st-plain-spec1">exact but 53 '
             'knife-edge px</a>' in page and page.count('on the knife edges: all ') == 5 and
             'knife edges (white)' in page and 'differences (red), knife edges (blue)' in page and
             '(arithmetic native)' in page,
             'grade knife edges: report.txt and index.html show the verdicts, the masks and the arithmetic',
             text + page[:3000])
    status, out, err, report = run_grade(grade, tmp, refs, scenes, [subs['plain']], ['--strict'],
                                         'report-strict')
    rows = t.grade_table(out)
    page = page_of(report)
    t.result(status == 0 and rows.get('plain') == ['ok', 'ok', 'native'] + knife + ['0/5'] and
             'a fail (--strict)' in out and 'class="bad"><a href="#st-plain-spec1">exact but 53' in page,
             'grade --strict: the knife-edge verdicts fail', '%s\n%s%s' % (rows.get('plain'), out, err))


def unmasked(t, tmp, refs, scenes, subs):
    """An instructor's ray whose pictures are not the references (ray -A
    double's, as ray's are on a machine without the x87) gives no masks:
    every difference counts."""
    grade = double_grader(t, tmp)
    if grade is None:
        return
    status, out, err, report = run_grade(grade, tmp, refs, scenes, [subs['plain']], [], 'report-unmasked')
    cells = t.grade_table(out).get('plain', [])
    t.result(status == 0 and cells[:3] == ['ok', 'ok', 'native'] and cells[-1] == '0/5' and
             all(re.fullmatch(r'\d+ px', c) for c in cells[3:-1]) and
             'knife edges: no mask for %s (the instructor\'s ray does not make the reference picture)' %
             ' '.join(KNIFE) in out,
             "grade knife edges: an instructor's ray that does not make the references gives no masks; "
             'every difference counts', out + err)


def x87(t, grade, tmp, refs, scenes, subs):
    """-A x87: the plain double tracer built with the reference machine's
    arithmetic is exact; the lighting change is still N px; a makefile
    that does not use $(CC) is x87? with a note."""
    status, out, err, report = run_grade(grade, tmp, refs, scenes,
                                         [subs['plain'], subs['diffuse'], subs['nocc']], ['-A', 'x87'],
                                         'report-x87')
    rows = t.grade_table(out)
    with open(os.path.join(report, 'students', 'plain', 'build.log'), errors='replace') as f:
        log = f.read()
    t.result(status == 0 and rows.get('plain') == ['ok', 'ok', 'x87'] + ['exact'] * 5 + ['5/5'] and
             X87_CC in log and "arithmetic: x87, the reference machine's: make CC='%s'" % X87_CC in out,
             'grade -A x87: the plain double tracer built with the reference arithmetic is exact',
             '%s\n%s%s\n%s' % (rows.get('plain'), out, err, log[-1500:]))
    diffuse = rows.get('diffuse', [])
    t.result(diffuse[:3] == ['ok', 'ok', 'x87'] and diffuse[-1] == '0/5' and
             all(re.fullmatch(r'\d+ px', c) for c in diffuse[3:-1]),
             'grade -A x87: a changed lighting term is still N px', '%s\n%s' % (diffuse, out))
    data = csv_rows(report)
    t.result(rows.get('nocc', [])[:3] == ['ok', 'ok', 'x87?'] and data.get('nocc', {}).get('arith') == 'x87?' and
             'nocc: build: its log shows no command with -mfpmath=387' in out and
             data.get('plain', {}).get('arith') == 'x87',
             'grade -A x87: a build that does not show the flags is x87?, with a note', out)


def refusals(t, grade, tmp, refs, scenes, subs):
    """-A takes native or x87; x87 is refused before grading starts where
    gcc cannot build for the x87 (every machine but x86)."""
    status, out, err, report = run_grade(grade, tmp, refs, scenes, [subs['nocc']], ['-A', 'sse'], 'report-bad')
    t.result(status == 1 and err == 'grade: -A sse: expected native or x87\n' and not os.path.exists(report),
             'grade -A sse: refused', err)
    if platform.machine() in ('x86_64', 'i386', 'i686'):
        return
    status, out, err, report = run_grade(grade, tmp, refs, scenes, [subs['nocc']], ['-A', 'x87'], 'report-arm')
    t.result(status == 1 and err.startswith('grade: -A x87: the compiler cannot build for the x87 here (%s'
                                            % platform.machine()) and not os.path.exists(report),
             'grade -A x87 on %s: refused before grading starts' % platform.machine(), err)


def run(t):
    """All the knife-edge cases; t: result, skip, grade_table, grade, root,
    refs, tarball."""
    scenes = [os.path.join(t.refs, 'files', s + '.txt') for s in SCENES]
    if not all(os.path.isfile(s) and os.path.isfile(s[:-4] + '.ppm') for s in scenes):
        t.skip('grade knife edges: the instructor\'s spec and texplane scenes are not in %s' % t.refs)
        return
    with tempfile.TemporaryDirectory() as tmp:
        os.chmod(tmp, 0o711)
        grade = t.grade
        subs_dir = os.path.join(tmp, 'subs')
        os.mkdir(subs_dir)
        subs = {n: os.path.join(subs_dir, n + '.tar.gz') for n in ('plain', 'diffuse', 'nocc')}
        grade_cases.plain_double(subs['plain'], t.tarball)
        grade_cases.diffuse_squared(subs['diffuse'], t.tarball)
        grade_cases.killer(subs['nocc'])
        unmasked(t, tmp, t.refs, scenes, subs)
        if ARITH == 'x87':
            native(t, grade, tmp, t.refs, scenes, subs)
        else:
            t.skip('grade knife edges: ray computes in %s here, not making the references: '
                   'the knife-edge verdicts are not tried' % ARITH)
        if platform.machine() in ('x86_64', 'i386', 'i686'):
            x87(t, grade, tmp, t.refs, scenes, subs)
        else:
            t.skip('grade -A x87: not an x86 machine (%s)' % platform.machine())
        refusals(t, grade, tmp, t.refs, scenes, subs)
        left = os.listdir(os.path.join(tmp, 'work'))
        t.result(not left, 'grade knife edges: the work folders are gone', str(left))
