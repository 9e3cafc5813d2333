#!/usr/bin/env python3
"""Independent check of vsr_msgs against rosbags' typesystem and CDR serializer.

Called by msgs/tests/cdr_rosbags.rs with a JSON file of samples that the Rust crate serialized:
  [{"type": "vsr_msgs/msg/Gait", "value": {...serde_json...}, "cdr": "<hex>", "definition": "..."}]

It checks that
  1. every msgs/msg/*.msg and msgs/srv/*.srv file parses (a .srv is split at its `---` line into
     <Srv>_Request and <Srv>_Response, as rosidl does),
  2. our copies of the standard definitions (msgs/deps/) have the field layout of the chosen
     rosbags store (an independent, generated record of the real ROS distro),
  3. every sample's rosbag2 `ros2msg` definition parses and agrees with those layouts,
  4. the object built from the sample's JSON value (field names must match the .msg exactly)
     serializes with rosbags to exactly the bytes Rust produced, and rosbags decodes Rust's bytes.
Prints one line per check and exits non-zero on any failure.
"""
import argparse
import json
import pathlib
import sys

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.msg import normalize_msgtype

BASE, NAME, ARRAY, SEQUENCE = 1, 2, 3, 4
NP = {
    'bool': np.bool_, 'byte': np.uint8, 'char': np.uint8, 'int8': np.int8, 'uint8': np.uint8,
    'int16': np.int16, 'uint16': np.uint16, 'int32': np.int32, 'uint32': np.uint32,
    'int64': np.int64, 'uint64': np.uint64, 'float32': np.float32, 'float64': np.float64,
}
DUMMY = 'structure_needs_at_least_one_member'
failures = []


def fail(msg):
    failures.append(msg)
    print('FAIL', msg)


def fields_of(defs, name):
    return [(f[0], _norm(f[1])) for f in defs[name][1] if f[0] != DUMMY]


def _norm(desc):
    kind, arg = int(desc[0]), desc[1]
    if kind in (ARRAY, SEQUENCE):
        return (kind, (_norm(arg[0]), arg[1]))
    return (kind, arg)


def split_srv(text):
    lines = text.split('\n')
    for i, line in enumerate(lines):
        if line.strip() == '---':
            return '\n'.join(lines[:i]) + '\n', '\n'.join(lines[i + 1:])
    raise ValueError('no --- line')


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--store', default='ros2_jazzy')
    ap.add_argument('--msgs', required=True, help='the msgs/ package directory')
    ap.add_argument('samples')
    args = ap.parse_args()
    store = get_typestore(Stores(args.store))
    pkg = pathlib.Path(args.msgs)

    # 1. our .msg / .srv files
    ours = {}
    for path in sorted((pkg / 'msg').glob('*.msg')):
        try:
            ours.update(get_types_from_msg(path.read_text(), f'vsr_msgs/msg/{path.stem}'))
            print('ok   parse', path.name)
        except Exception as e:  # noqa: BLE001 - report every file
            fail(f'parse {path.name}: {e}')
    for path in sorted((pkg / 'srv').glob('*.srv')):
        try:
            req, resp = split_srv(path.read_text())
            # rosidl resolves a .srv's relative types to vsr_msgs/msg/; rosbags (which has no
            # .srv parser) would resolve them against the name, so parse each half as a msg of
            # vsr_msgs/msg and file it under rosbags' name for srv types, vsr_msgs/srv/msg/X.
            for half, text in (('Request', req), ('Response', resp)):
                parsed = get_types_from_msg(text, f'vsr_msgs/msg/{path.stem}_{half}')
                ours[f'vsr_msgs/srv/msg/{path.stem}_{half}'] = parsed.popitem()[1]
            print('ok   parse', path.name)
        except Exception as e:  # noqa: BLE001
            fail(f'parse {path.name}: {e}')
    if len(ours) < 8 + 2 * 6:
        fail(f'expected at least 20 vsr_msgs types, parsed {len(ours)}')
    store.register(ours)

    # 2. our copies of standard definitions against the store's
    for path in sorted((pkg / 'deps').glob('*/msg/*.msg')):
        name = f'{path.parent.parent.name}/msg/{path.stem}'
        try:
            parsed = get_types_from_msg(path.read_text(), name)
        except Exception as e:  # noqa: BLE001
            fail(f'parse deps {name}: {e}')
            continue
        if name not in store.fielddefs:
            print(f'skip layout {name}: not in {args.store}')
            continue
        if fields_of(parsed, name) != fields_of(store.fielddefs, name):
            fail(f'layout {name}: ours {fields_of(parsed, name)} != {args.store} '
                 f'{fields_of(store.fielddefs, name)}')
        else:
            print(f'ok   layout {name} == {args.store}')

    samples = json.loads(pathlib.Path(args.samples).read_text())
    seen = set()
    for s in samples:
        t = s['type']
        name = normalize_msgtype(t)
        # 3. the rosbag2 schema text
        try:
            defs = get_types_from_msg(s['definition'], t)
        except Exception as e:  # noqa: BLE001
            fail(f'definition of {t} does not parse: {e}')
            continue
        new = {k: v for k, v in defs.items() if k not in store.fielddefs}
        for k in defs:
            if k in store.fielddefs and fields_of(defs, k) != fields_of(store.fielddefs, k):
                fail(f'definition of {t}: {k} differs from the .msg layout')
        if new:
            store.register(new)
        # 4. bytes
        try:
            obj = build(store, name, s['value'], t)
            theirs = bytes(store.serialize_cdr(obj, name))
        except Exception as e:  # noqa: BLE001
            fail(f'{t}: cannot build/serialize with rosbags: {type(e).__name__}: {e}')
            continue
        mine = bytes.fromhex(s['cdr'])
        if theirs != mine:
            fail(f'{t}: CDR differs\n  rust    {mine.hex()}\n  rosbags {theirs.hex()}')
            continue
        try:
            back = store.deserialize_cdr(mine, name)
            if bytes(store.serialize_cdr(back, name)) != mine:
                fail(f'{t}: rosbags decode/re-encode of the Rust bytes differs')
                continue
        except Exception as e:  # noqa: BLE001
            fail(f'{t}: rosbags cannot decode the Rust bytes: {e}')
            continue
        seen.add(t)
        print(f'ok   cdr {t} ({len(mine)} bytes)')

    print(f'{len(seen)} types byte-identical, {len(failures)} failures')
    return 1 if failures else 0


def build(store, name, value, path):
    if not isinstance(value, dict):
        raise TypeError(f'{path}: expected an object, got {value!r}')
    fields = store.fielddefs[name][1]
    names = {f[0] for f in fields}
    keys = set(value) - {DUMMY}
    if keys != names - {DUMMY}:
        raise KeyError(f'{path}: Rust fields {sorted(keys)} != .msg fields {sorted(names)}')
    kw = {f: conv(store, d, value[f], f'{path}.{f}') for f, d in fields if f in value}
    return store.types[name](**kw)


def conv(store, desc, v, path):
    kind, arg = int(desc[0]), desc[1]
    if kind == BASE:
        return v
    if kind == NAME:
        return build(store, arg, v, path)
    sub, n = arg
    if kind == ARRAY and len(v) != n:
        raise ValueError(f'{path}: array of {len(v)} for [{n}]')
    if int(sub[0]) == BASE and sub[1][0] != 'string':
        return np.array(v, dtype=NP[sub[1][0]])
    return [conv(store, sub, x, f'{path}[{i}]') for i, x in enumerate(v)]


if __name__ == '__main__':
    sys.exit(main())
