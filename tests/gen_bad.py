#!/usr/bin/env python3
"""tests/gen_bad.py - the generated corpus of malformed scenes.

cases(texture) yields (name, scene bytes, expected message) for several
hundred malformed scenes, each derived from a valid scene of every entity
kind: every attribute missing, given twice, with too few and too many
values, not a number, nan, inf, 1e999, out of its range, names undefined;
the scene cut at every token boundary (some followed by blank lines and a
comment, which do not move the error); binary garbage, an empty file, a
10 MB line, unbalanced braces, unknown names, a material used before it is
defined, two cameras, no camera.  The expected messages are written from
the rules of the scene language (README.md, docs/rules.md), not taken from ray's output.

python3 tests/gen_bad.py DIR writes the cases into DIR (for fuzz seeds).
"""
import os
import random
import sys

ENTITIES = ('camera, material, light, spotlight, projector, texture, sphere, plane, '
            'tiled_plane, fplane, texplane, triangle, revsurf')

# value kinds: num (count), int (count), spec, mat, tex, path
# checks: pos, nonneg, frac, nonzero, (lo, hi), None
ATTRS = {
    'pixeldim': ('int', 2, 'pos'), 'worlddim': ('num', 2, 'pos'), 'viewpoint': ('num', 3, None),
    'ambient': ('num', 3, None), 'diffuse': ('num', 3, None), 'specular': ('spec', 1, None),
    'shininess': ('num', 1, 'nonneg'), 'transparency': ('num', 1, 'frac'),
    'location': ('num', 3, None), 'emissivity': ('num', 3, None), 'theta': ('num', 1, (0, 180)),
    'material': ('mat', 1, None), 'altmaterial': ('mat', 1, None), 'texname': ('tex', 1, None),
    'filename': ('path', 1, None), 'mode': ('int', 1, (0, 1)),
    'center': ('num', 3, None), 'radius': ('num', 1, 'pos'), 'normal': ('num', 3, 'nonzero'),
    'point': ('num', 3, None), 'xdir': ('num', 3, 'nonzero'),
    'dimension': ('num', 2, 'pos'), 'dimensions': ('num', 2, 'pos'),
    'vertex1': ('num', 3, None), 'vertex2': ('num', 3, None), 'vertex3': ('num', 3, None),
    'surfer': ('int', 1, (1, 3)), 'base': ('num', 3, None), 'direction': ('num', 3, 'nonzero'),
    'height': ('num', 1, 'pos'),
}
ORDER = list(ATTRS)   # the order ray lists attributes in its messages

# keyword -> (accepted attributes, required attributes)
KINDS = {
    'camera': ('pixeldim worlddim viewpoint', 'pixeldim worlddim viewpoint'),
    'material': ('ambient diffuse specular shininess transparency', ''),
    'light': ('location emissivity', 'location emissivity'),
    'spotlight': ('location emissivity theta point', 'location emissivity theta point'),
    'projector': ('location emissivity texname mode normal point xdir dimensions',
                  'location emissivity texname normal point xdir dimensions'),
    'texture': ('filename', 'filename'),
    'sphere': ('material center radius', 'material center radius'),
    'plane': ('material normal point', 'material normal point'),
    'tiled_plane': ('material altmaterial normal point xdir dimension dimensions',
                    'material altmaterial normal point'),
    'fplane': ('material normal point xdir dimensions', 'material normal point xdir dimensions'),
    'texplane': ('material texname mode normal point xdir dimensions',
                 'material texname normal point xdir dimensions'),
    'triangle': ('material normal point vertex1 vertex2 vertex3', 'material vertex1 vertex2 vertex3'),
    'revsurf': ('material surfer base direction height', 'material surfer base direction height'),
}


def attr_list(kw):
    allowed = KINDS[kw][0].split()
    return ', '.join(a for a in ORDER if a in allowed)


def quote(tok):
    """A token as ray quotes it: at most 40 bytes, unprintables as '?'."""
    shown = ''.join(chr(b) if 32 <= b < 127 else '?' for b in tok[:40])
    return "'" + shown + ("..." if len(tok) > 40 else '') + "'"


def fmt(v):
    """A number as ray's %g prints it."""
    return '%g' % v


# The valid entities the cases are made from: (keyword, name, [(attr, value)]).
def valid_entities(texture):
    return [
        ('camera', 'cam', [('pixeldim', '20 10'), ('worlddim', '8 6'), ('viewpoint', '4 3 5')]),
        ('material', 'm', [('ambient', '1 1 1'), ('diffuse', '2 2 2'), ('specular', '0.5'),
                           ('shininess', '10'), ('transparency', '0.2')]),
        ('material', 'm2', [('ambient', '0 1 0')]),
        ('texture', 't', [('filename', texture)]),
        ('light', 'l', [('location', '1 5 2'), ('emissivity', '3 3 3')]),
        ('spotlight', 's', [('location', '0 4 0'), ('emissivity', '5 5 5'), ('theta', '20'),
                            ('point', '4 0 -3')]),
        ('projector', 'p', [('location', '4 3 2'), ('emissivity', '6 6 6'), ('normal', '0 0 1'),
                            ('point', '2 1.5 0'), ('xdir', '1 0 0'), ('dimensions', '4 3'),
                            ('texname', 't'), ('mode', '0')]),
        ('sphere', 'ball', [('material', 'm'), ('center', '4 3 -4'), ('radius', '1')]),
        ('plane', 'floor', [('material', 'm'), ('normal', '0 1 0'), ('point', '0 0 0')]),
        ('tiled_plane', 'tiles', [('material', 'm'), ('normal', '0 0 1'), ('point', '0 0 -9'),
                                  ('dimension', '1 1'), ('altmaterial', 'm2')]),
        ('tiled_plane', 'tiles2', [('material', 'm'), ('normal', '0 0 1'), ('point', '0 0 -9'),
                                   ('xdir', '1 1 0'), ('dimensions', '1 0.5'), ('altmaterial', 'm2')]),
        ('fplane', 'panel', [('material', 'm'), ('normal', '0 1 1'), ('point', '1 0 -3'),
                             ('xdir', '1 0 0'), ('dimensions', '6 3')]),
        ('texplane', 'poster', [('material', 'm'), ('normal', '0 0 1'), ('point', '1 1 -4'),
                                ('xdir', '1 0 0'), ('dimensions', '6 4'), ('texname', 't'), ('mode', '1')]),
        ('triangle', 'tri', [('material', 'm'), ('vertex1', '0 0 -3'), ('vertex2', '4 0 -3'),
                             ('vertex3', '0 4 -3')]),
        ('revsurf', 'vase', [('material', 'm'), ('surfer', '2'), ('base', '4 0 -4'),
                             ('direction', '0 1 0'), ('height', '3')]),
    ]


def render(entities):
    """Scene text, one attribute per line; also the line of every attribute and '}'."""
    lines, where = [], []
    for kw, name, attrs in entities:
        lines.append('%s %s' % (kw, name))
        lines.append('{')
        at = {}
        for a, v in attrs:
            lines.append('   %s %s' % (a, v))
            at.setdefault(a, len(lines))
        lines.append('}')
        where.append((at, len(lines)))
        lines.append('')
    return '\n'.join(lines) + '\n', where


def prereqs(entities, index):
    """The entities a case of entities[index] needs before it (camera, materials, texture)."""
    kw = entities[index][0]
    need = [e for e in entities[:4] if e[0] in ('camera', 'material', 'texture')]
    if kw == 'camera':
        return []
    if kw == 'material':
        return [entities[0]]
    if kw == 'texture':
        return [entities[0]]
    return need


def mutations(kw, name, attrs):
    """(tag, new attrs, function(line of the attr, line of '}') -> message)."""
    out = []
    allowed = attr_list(kw)
    required = KINDS[kw][1].split()
    names = [a for a, _ in attrs]
    for i, (a, v) in enumerate(attrs):
        kind, count, check = ATTRS[a]
        nxt = attrs[i + 1][0] if i + 1 < len(attrs) else '}'
        num_word = 'a whole number' if kind == 'int' else 'a number'
        rest = attrs[:i] + attrs[i + 1:]
        # Missing.
        msg = None
        if kw == 'tiled_plane' and a == 'dimension':
            msg = "tiled_plane '%s' has no 'dimension' (or 'xdir' and 'dimensions')" % name
        elif kw == 'tiled_plane' and a == 'dimensions':
            msg = "tiled_plane '%s' has 'xdir' but no 'dimensions'" % name
        elif kw == 'tiled_plane' and a == 'xdir':
            msg = "tiled_plane '%s' has no 'dimension' (or 'xdir' and 'dimensions')" % name
        elif a in required:
            msg = "%s '%s' has no '%s'" % (kw, name, a)
        if msg:
            out.append(('missing-' + a, rest, lambda at, el, msg=msg: (el, msg)))
        # Given twice (the copy on the next line).
        out.append(('twice-' + a, attrs[:i + 1] + [(a, v)] + attrs[i + 1:],
                    lambda at, el, a=a: (at[a] + 1, "'%s' is given twice in %s '%s' (first on line %d)"
                                         % (a, kw, name, at[a]))))
        # Unknown attribute before it.
        out.append(('unknown-before-' + a, attrs[:i] + [('bogus', '1')] + attrs[i:],
                    lambda at, el: (at['bogus'], "expected an attribute of %s '%s' (%s) or '}', found 'bogus'"
                                    % (kw, name, allowed))))
        if kind in ('mat', 'tex'):
            what = 'material' if kind == 'mat' else 'texture'
            out.append(('undefined-' + a, attrs[:i] + [(a, 'nosuch')] + attrs[i + 1:],
                        lambda at, el, what=what, a=a: (at[a], "%s 'nosuch' is not defined (a %s must be defined before it is used)"
                                                   % (what, what))))
            if nxt == '}':
                out.append(('no-name-' + a, attrs[:i] + [(a, '')] + attrs[i + 1:],
                            lambda at, el, a=a: (el, "expected a name after '%s', found '}'" % a)))
            continue
        if kind == 'path':
            continue
        vals = v.split()
        # Too few values: the next attribute (or '}', on the next line) is found instead.
        out.append(('few-' + a, attrs[:i] + [(a, ' '.join(vals[:-1]))] + attrs[i + 1:],
                    lambda at, el, a=a, nxt=nxt, num_word=num_word:
                    (at.get(nxt, el), "expected %s after '%s', found '%s'" % (num_word, a, nxt))))
        # Too many values.
        if kind == 'spec':
            out.append(('many-' + a, attrs[:i] + [(a, v + ' 7')] + attrs[i + 1:],
                        lambda at, el, a=a, nxt=nxt: (at.get(nxt, el), "expected a number after '%s', found '%s'" % (a, nxt))))
        else:
            out.append(('many-' + a, attrs[:i] + [(a, v + ' 7')] + attrs[i + 1:],
                        lambda at, el, a=a: (at[a], "expected an attribute of %s '%s' (%s) or '}', found '7'"
                                        % (kw, name, allowed))))
        for bad, tag in (('abc', 'word'), ('1x', 'junk'), ('--1', 'dashes'), ('0x', 'hexjunk')):
            out.append(('%s-%s' % (tag, a), attrs[:i] + [(a, ' '.join([bad] + vals[1:]))] + attrs[i + 1:],
                        lambda at, el, a=a, bad=bad, num_word=num_word:
                        (at[a], "expected %s after '%s', found '%s'" % (num_word, a, bad))))
        for bad in ('nan', 'inf', '-inf', 'NAN', 'infinity'):
            out.append(('%s-%s' % (bad.lower().replace('-', 'minus'), a),
                        attrs[:i] + [(a, ' '.join(vals[:-1] + [bad]))] + attrs[i + 1:],
                        lambda at, el, a=a, bad=bad: (at[a], "expected a finite number after '%s', found '%s'" % (a, bad))))
        for bad in ('1e999', '-1e400', '2000000'):
            out.append(('range%s-%s' % (bad.replace('-', 'm'), a),
                        attrs[:i] + [(a, ' '.join([bad] + vals[1:]))] + attrs[i + 1:],
                        lambda at, el, a=a, bad=bad: (at[a], "the number '%s' after '%s' is out of range (the limit is 1e+06)" % (bad, a))))
        if kind == 'int':
            out.append(('fraction-' + a, attrs[:i] + [(a, ' '.join(['1.5'] + vals[1:]))] + attrs[i + 1:],
                        lambda at, el, a=a: (at[a], "expected a whole number after '%s', found '1.5'" % a)))
        checks = []
        if check == 'pos':
            checks = [(-1, "'%s' must be greater than 0, found -1"), (0, "'%s' must be greater than 0, found 0")]
            if kind == 'num':
                checks.append((1e-7, "'%s' 1e-07 is too small (the limit is 1e-06)"))
        elif check == 'nonneg':
            checks = [(-1, "'%s' must not be negative, found -1")]
        elif check == 'frac':
            checks = [(-1, "'%s' must be between 0 and 1, found -1"), (2, "'%s' must be between 0 and 1, found 2")]
        elif isinstance(check, tuple):
            lo, hi = check
            checks = [(lo - 1, "'%%s' must be between %s and %s, found %s" % (fmt(lo), fmt(hi), fmt(lo - 1))),
                      (hi + 1, "'%%s' must be between %s and %s, found %s" % (fmt(lo), fmt(hi), fmt(hi + 1)))]
        for value, text in checks:
            out.append(('value%s-%s' % (fmt(value).replace('-', 'm'), a),
                        attrs[:i] + [(a, ' '.join([fmt(value)] + vals[1:]))] + attrs[i + 1:],
                        lambda at, el, a=a, text=text: (at[a], text % a)))
        if check == 'nonzero':
            out.append(('zero-' + a, attrs[:i] + [(a, '0 0 0')] + attrs[i + 1:],
                        lambda at, el, a=a: (at[a], "'%s' must not be the zero vector" % a)))
    return out


def tokens_with_ends(text):
    """The end offsets and lines of the tokens of text (no comments in it)."""
    ends, i, line = [], 0, 1
    while i < len(text):
        c = text[i]
        if c == '\n':
            line += 1
            i += 1
        elif c.isspace():
            i += 1
        elif c in '{}':
            ends.append((i + 1, line, c))
            i += 1
        else:
            j = i
            while j < len(text) and not text[j].isspace() and text[j] not in '{}':
                j += 1
            ends.append((j, line, text[i:j]))
            i = j
    return ends


def truncations(entities):
    """The valid scene cut after every token that leaves it incomplete."""
    text, _ = render(entities)
    ends = tokens_with_ends(text)
    # Walk the grammar alongside the tokens to know what each cut expects.
    state = []          # per token: the message if cut right after it, or None if valid
    k = 0
    camera_seen = False
    for kw, name, attrs in entities:
        def expect(msg):
            state.append(msg)
        expect("expected a name after '%s', found end of file" % kw)
        expect("expected '{' after '%s %s', found end of file" % (kw, name))
        attr_msg = ("expected an attribute of %s '%s' (%s) or '}', found end of file"
                    % (kw, name, attr_list(kw)))
        expect(attr_msg)
        for a, v in attrs:
            kind = ATTRS[a][0]
            vals = v.split()
            if kind in ('mat', 'tex', 'path'):
                expect("expected a name after '%s', found end of file" % a)
                expect(attr_msg)
                continue
            word = 'a whole number' if kind == 'int' else 'a number'
            expect("expected %s after '%s', found end of file" % (word, a))
            for _ in vals[:-1]:
                expect("expected %s after '%s', found end of file" % (word, a))
            expect(attr_msg)
        if kw == 'camera':
            camera_seen = True
        state.append(None if camera_seen else 'no camera')
    assert len(state) == len(ends), (len(state), len(ends))
    for n, ((end, line, tok), msg) in enumerate(zip(ends, state)):
        if msg is None:
            continue
        if msg == 'no camera':
            msg = 'the scene has no camera'
        yield 'cut-%03d' % n, text[:end], line, msg


def cases(texture):
    ents = valid_entities(texture)
    # Each entity kind, mutated, after what it needs.
    for index, (kw, name, attrs) in enumerate(ents):
        if kw == 'material' and name == 'm2':
            continue
        for tag, new_attrs, message in mutations(kw, name, attrs):
            scene = prereqs(ents, index) + [(kw, name, new_attrs)]
            text, where = render(scene)
            at, endline = where[-1]
            line, msg = message(at, endline)
            yield '%s-%s-%s.txt' % (kw, name, tag), text.encode(), '%d: %s' % (line, msg)
    # The whole valid scene cut at every token; every fifth cut again with
    # blank lines and a comment after it: the end of the file is on the line
    # of the last token all the same.
    for n, (tag, text, line, msg) in enumerate(truncations(ents)):
        yield tag + '.txt', text.encode(), '%d: %s' % (line, msg)
        if n % 5 == 0:
            yield tag + '-trailing.txt', (text + '\n\n  \n# the end\n\n').encode(), '%d: %s' % (line, msg)
    # Whole-file cases.
    cam = 'camera c { pixeldim 20 10 worlddim 8 6 viewpoint 4 3 5 }\n'
    yield 'empty.txt', b'', '1: the scene has no camera'
    yield 'blank.txt', b'\n\n   \n\t\n', '1: the scene has no camera'
    yield 'only-comment.txt', b'# nothing here\n', '1: the scene has no camera'
    yield 'no-camera.txt', b'material m { ambient 1 1 1 }\nlight l { location 0 0 0 emissivity 1 1 1 }\n', \
        '2: the scene has no camera'
    yield 'two-cameras.txt', (cam + '\n' + cam).encode(), \
        "3: a second camera 'c': the scene already has camera 'c'"
    yield 'material-before-definition.txt', (cam + 'sphere s { material late center 0 0 -3 radius 1 }\n'
                                             'material late { ambient 1 1 1 }\n').encode(), \
        "2: material 'late' is not defined (a material must be defined before it is used)"
    yield 'material-defined-twice.txt', (cam + 'material a { }\nmaterial a { }\n').encode(), \
        "3: material 'a' is defined twice"
    yield 'keyword-against-brace.txt', (cam + 'material{ }\n').encode(), \
        "2: expected a name after 'material', found '{'"
    for n, word in enumerate(('cube', 'Sphere', 'camera2', 'lights', 'spot_light', '42', '-', 'plane_')):
        tok = word.split('{')[0]
        yield 'unknown-%d.txt' % n, (cam + word + ' x { }\n').encode(), \
            "2: expected an entity (%s), found %s" % (ENTITIES, quote(tok.encode()))
    yield 'brace-extra-close.txt', (cam + '}\n').encode(), "2: expected an entity (%s), found '}'" % ENTITIES
    yield 'brace-extra-open.txt', (cam + '{\n').encode(), "2: expected an entity (%s), found '{'" % ENTITIES
    yield 'brace-double-open.txt', (cam + 'material m { {\n}\n').encode(), \
        "2: expected an attribute of material 'm' (%s) or '}', found '{'" % attr_list('material')
    yield 'brace-missing-open.txt', (cam + 'material m ambient 1 1 1 }\n').encode(), \
        "2: expected '{' after 'material m', found 'ambient'"
    yield 'brace-missing-close.txt', (cam + 'material m { ambient 1 1 1\nmaterial n { }\n').encode(), \
        "3: expected an attribute of material 'm' (%s) or '}', found 'material'" % attr_list('material')
    yield 'brace-as-name.txt', (cam + 'material } { }\n').encode(), "2: expected a name after 'material', found '}'"
    long_name = 'n' * 64
    yield 'name-64.txt', (cam + 'material %s { }\n' % long_name).encode(), \
        "2: the name %s is longer than 63 characters" % quote(long_name.encode())
    yield 'name-63-ok-then-error.txt', (cam + 'material %s { }\nsphere s { material %s radius 0 center 1 1 -1 }\n'
                                        % ('n' * 63, 'n' * 63)).encode(), "3: 'radius' must be greater than 0, found 0"
    yield 'attr-name-too-long.txt', (cam + 'material m { }\nsphere s { material %s }\n' % ('q' * 100)).encode(), \
        "3: the name %s after 'material' is longer than 63 characters" % quote(b'q' * 100)
    big = 'x' * (10 * 1024 * 1024)
    yield 'line-10mb-name.txt', (cam + 'material ' + big + ' { }\n').encode(), \
        "2: the name %s is longer than 63 characters" % quote(big.encode())
    yield 'line-10mb-number.txt', (cam + 'material m { ambient ' + '1' * (10 * 1024 * 1024) + ' 1 1 }\n').encode(), \
        "2: expected a number after 'ambient', found %s" % quote(b'1' * 100)
    yield 'line-10mb-keyword.txt', (cam + big + '\n').encode(), \
        "2: expected an entity (%s), found %s" % (ENTITIES, quote(big.encode()))
    rng = random.Random(102)
    seps = set(b' \t\n\r\f\v{}#')
    for n in range(12):
        size = rng.choice([1, 3, 17, 40, 41, 200, 4000])
        data = bytes(b for b in (rng.randrange(256) for _ in range(size * 2)) if b not in seps)[:size]
        if not data:
            data = b'\x00'
        yield 'garbage-%02d.txt' % n, data, "1: expected an entity (%s), found %s" % (ENTITIES, quote(data))
        yield 'garbage-after-camera-%02d.txt' % n, cam.encode() + data, \
            "2: expected an entity (%s), found %s" % (ENTITIES, quote(data))
    yield 'nul-in-number.txt', (cam.encode() + b'material m { ambient 1\x001 1 1 }\n'), \
        "2: expected a number after 'ambient', found '1?1'"
    yield 'nul-in-name.txt', (cam.encode() + b'material m\x00x { }\n'), \
        "2: the name 'm?x' contains a NUL byte"


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    n = 0
    for name, data, _ in cases('../scenes/textures/checker.ppm'):
        if len(data) < 100000:
            with open(os.path.join(out, name), 'wb') as f:
                f.write(data)
            n += 1
    print('%d cases written to %s' % (n, out))


if __name__ == '__main__':
    main()
