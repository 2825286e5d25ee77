#!/usr/bin/env python3
"""Which library units a cargo command compiles more than once, and which it shares with
another command (docs/build_features.md).

    RUSTC_BOOTSTRAP=1 cargo test --workspace --no-run --unit-graph -Z unstable-options > a.json
    RUSTC_BOOTSTRAP=1 cargo build -p matgraph-preview --unit-graph -Z unstable-options > b.json
    python3 workspace-hack/units.py a.json b.json

prints, per file, the packages with more than one unit, then for each later file the packages
whose units differ from the first file's (a switch between the two commands recompiles them).
A unit is identified by its package, target, mode, features, profile and, recursively, its
dependencies' units: what cargo's fingerprint of it depends on.
"""
import collections
import json
import sys


def units(path):
    graph = json.load(open(path))['units']
    memo = {}

    def ident(i):
        if i not in memo:
            u = graph[i]
            profile = {k: v for k, v in u['profile'].items() if k != 'name'}
            deps = tuple(sorted(ident(d['index']) for d in u['dependencies']))
            memo[i] = hash((u['pkg_id'], u['target']['name'], tuple(u['target']['kind']),
                            u['mode'], tuple(u['features']), json.dumps(profile, sort_keys=True),
                            str(u['platform']), deps))
        return memo[i]

    out = collections.defaultdict(set)
    for i, u in enumerate(graph):
        kinds = u['target']['kind']
        if u['mode'] == 'build' and ('lib' in kinds or 'proc-macro' in kinds):
            out[u['pkg_id'].split('#')[-1]].add(ident(i))
    return out


files = sys.argv[1:]
found = {f: units(f) for f in files}
for f in files:
    twice = sorted(p for p, us in found[f].items() if len(us) > 1)
    print(f'{f}: {len(found[f])} libraries, {len(twice)} compiled more than once:', ' '.join(twice))
for f in files[1:]:
    a, b = found[files[0]], found[f]
    differ = sorted(p for p in a if p in b and not a[p] & b[p])
    print(f'{files[0]} -> {f}: {len(differ)} recompiled:', ' '.join(differ))
