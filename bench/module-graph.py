#!/usr/bin/env python3
"""Prints which modules of src/ use which (by `crate::a::b` and `super::b` paths, tests
excluded) and exits 1 when two import each other, directly or around a loop: both at the
level of top modules (src/a.rs, src/a/) and of files inside one folder."""
import glob
import re
import sys


def module_of(path):
    parts = path[len("src/"):-len(".rs")].split("/")
    if parts[-1] == "mod":
        parts = parts[:-1]
    return parts


def uses(text, me):
    text = text.split("#[cfg(test)]")[0]
    found = set()
    for m in re.finditer(r"crate::([a-z_]+)(?:::([a-z_]+))?", text):
        found.add((m.group(1), m.group(2)))
    for m in re.finditer(r"\bsuper::([a-z_]+)", text):
        found.add((me[0], m.group(1)) if len(me) > 1 else (m.group(1), None))
    return found


def cycles(graph):
    bad = []
    for start in graph:
        seen, stack = set(), [start]
        while stack:
            for nxt in graph.get(stack.pop(), ()):
                if nxt == start:
                    bad.append(start)
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append(nxt)
    return sorted(set(bad))


tops, files = {}, {}
for path in sorted(glob.glob("src/**/*.rs", recursive=True)):
    me = module_of(path)
    if me in (["lib"], ["main"]):
        continue
    for top, sub in uses(open(path).read(), me):
        if top != me[0]:
            tops.setdefault(me[0], set()).add(top)
        elif len(me) > 1 and sub and sub != me[1] and sub in {module_of(p)[-1] for p in glob.glob(f"src/{top}/*.rs")}:
            files.setdefault(f"{top}/{me[1]}", set()).add(f"{top}/{sub}")

for name, graph in (("modules", tops), ("files", files)):
    for k in sorted(graph):
        print(f"{k} -> {', '.join(sorted(graph[k]))}")
    loops = cycles(graph)
    if loops:
        print(f"{name} in an import loop: {', '.join(loops)}")
        sys.exit(1)
print("no two modules import each other")
