#!/usr/bin/env python3
"""Open a vsr bag with independent readers and check it against what the writer reported.

Usage: check_bag.py BAG_DIR EXPECT.json
EXPECT: {"counts": {topic: n, ...},            # every channel, service events included
         "first": {topic: <json of the first message>, ...},   # optional spot checks
         "event_kinds": {topic: [event_type, ...]},            # optional, in log order
         "event_kind_counts": {topic: {"0": n, ...}},          # optional, in any order; only
                                                               # the kinds given are checked
         "complete_calls": {topic: n},      # optional, calls (client gid, sequence number)
                                            # with all four events, client and server side
         "qos": {topic: {"depth", "reliability", "durability", "history"}},  # optional, rmw ints
         "version": 9, "ros_distro": "jazzy"}
Readers:
  1. rosbags.rosbag2.Reader: opens the directory (metadata.yaml + mcap), per-connection counts,
     metadata version, QoS parsed from metadata.yaml.
  2. rosbags.highlevel.AnyReader: decodes every non-service-event message from the bag's own
     schemas; counts; compares the first message of each topic with the expected JSON.
  3. mcap + mcap_ros2 DecoderFactory: iter_decoded_messages over the non-event topics; counts.
  4. Service events: rosbags typestore built from each event channel's own ros2msg schema
     (AnyReader cannot: it mangles pkg/srv/X_Event); decodes every event, checks kinds.
Prints one line per check, then "N passed, M failed"; exits 1 on any failure.
"""
import dataclasses
import json
import math
import pathlib
import sys
from collections import Counter

import numpy as np

passed = 0
failed = 0


def check(ok, what):
    global passed, failed
    if ok:
        passed += 1
        print('PASS', what)
    else:
        failed += 1
        print('FAIL', what)
    return ok


def to_py(v):
    if dataclasses.is_dataclass(v):
        return {f.name: to_py(getattr(v, f.name)) for f in dataclasses.fields(v)
                if f.name != '__msgtype__'}
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [to_py(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def same(a, b, path=''):
    """Deep compare decoded value a with expected JSON b; returns a difference or None."""
    if isinstance(b, dict):
        if not isinstance(a, dict):
            return f'{path}: {a!r} is not a message'
        for k, bv in b.items():
            if k not in a:
                return f'{path}.{k}: missing'
            d = same(a[k], bv, f'{path}.{k}')
            if d:
                return d
        return None
    if isinstance(b, list):
        if not isinstance(a, list) or len(a) != len(b):
            return f'{path}: {a!r} != {b!r}'
        for i, (x, y) in enumerate(zip(a, b)):
            d = same(x, y, f'{path}[{i}]')
            if d:
                return d
        return None
    if isinstance(b, float) or isinstance(a, float):
        # f32 fields come back widened; compare in f32 precision when they differ
        if a == b or (isinstance(a, (int, float)) and math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-7)):
            return None
        return f'{path}: {a!r} != {b!r}'
    return None if a == b else f'{path}: {a!r} != {b!r}'


def main():
    bag = pathlib.Path(sys.argv[1])
    expect = json.loads(pathlib.Path(sys.argv[2]).read_text())
    counts = expect['counts']
    event_topics = {t for t in counts if t.endswith('/_service_event')}
    plain_topics = [t for t in counts if t not in event_topics]

    # 1. rosbags Reader
    from rosbags.rosbag2 import Reader
    try:
        with Reader(bag) as r:
            from ruamel.yaml import YAML
            meta = YAML(typ='safe').load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
            check(True, f'rosbags.Reader opened {bag.name} (metadata version {meta["version"]})')
            if 'version' in expect:
                check(meta['version'] == expect['version'],
                      f'metadata version {meta["version"]} == {expect["version"]}')
            if 'ros_distro' in expect:
                check(r.ros_distro == expect['ros_distro'], f'rosbags.Reader ros_distro {r.ros_distro!r}')
            check(r.duration == meta['duration']['nanoseconds'] + 1,
                  f'rosbags.Reader duration {r.duration} (metadata + 1 ns, rosbags convention)')
            got = Counter()
            for conn, _t, _raw in r.messages():
                got[conn.topic] += 1
            check(dict(got) == {t: n for t, n in counts.items() if n}, f'rosbags.Reader counts {dict(got)}')
            check(r.message_count == sum(counts.values()),
                  f'rosbags.Reader message_count {r.message_count} == {sum(counts.values())}')
            for conn in r.connections:
                qos = conn.ext.offered_qos_profiles
                want = expect.get('qos', {}).get(conn.topic)
                if want is None:
                    check(len(qos) == 1, f'rosbags.Reader parsed the QoS of {conn.topic}')
                    continue
                got_q = qos and {'depth': qos[0].depth, 'reliability': qos[0].reliability.value,
                                 'durability': qos[0].durability.value, 'history': qos[0].history.value}
                check(len(qos) == 1 and got_q == want, f'rosbags.Reader QoS of {conn.topic}: {got_q} == {want}')
    except Exception as e:  # noqa: BLE001
        check(False, f'rosbags.Reader: {type(e).__name__}: {e}')

    # 2. rosbags AnyReader
    from rosbags.highlevel import AnyReader
    try:
        with AnyReader([bag]) as ar:
            conns = [c for c in ar.connections if c.topic in plain_topics]
            got = Counter()
            firsts = {}
            # (no connections at all would mean "every connection" to rosbags, service events too)
            for conn, _t, raw in ar.messages(connections=conns) if conns else []:
                msg = ar.deserialize(raw, conn.msgtype)
                got[conn.topic] += 1
                firsts.setdefault(conn.topic, to_py(msg))
            want = {t: counts[t] for t in plain_topics if counts[t]}
            check(dict(got) == want, f'AnyReader decoded {dict(got)} == {want}')
            for t, v in expect.get('first', {}).items():
                if t in firsts:
                    d = same(firsts[t], v, t)
                    check(d is None, f'AnyReader first message of {t} equals what Rust wrote' + (f' ({d})' if d else ''))
    except Exception as e:  # noqa: BLE001
        check(False, f'AnyReader: {type(e).__name__}: {e}')

    # 3. mcap + mcap_ros2
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    files = sorted(bag.glob('*.mcap'))
    try:
        got = Counter()
        for f in files:
            with open(f, 'rb') as fh:
                reader = make_reader(fh, decoder_factories=[DecoderFactory()])
                header = reader.get_header()
                check(header.profile == 'ros2', f'mcap header profile {header.profile!r}')
                for _s, ch, _m, _d in reader.iter_decoded_messages(topics=plain_topics):
                    got[ch.topic] += 1
        want = {t: counts[t] for t in plain_topics if counts[t]}
        check(dict(got) == want, f'mcap_ros2 decoded {dict(got)} == {want}')
    except Exception as e:  # noqa: BLE001
        check(False, f'mcap_ros2: {type(e).__name__}: {e}')

    # 4. service events, decoded with rosbags from their own schemas
    if event_topics:
        from rosbags.typesys import Stores, get_types_from_msg, get_typestore
        from rosbags.typesys.msg import normalize_msgtype
        try:
            with AnyReader([bag]) as ar:
                store = get_typestore(Stores.EMPTY)
                kinds = {}
                for conn in ar.connections:
                    if conn.topic not in event_topics:
                        continue
                    types = get_types_from_msg(conn.msgdef.data, conn.msgtype)
                    store.register({k: v for k, v in types.items() if k not in store.fielddefs})
                n = Counter()
                calls = {}  # topic -> (client gid, sequence number) -> kinds
                conns = [c for c in ar.connections if c.topic in event_topics]
                for conn, _t, raw in ar.messages(connections=conns):
                    ev = store.deserialize_cdr(raw, normalize_msgtype(conn.msgtype))
                    n[conn.topic] += 1
                    kinds.setdefault(conn.topic, []).append(int(ev.info.event_type))
                    key = (bytes(int(x) for x in ev.info.client_gid), int(ev.info.sequence_number))
                    calls.setdefault(conn.topic, {}).setdefault(key, set()).add(int(ev.info.event_type))
                    has_req, has_resp = len(ev.request) == 1, len(ev.response) == 1
                    if ev.info.event_type in (0, 1) and not has_req or ev.info.event_type in (2, 3) and not has_resp:
                        check(False, f'{conn.topic}: event {ev.info.event_type} lacks its payload')
                want = {t: counts[t] for t in event_topics if counts[t]}
                check(dict(n) == want, f'service events decoded {dict(n)} == {want}')
                for t, k in expect.get('event_kinds', {}).items():
                    check(kinds.get(t) == k, f'event kinds of {t}: {kinds.get(t)} == {k}')
                for t, want in expect.get('event_kind_counts', {}).items():
                    # only the kinds listed are checked (exactly); the others are printed
                    allk = {str(k): v for k, v in sorted(Counter(kinds.get(t, [])).items())}
                    want = {str(k): v for k, v in sorted(want.items())}
                    got = {k: allk.get(k, 0) for k in want}
                    check(got == want, f'event kind counts of {t} (0 REQUEST_SENT, 1 REQUEST_RECEIVED, '
                                       f'2 RESPONSE_SENT, 3 RESPONSE_RECEIVED): {got} == {want} (all: {allk})')
                for t, want in expect.get('complete_calls', {}).items():
                    c = calls.get(t, {})
                    got = sum(1 for k in c.values() if k == {0, 1, 2, 3})
                    check(got == want, f'{t}: {got} of {len(c)} calls have all four events '
                                       f'(client and server side), want {want}')
        except Exception as e:  # noqa: BLE001
            check(False, f'service events: {type(e).__name__}: {e}')

    print(f'{passed} passed, {failed} failed')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
