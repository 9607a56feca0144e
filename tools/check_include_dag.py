#!/usr/bin/env python3
"""Checks that the core modules form a DAG and stay below the service.

  check_include_dag.py [REPO]

Reads every `#include "..."` line of the C++ files under REPO/core (REPO defaults to the
checkout holding this script). A file under core/<a>/ that includes "core/<b>/..." makes an edge
a -> b between modules (a != b). Fails (exit 1), printing each problem, when
  * the module graph has a cycle (printed as core/a -> core/b -> ... -> core/a, with the
    file:line of one include per edge), or
  * a core file includes the service, the client, the wire format or gRPC / protobuf
    ("server/", "client/", "proto/", "shellsmooth/v1/", "grpc", "google/protobuf/").
Prints the module order (lowest first) when there is none; docs/architecture.md draws it.
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
CORE_INCLUDE = re.compile(r"^core/([A-Za-z0-9_]+)/")
FORBIDDEN = ("server/", "client/", "proto/", "shellsmooth/v1/", "grpc", "google/protobuf/")
SOURCE_SUFFIXES = {".h", ".hpp", ".cc", ".cpp"}


def read_edges(repo):
    """Returns ({module: {target: "file:line"}}, [forbidden include problems])."""
    core = repo / "core"
    edges, problems = {}, []
    for path in sorted(core.rglob("*")):
        if path.suffix not in SOURCE_SUFFIXES or not path.is_file():
            continue
        parts = path.relative_to(core).parts
        if len(parts) < 2:
            continue  # a file directly under core/ belongs to no module
        owner = parts[0]
        edges.setdefault(owner, {})
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            header = match.group(1)
            where = f"{path.relative_to(repo)}:{number}"
            if header.startswith(FORBIDDEN):
                problems.append(f"{where}: core/{owner} includes \"{header}\" (core must not "
                                "depend on the service, the client, the wire format or gRPC)")
                continue
            target = CORE_INCLUDE.match(header)
            if target and target.group(1) != owner:
                edges[owner].setdefault(target.group(1), where)
    return edges, problems


def find_cycles(edges):
    """Strongly connected components with more than one module (Tarjan), each as a cycle path."""
    index, low, on_stack, stack, counter, cycles = {}, {}, set(), [], [0], []

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, {})):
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
                cycles.append(cycle_in(sorted(component), edges))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return cycles


def cycle_in(component, edges):
    """One cycle through the first module of a strongly connected component."""
    members = set(component)
    start = component[0]
    path, seen = [start], {start}

    def walk(v):
        for w in sorted(edges.get(v, {})):
            if w == start:
                return True
            if w in members and w not in seen:
                seen.add(w)
                path.append(w)
                if walk(w):
                    return True
                path.pop()
        return False

    walk(start)
    return path + [start]


def topological_order(edges):
    order, done = [], set()

    def visit(v):
        if v in done:
            return
        done.add(v)
        for w in sorted(edges.get(v, {})):
            visit(w)
        order.append(v)

    for v in sorted(edges):
        visit(v)
    return order


def main():
    repo = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent
    edges, problems = read_edges(repo)
    for cycle in find_cycles(edges):
        hops = [f"core/{a} -> core/{b} ({edges[a][b]})" for a, b in zip(cycle, cycle[1:])]
        problems.append("include cycle: " + " -> ".join(f"core/{m}" for m in cycle) +
                        "\n  " + "\n  ".join(hops))
    for p in problems:
        print(p)
    if problems:
        print(f"core include graph: {len(problems)} problem(s)")
        return 1
    print("core modules, lowest first: " + " ".join(topological_order(edges)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
