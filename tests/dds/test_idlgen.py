#!/usr/bin/env python3
"""The generator accepts the project's IDL and refuses, naming file:line, what is outside the
subset idl/README.md documents: each case is a small IDL and the text its error must contain."""
import os
import subprocess
import sys
import tempfile

gen, idl = sys.argv[1], sys.argv[2]

GOOD_HEAD = 'module m {\n'
CASES = [
    # (IDL body, expected error fragment, line of the error)
    ('struct A { long x; };', 'must be @final', 2),
    ('@appendable struct A { long x; };', '@appendable is not supported', 2),
    ('@final struct A { long x[3]; };', 'arrays are not supported', 2),
    ('@final struct A { wstring s; };', 'type wstring is not supported', 2),
    ('@final struct A { string<8> s; };', 'bounded strings are not supported', 2),
    ('@final struct A {\n  sequence<double> q; // @cpp(Vec3)\n};', '@cpp(Vec3) is not a known member mapping', 3),
    ('@final struct A {\n  long q; // @cpp(Vec)\n};', '@cpp(Vec) needs sequence<double>', 3),
    ('@final struct A {\n  long q; // @nonsense\n};', 'unknown annotation @nonsense', 3),
    ('@final struct A {\n  octet s; // @enum(Nope)\n};', 'no such enum', 3),
    ('enum E { X, Y };\n@final struct A {\n  E e;\n};', 'use "octet x; // @enum(E)"', 4),
    ('@final struct A {\n  double d; // @link_seq\n};', '@link_seq needs an unsigned long', 3),
    ('@final struct A { @key double d; };', '@key members must be integers or strings', 2),
    ('@final struct A { Missing x; };', "unknown type 'Missing'", 2),
    ('typedef long T;', 'outside the supported IDL subset', 2),
    ('union U switch (long) { case 1: long a; };', 'outside the supported IDL subset', 2),
    ('@final struct A { long x; long x; };', 'repeats a member name', 2),
    ('@final struct A {\n  sequence<long, 2> q; // @cpp(optional)\n};', '@cpp(optional) needs a sequence bounded to 1', 3),
    ('@final struct A { double d; };', 'no member can carry the probe sample index', 2),
]

failures = 0
ok = subprocess.run([sys.executable, gen, '--idl', idl, '--emit', 'check'], capture_output=True, text=True)
if ok.returncode != 0:
    failures += 1
    print('the project IDL was refused:', ok.stderr)
with tempfile.TemporaryDirectory() as d:
    for body, want, line in CASES:
        path = os.path.join(d, 'bad.idl')
        with open(path, 'w') as f:
            f.write(GOOD_HEAD + body + '\n};\n')
        emit = 'probe' if 'probe sample index' in want else 'check'
        r = subprocess.run([sys.executable, gen, '--idl', path, '--idl-name', 'bad.idl', '--emit', emit,
                            '--out', d], capture_output=True, text=True)
        where = f'bad.idl:{line}:'
        if r.returncode == 0 or want not in r.stderr or where not in r.stderr:
            failures += 1
            print(f'FAIL: {body!r}\n  expected {where} ... {want!r}\n  got rc={r.returncode} {r.stderr.strip()!r}')
print(f'idlgen_errors: {len(CASES) + 1} cases, {failures} failed')
sys.exit(1 if failures else 0)
