#!/usr/bin/env python3
"""Prints the crate's module dependency graph and fails on import cycles.

Nodes are the top-level modules of `src/` (and, inside each, its direct children). An edge
A -> B means a file of A names `crate::B` (or `super::B` from a sibling). Usage:
    python3 scripts/module_graph.py          # graph + cycle check (exit 1 on a cycle)
"""
import os, re, sys
from collections import defaultdict

SRC = os.path.join(os.path.dirname(__file__), "..", "src")

def module_of(rel):
    parts = rel[:-3].split(os.sep)
    if parts[-1] == "mod":
        parts = parts[:-1]
    return parts  # e.g. ["passes", "distant"], ["lib"], ["renderer"]

def main():
    top = defaultdict(set)
    inner = defaultdict(lambda: defaultdict(set))
    for root, _, files in os.walk(SRC):
        for f in files:
            if not f.endswith(".rs"):
                continue
            path = os.path.join(root, f)
            rel = os.path.relpath(path, SRC)
            mod = module_of(rel)
            if mod in (["lib"], ["main"]):
                continue
            text = open(path).read()
            text = re.sub(r"#\[cfg\(test\)\]\s*mod tests \{.*", "", text, flags=re.S)
            for m in re.finditer(r"\bcrate::([a-z_][a-z0-9_]*)(?:::([a-z_][a-z0-9_]*))?", text):
                a, b = m.group(1), m.group(2)
                if a != mod[0]:
                    top[mod[0]].add(a)
                elif len(mod) > 1 and b and b != mod[1]:
                    inner[mod[0]][mod[1]].add(b)
            if len(mod) > 1:
                for m in re.finditer(r"\bsuper::([a-z_][a-z0-9_]*)", text):
                    if m.group(1) != mod[1]:
                        inner[mod[0]][mod[1]].add(m.group(1))
    # Only real child modules count as nodes inside a module (not functions it re-exports).
    for parent, graph in inner.items():
        children = {m[:-3] if m.endswith(".rs") else m for m in os.listdir(os.path.join(SRC, parent))} \
            if os.path.isdir(os.path.join(SRC, parent)) else set()
        for a in list(graph):
            graph[a] = {b for b in graph[a] if b in children}
    cycles = []
    def find_cycles(graph, label):
        nodes = set(graph) | {b for v in graph.values() for b in v}
        state = {}
        stack = []
        def visit(n):
            state[n] = 1
            stack.append(n)
            for m in sorted(graph.get(n, ())):
                if state.get(m) == 1:
                    cycles.append(label + ": " + " -> ".join(stack[stack.index(m):] + [m]))
                elif m not in state:
                    visit(m)
            stack.pop()
            state[n] = 2
        for n in sorted(nodes):
            if n not in state:
                visit(n)
    find_cycles(top, "crate")
    for parent, graph in sorted(inner.items()):
        find_cycles(graph, parent)
    print("crate modules (A -> what A uses):")
    for a in sorted(top):
        print(f"  {a:<12} -> {', '.join(sorted(top[a]))}")
    for parent, graph in sorted(inner.items()):
        edges = [f"{a} -> {', '.join(sorted(bs))}" for a, bs in sorted(graph.items()) if bs]
        if edges:
            print(f"inside {parent}: " + "; ".join(edges))
    if cycles:
        print("import cycles:")
        for c in cycles:
            print("  " + c)
        return 1
    print("no import cycles")
    return 0

sys.exit(main())
