"""tests/sec_package.py - what is handed in and installed: make tar, the man pages, make
install and make uninstall.
"""
import os
import re
import shutil
import subprocess
import tempfile

from harness import EMU, PPMDIFF, RAY, ROOT, result, skip, ray, ppmdiff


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
        p = subprocess.run(['make', 'test'], cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        out = p.stdout.decode()
        result(p.returncode != 0 and 'not part of the hand-in' in out and 'No rule to make target' not in out,
               "make test in the tarball says that the tests are not part of the hand-in", out)
    test_readme_documents()


def readme_block(readme, heading):
    """The text of the README's section heading, up to the next heading."""
    start = readme.find('\n' + heading + '\n')
    if start < 0:
        return ''
    end = readme.find('\n#', start + len(heading) + 2)
    return readme[start:end if end >= 0 else len(readme)]


def test_readme_documents():
    """What the README says of the hand-in and of the lab 4 scene is true: the
    tarball is made and sent from the project folder, and the example written
    out as the lab 4 scene renders the picture of scenes/lab4.txt."""
    with open(os.path.join(ROOT, 'README.md')) as f:
        readme = f.read()
    hand_in = readme_block(readme, '## Handing in the lab')
    result('make tar' in hand_in and 'sendlab.102.<section> 4 sphere.tar.gz' in hand_in and 'cd ..' not in hand_in
           and os.path.exists(os.path.join(ROOT, 'sphere.tar.gz')),
           'README: the tarball is sent from the folder make tar makes it in', hand_in)
    example = readme_block(readme, '## Examples')
    m = re.search(r'`scenes/lab4.txt`[^\n]*\n(?:[^\n]+\n)*\n((?:    [^\n]*\n)+)', example)
    from_readme = ''.join(l[4:] + '\n' for l in m.group(1).splitlines()) if m else ''
    with open(os.path.join(ROOT, 'man', 'ray.1')) as f:
        man = f.read()
    m = re.search(r'the lab 4 scene\n(?:.*\n)*?\.nf\n((?:.*\n)*?)\.fi', man)
    from_man = m.group(1).replace('\\-', '-') if m else ''
    with tempfile.TemporaryDirectory() as tmp:
        b = ray(['-s', 'scenes/lab4.txt', os.path.join(tmp, 'b.ppm')])
        for where, scene in (('README', from_readme), ('man/ray.1', from_man)):
            with open(os.path.join(tmp, 'example.txt'), 'w') as f:
                f.write(scene)
            a = ray(['-s', os.path.join(tmp, 'example.txt'), os.path.join(tmp, 'a.ppm')])
            rc, diff = ppmdiff(os.path.join(tmp, 'a.ppm'), os.path.join(tmp, 'b.ppm')) if a[0] == 0 else (1, a[2])
            result(scene and b[0] == 0 and rc == 0,
                   "%s: the lab 4 example is the lab 4 scene (the same picture)" % where, scene + diff)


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
    pages = ['man/ray.1', 'man/ppmdiff.1']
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
    # Each option starts an entry of its own in the OPTIONS section, as groff
    # sets it: the option at the entry's indent (a missing .TP runs it into
    # the entry before).
    if shutil.which('groff'):
        for page, prog in zip(pages, ('ray', 'ppmdiff')):
            p = subprocess.run(['groff', '-man', '-Tascii', '-P', '-cbou', page], cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.DEVNULL)
            text = p.stdout.decode('ascii', 'replace')
            section = text[text.find('\nOPTIONS\n'):]
            section = section[:re.search(r'\n[A-Z][A-Z ]+\n', section[1:]).start() + 1] if '\nOPTIONS' in text else ''
            h = subprocess.run(EMU + [RAY if prog == 'ray' else PPMDIFF, '-h'], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT).stdout.decode()
            opts = sorted(set(re.findall(r'(?<![\w-])-[A-Za-z]\b', h)))
            alone = [o for o in opts if not re.search(r'^ {7}%s\b' % re.escape(o), section, re.M)]
            result(section and not alone, '%s: every option starts an entry of its own in OPTIONS' % page,
                   'not at an entry: %s' % ' '.join(alone))
    rc, so, _ = ray(['-h'])
    p = subprocess.run(EMU + [PPMDIFF], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    for page, usage in (('man/ray.1', so.decode()), ('man/ppmdiff.1', p.stderr.decode())):
        with open(os.path.join(ROOT, page)) as f:
            text = f.read()
        options = text[text.find('.SH OPTIONS'):text.find('\n.SH', text.find('.SH OPTIONS') + 1)]
        opts = usage_options(usage)
        missing = [o for o in opts if not re.search(r'^\.B[IR]? (.* )?"?%s(?![\w-])' % re.escape(o.replace('-', '\\-')),
                                                     options, re.M)]
        result(opts and not missing, '%s documents every option of the usage (%s)' % (page, ' '.join(opts)),
               'missing: %s' % ' '.join(missing))


def installed_programs(grade):
    """What the installed grade (its link, grade) finds as ray and ppmdiff:
    its find_program, loaded from the link as running it would."""
    import importlib.machinery
    import importlib.util
    loader = importlib.machinery.SourceFileLoader('installed_grade', grade)
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(loader.name, loader))
    loader.exec_module(module)
    return [module.find_program(n, required=False) for n in ('ray', 'ppmdiff')]


def test_install():
    """make install and make uninstall into a temporary DESTDIR, with the default PREFIX and another."""
    want = {'bin/ray': ('ray', 0o755), 'bin/ppmdiff': ('ppmdiff', 0o755),
            'share/man/man1/ray.1': ('man/ray.1', 0o644), 'share/man/man1/ppmdiff.1': ('man/ppmdiff.1', 0o644),
            'lib/ray/grade': ('tools/grade', 0o755), 'lib/ray/pnm.py': ('tools/pnm.py', 0o644),
            'lib/ray/report.py': ('tools/report.py', 0o644)}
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
            grade = os.path.join(root, 'bin', 'grade')
            p = subprocess.run([grade, '-h'], stdout=subprocess.PIPE) if os.path.islink(grade) else None
            result(p is not None and p.returncode == 0 and p.stdout.startswith(b'usage: grade'),
                   'the installed grade runs, with its modules, %s' % where)
            if p is not None:
                found = installed_programs(grade)
                want_found = [(os.path.join(root, 'bin', n), '') for n in ('ray', 'ppmdiff')]
                result(found == want_found, 'the installed grade finds the installed ray (its knife-edge '
                       'masks) and ppmdiff beside its link, %s' % where, '%s\nwant %s' % (found, want_found))
            p = subprocess.run(make + ['uninstall'], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            left = [os.path.relpath(os.path.join(d, f), dest) for d, _, files in os.walk(dest) for f in files]
            result(p.returncode == 0 and left == [], 'make uninstall, %s, removes every file' % where,
                   p.stdout.decode() + ' left: %s' % left)
