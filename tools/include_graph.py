#!/usr/bin/env python3
"""The library's layering, read from its `#include "plumb/<folder>/..."` lines and its private
`#include "<folder>/..."` ones (src/'s internal headers).

    include_graph.py SOURCE_DIR   exit 1, naming each offending file and include, when
                                  detect/ includes calib/ or stage folders include each other
                                  in a cycle (of any length), or a stage with a fixed
                                  upstream (ALLOWED) includes another folder

Data flows one way (log -> samples -> still intervals -> poses -> fit -> model -> report): a
stage reads only what lies upstream of it, so the folders' include graph must have no cycle.
detect/ is named on its own because calib/ builds on it: a detect/ -> calib/ include is the
first step of a cycle even before calib/ includes detect/ back (CTest: lint.IncludeGraph)."""
import os
import re
import sys

STAGES = ("core models io formats detect calib noise plan capture track eval sim report options view "
          "history").split()
# Stages whose upstream is fixed: the only folders each may include. history/ keeps the
# calibrations that calib/ produces, so it reads calib/'s results and what they are made of.
ALLOWED = {"history": ("core", "models", "io", "calib")}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](?:plumb/)?([A-Za-z0-9_]+)/[^">]+[">]')


def edges_of(source_dir):
    """{(from, to): [(file, line number, include text)]} between different stage folders."""
    edges = {}
    for top in ("include/plumb", "src"):
        root = os.path.join(source_dir, top)
        for dirpath, _, files in os.walk(root):
            rel = os.path.relpath(dirpath, root).split(os.sep)
            if rel[0] not in STAGES:
                continue
            for name in sorted(files):
                if not name.endswith((".hpp", ".cpp", ".h")):
                    continue
                path = os.path.join(dirpath, name)
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, text in enumerate(f, 1):
                        m = INCLUDE.match(text)
                        if m and m.group(1) in STAGES and m.group(1) != rel[0]:
                            shown = os.path.relpath(path, source_dir)
                            edges.setdefault((rel[0], m.group(1)), []).append(
                                (shown, number, text.strip()))
    return edges


def cycles(edges):
    """The strongly connected components of more than one folder (Tarjan's algorithm)."""
    graph = {s: sorted({b for (a, b) in edges if a == s}) for s in STAGES}
    index, low, on_stack, stack, out = {}, {}, set(), [], []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component, key=STAGES.index))

    for v in STAGES:
        if v not in index:
            visit(v)
    return out


def shortest_cycle(edges, component):
    """The shortest cycle through the component's folders, as [a, b, ..., a]."""
    members = set(component)
    best = None
    for start in component:
        paths, frontier = {start: [start]}, [start]
        while frontier and (best is None or len(paths[frontier[0]]) + 1 < len(best)):
            nxt = []
            for v in frontier:
                for (a, b) in edges:
                    if a != v or b not in members:
                        continue
                    if b == start:
                        cycle = paths[v] + [start]
                        if best is None or len(cycle) < len(best):
                            best = cycle
                    elif b not in paths:
                        paths[b] = paths[v] + [b]
                        nxt.append(b)
            frontier = nxt
    return best


def report(edges, pairs):
    for pair in pairs:
        for path, number, text in edges[pair]:
            print(f"  {path}:{number}: {text}   ({pair[0]}/ -> {pair[1]}/)")


def main():
    source_dir = sys.argv[1] if len(sys.argv) > 1 else "."
    edges = edges_of(source_dir)
    failed = False
    if ("detect", "calib") in edges:
        failed = True
        print("detect/ includes calib/ (calib/ builds on detect/; move what detect/ needs "
              "upstream, e.g. to core/):")
        report(edges, [("detect", "calib")])
    for stage, allowed in ALLOWED.items():
        extra = sorted(pair for pair in edges if pair[0] == stage and pair[1] not in allowed)
        if extra:
            failed = True
            print(f"{stage}/ includes what lies outside its upstream ({', '.join(allowed)}):")
            report(edges, extra)
    for component in cycles(edges):
        failed = True
        cycle = shortest_cycle(edges, component)
        print("stage folders include each other in a cycle: " + " -> ".join(cycle) +
              f" (the cycle joins {', '.join(component)})")
        report(edges, list(zip(cycle, cycle[1:])))
    if failed:
        return 1
    print(f"include graph: {len(edges)} folder dependencies among {len(STAGES)} stages, no cycle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
