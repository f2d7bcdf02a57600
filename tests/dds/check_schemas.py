#!/usr/bin/env python3
"""Validates the JSON of every message type's probe samples against the type's generated JSON
Schema (draft 2020-12) with the jsonschema module: the schemas are real schemas, and to_json
produces what they promise. Exit 77 (ctest: skipped) if jsonschema is not installed."""
import json
import subprocess
import sys

try:
    import jsonschema
except ImportError:
    print('msg_schemas: the python3 jsonschema module is missing: skipped')
    sys.exit(77)

out = subprocess.run([sys.argv[1]], check=True, capture_output=True, text=True).stdout
types = json.loads(out)
failures = 0
for name, t in types.items():
    schema = t['schema']
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    for i, sample in enumerate(t['samples']):
        for err in validator.iter_errors(sample):
            failures += 1
            print(f'{name} sample {i}: {err.json_path}: {err.message}')
    # The schema is not vacuous: a sample with an unknown member and one missing a member fail.
    bad = dict(t['samples'][0], not_a_member=1)
    if validator.is_valid(bad):
        failures += 1
        print(f'{name}: schema accepts an unknown member')
    first = next(iter(t['samples'][0]))
    missing = {k: v for k, v in t['samples'][0].items() if k != first}
    if validator.is_valid(missing):
        failures += 1
        print(f'{name}: schema accepts a sample without {first!r}')
print(f'msg_schemas: {len(types)} types, {sum(len(t["samples"]) for t in types.values())} samples, '
      f'{failures} failures')
sys.exit(1 if failures else 0)
