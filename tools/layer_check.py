#!/usr/bin/env python3
"""Declared dependencies = existing ones, in the layer order of docs/architecture.md.

For each stage folder src/unshake/<stage>/ it derives the stages its library sources (*.h, *.cc
other than *_test.cc) include (`#include "unshake/<other>/..."`) and the stages its tests
(*_test.cc) include, and compares them with
  (a) the stage's CMakeLists.txt: the unshake_* libraries in DEPS must be exactly the stages the
      library includes, and those in TEST_DEPS exactly the stages only its tests include (for the
      CLI, `exe`, the unshake_* libraries in target_link_libraries(unshake ...));
  (b) the layer table of docs/architecture.md: a stage's library may include only stages with a
      smaller number in the table; its tests may also use a stage further down whose library does
      not use this stage, directly or not (calib's tests blur with sim): no cycle either way. The
      subdirectories of src/unshake/CMakeLists.txt come in the table's order.
`testing` (the test helpers, linked into every test binary) is no stage: library sources may not
include it. Prints one line per difference and exits 1 if there is any; stdlib only.

usage: tools/layer_check.py [repository root, default: this file's parent folder's parent]
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"unshake/([A-Za-z0-9_]+)/', re.M)
TEST_HELPERS = "testing"


def table_order(architecture_md):
    """Stage names in the order of the layer table (rows `| <n> | <stage> | ...`)."""
    order = []
    for line in architecture_md.read_text().splitlines():
        m = re.match(r"^\|\s*(\d+)\s*\|\s*([a-z_]+)\s*\|", line)
        if m:
            order.append(m.group(2))
    return order


def included_stages(files, own):
    stages = set()
    for f in files:
        stages.update(INCLUDE.findall(f.read_text(errors="replace")))
    stages.discard(own)
    return stages


def strip_comments(cmake_text):
    return "\n".join(line.split("#", 1)[0] for line in cmake_text.splitlines())


def declared(cmake_file, stage):
    """(DEPS, TEST_DEPS) stages named as unshake_<stage> in the stage's CMakeLists.txt."""
    text = strip_comments(cmake_file.read_text()) if cmake_file.exists() else ""

    def stages_in(words):
        return {w[len("unshake_"):] for w in words if w.startswith("unshake_")}

    m = re.search(r"unshake_add_stage\(\s*" + stage + r"\b([^)]*)\)", text)
    if m:
        words = m.group(1).split()
        deps, test_deps, section = [], [], None
        for w in words:
            if w in ("DEPS", "TEST_DEPS"):
                section = w
            elif section == "DEPS":
                deps.append(w)
            elif section == "TEST_DEPS":
                test_deps.append(w)
        return stages_in(deps), stages_in(test_deps)
    links = set()
    for m in re.finditer(r"target_link_libraries\(\s*unshake\s+([^)]*)\)", text):
        links |= stages_in(m.group(1).split())
    return links, set()


def subdirectory_order(cmake_file):
    return re.findall(r"^\s*add_subdirectory\(\s*([a-z_]+)\s*\)", cmake_file.read_text(), re.M)


def check(root):
    src = root / "src" / "unshake"
    order = table_order(root / "docs" / "architecture.md")
    rank = {s: i for i, s in enumerate(order)}
    problems = []
    folders = sorted(p.name for p in src.iterdir() if p.is_dir() and p.name != TEST_HELPERS)
    for stage in folders:
        if stage not in rank:
            problems.append(f"{stage}: a folder in src/unshake but no row of docs/architecture.md")
    for stage in order:
        if stage not in folders:
            problems.append(f"{stage}: a row of docs/architecture.md but no folder in src/unshake")
    if [s for s in subdirectory_order(src / "CMakeLists.txt") if s in rank] != order:
        problems.append("src/unshake/CMakeLists.txt: add_subdirectory order is not the table's")

    graph = {}  # stage -> the stages its library includes
    tests_of = {}  # stage -> the stages only its tests include
    for stage in folders:
        folder = src / stage
        sources = sorted(list(folder.glob("*.h")) + list(folder.glob("*.cc")))
        lib = [f for f in sources if not f.name.endswith("_test.cc")]
        tests = [f for f in sources if f.name.endswith("_test.cc")]
        uses = included_stages(lib, stage)
        test_uses = included_stages(tests, stage) - uses - {TEST_HELPERS}
        deps, test_deps = declared(folder / "CMakeLists.txt", stage)
        where = f"src/unshake/{stage}/CMakeLists.txt"

        if TEST_HELPERS in uses:
            problems.append(f"{stage}: library sources include unshake/{TEST_HELPERS}/ (tests only)")
            uses.discard(TEST_HELPERS)
        for s in sorted(uses - deps):
            problems.append(f"{where}: {stage} includes {s} but does not link unshake_{s}")
        for s in sorted(deps - uses):
            problems.append(f"{where}: {stage} links unshake_{s} but includes nothing of {s}")
        for s in sorted(test_uses - test_deps):
            problems.append(f"{where}: {stage}'s tests include {s}; TEST_DEPS lacks unshake_{s}")
        for s in sorted(test_deps - test_uses):
            problems.append(f"{where}: TEST_DEPS has unshake_{s}; {stage}'s tests include no {s}"
                            " beyond the library's own")
        graph[stage] = uses
        if stage in rank:
            for s in sorted(uses):
                if s in rank and rank[s] >= rank[stage]:
                    problems.append(f"{stage} (layer {rank[stage] + 1}) includes {s} "
                                    f"(layer {rank[s] + 1}): not above it in docs/architecture.md")
        tests_of[stage] = test_uses
    for stage, test_uses in tests_of.items():
        for s in sorted(test_uses):
            if stage in closure(graph, s):
                problems.append(f"{stage}'s tests include {s}, whose library uses {stage}: a cycle")
    return problems


def closure(graph, stage):
    """The stages stage's library uses, directly or through others."""
    seen, todo = set(), [stage]
    while todo:
        for s in graph.get(todo.pop(), ()):
            if s not in seen:
                seen.add(s)
                todo.append(s)
    return seen


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    problems = check(root.resolve())
    for p in problems:
        print(p)
    if problems:
        print(f"layer_check: {len(problems)} difference(s) between includes, CMake and the table")
        return 1
    print("layer_check: CMake dependencies = include graph, in the layer order")
    return 0


if __name__ == "__main__":
    sys.exit(main())
