#!/usr/bin/env python3
"""docs/architecture.md's link tables match the CMake link graph (issue 23).

Reads the libraries of engine/<module>/ and server/<part>/ (skywatch_library
and INTERFACE add_library, their skywatch:: links; *_testing libraries are
test support and left out) and compares them with
  - the engine's module table ("The engine's modules": module, role, links),
  - the server side's picture ("The server side": each folder's `-->` line),
and checks that every link points to a module earlier in the order of
engine/CMakeLists.txt (server: server/CMakeLists.txt, after the engine and
db). Prints one line per difference; exit 1 on any, 2 on unreadable input.

    tests/architecture/check_module_table.py [REPO_ROOT]
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parents[2])


def fail_input(path, problem):
    print(f"{path}: {problem}", file=sys.stderr)
    sys.exit(2)


def cmake_libraries(folder):
    """{target: set of skywatch:: links} of one folder's CMakeLists.txt."""
    path = folder / "CMakeLists.txt"
    text = re.sub(r"#.*", "", path.read_text())
    libs = {}
    for m in re.finditer(r"skywatch_library\(\s*(\w+)(.*?)\)", text, re.S):
        name, body = m.group(1), m.group(2)
        deps = body.split("DEPS", 1)[1] if "DEPS" in body else ""
        libs[name] = set(re.findall(r"skywatch::(\w+)", deps))
    for m in re.finditer(r"add_library\(\s*skywatch_(\w+)\s+INTERFACE\s*\)", text):
        name = m.group(1)
        links = re.search(
            r"target_link_libraries\(\s*skywatch_%s\s+INTERFACE(.*?)\)" % name, text, re.S)
        libs[name] = set(re.findall(r"skywatch::(\w+)", links.group(1))) if links else set()
    return {n: d for n, d in libs.items() if not n.endswith("_testing")}


def foreach_order(path, var):
    m = re.search(r"foreach\(%s ([^)]*)\)" % var, path.read_text())
    if not m:
        fail_input(path, f"no foreach({var} ...) listing the order")
    return m.group(1).split()


def strip_parentheses(text):
    while True:
        stripped = re.sub(r"\([^()]*\)", "", text)
        if stripped == text:
            return text
        text = stripped


def doc_section(doc, title):
    m = re.search(r"^## %s\n(.*?)(?=^## )" % re.escape(title), doc, re.S | re.M)
    if not m:
        fail_input("docs/architecture.md", f"no section '## {title}'")
    return m.group(1)


def engine_table(doc):
    rows = {}
    for line in doc_section(doc, "The engine's modules").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or not cells[0].startswith("`"):
            continue
        target = re.search(r"`skywatch::(\w+)`", cells[0])
        name = target.group(1) if target else cells[0].strip("`")
        links = strip_parentheses(cells[2])
        rows[name] = set() if links.strip() == "-" else {
            w.split()[0].strip("`") for w in links.split(",") if w.strip()}
    return rows


def server_picture(doc):
    """{folder: set of links} from the `-->` lines of the server side's picture."""
    fence = re.search(r"```\n(.*?)```", doc_section(doc, "The server side"), re.S).group(1)
    blocks, name = {}, None
    for line in fence.splitlines():
        head = re.match(r"^ (\w+)/\s", line)
        if head:
            name = head.group(1)
            blocks[name] = ""
            line = line[head.end():]
        if name is not None:
            blocks[name] += " " + line.strip(" |")
    links = {}
    for name, text in blocks.items():
        if "-->" not in text or name == "cli":  # cli: an executable, its lines name commands
            continue
        text = strip_parentheses(text.split("-->", 1)[1])
        words = set()
        for item in re.split(r"[,;]", text.replace("engine:", "")):
            item = item.strip()
            if item:
                words.add(item.split()[0].replace("engine/", ""))
        links[name] = {w for w in words if not w.startswith("lib")}  # external libraries
    return links


def main():
    problems = []
    doc = (root / "docs/architecture.md").read_text()

    engine_order = foreach_order(root / "engine/CMakeLists.txt", "module")
    server_order = foreach_order(root / "server/CMakeLists.txt", "part")
    position, graph, folder_of = {}, {}, {}
    for folder in engine_order + ["db"] + server_order:
        base = root / ("engine" if folder in engine_order else "server" if folder in server_order
                       else "") / folder
        if not (base / "CMakeLists.txt").exists():
            continue
        for name, deps in cmake_libraries(base).items():  # in file order
            position[name] = len(position)
            graph[name] = deps
            folder_of[name] = folder

    for name, deps in graph.items():
        for dep in sorted(deps):
            if dep not in position:
                problems.append(f"{name} links skywatch::{dep}, which is no library here")
            elif position[dep] >= position[name]:
                problems.append(f"{name} links {dep}, which comes after it in the layer order")

    def compare(kind, documented, names):
        for name in names:
            if name not in documented:
                problems.append(f"{kind}: {name} is a library but not in docs/architecture.md")
                continue
            have, said = graph[name], documented[name]
            for dep in sorted(have - said):
                problems.append(f"{kind}: {name} links {dep} (CMake), the document does not say so")
            for dep in sorted(said - have):
                problems.append(f"{kind}: the document says {name} links {dep}, CMake does not")
        for name in sorted(set(documented) - set(names)):
            problems.append(f"{kind}: the document lists {name}, which is no library")

    compare("engine table", engine_table(doc),
            [n for n in graph if folder_of[n] in engine_order])
    compare("server picture", server_picture(doc),
            [n for n in graph if folder_of[n] in server_order or n == "db"])

    for p in problems:
        print(p)
    if not problems:
        print(f"docs/architecture.md matches the links of {len(graph)} libraries")
    return 1 if problems else 0


sys.exit(main())
