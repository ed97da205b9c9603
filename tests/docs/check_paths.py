#!/usr/bin/env python3
"""The files a page of docs names must exist (docs/architecture.md: the plan of the house).

A named path is a backticked token (outside fenced blocks) or the first word of a line of a
```text block that holds a '/' or ends in a source file's extension: it must be a file or folder
of the source tree, taken from the root, from core/include/gainsched/ (the SDK's and the engine
API's headers) or from core/src/, or else the end of exactly such a path somewhere in the tree
(a file named within its room, `experiment.cpp`). Tokens with a placeholder (`<room>/`), a glob
or a space, and build/ paths, are not paths of the tree.

In the table of the rooms of core/src, a bare lowercase name in a room's row (`sensor_model`) is
a file of that room: core/src/<room>/<name>.cpp or .hpp, its engine header, or an SDK header
(`gainsched/<name>.hpp`, `optimal_control/<name>.hpp`) must exist, unless the name is a plugin's,
a command's or an integrator method's.

--expect-error REGEX (repeatable) turns the check into its own self-test: the errors must be
exactly one match per pattern.
"""

import argparse
import os
import re
import sys
from pathlib import Path

EXTENSIONS = (".hpp", ".cpp", ".h", ".c", ".py", ".sh", ".cmake", ".map", ".yaml", ".md",
              ".txt", ".expected", ".json")
# Integrator methods written without a file of their own (integrator.cpp holds dp45).
METHODS = {"dp45", "dopri5", "cvode_bdf", "cvode_adams", "arkode_erk"}


def tree_paths(root):
    """Every file and folder under root, relative, without build trees and .git."""
    found = set()
    for folder, folders, files in os.walk(root):
        rel = Path(folder).relative_to(root)
        folders[:] = [f for f in folders if f != ".git" and not f.startswith("build")
                      and not (rel == Path(".") and f == "results")]
        for name in folders + files:
            found.add((rel / name).as_posix())
    return found


def named_paths(text):
    """(line number, token) of each backticked token and each first word of a text block."""
    fenced = None
    for number, line in enumerate(text.splitlines(), 1):
        if line.lstrip().startswith("```"):
            fenced = None if fenced is not None else line.strip()[3:]
            continue
        if fenced is not None:
            if fenced.startswith("text") and line.strip():
                yield number, line.split()[0]
            continue
        for token in re.findall(r"`([^`]+)`", line):
            yield number, token


def is_path(token):
    if any(c in token for c in "<>* ()") or token.startswith(("build/", "-", "/", "http")):
        return False
    return "/" in token or token.endswith(EXTENSIONS)


def exists(token, tree):
    stripped = token.rstrip("/")
    for base in ("", "core/include/gainsched/", "core/src/"):
        if base + stripped in tree:
            return True
    return any(p.endswith("/" + stripped) for p in tree)


def room_names(text):
    """(line number, room, name) of each bare lowercase name in the rooms table's rows."""
    in_rooms = False
    for number, line in enumerate(text.splitlines(), 1):
        if line.startswith("## "):
            in_rooms = line.startswith("## The rooms of core/src")
            continue
        match = re.match(r"\| `([a-z_]+)/` \|", line) if in_rooms else None
        if not match:
            continue
        for token in re.findall(r"`([^`]+)`", line):
            if re.fullmatch(r"[a-z][a-z0-9_]*", token):
                yield number, match.group(1), token


def room_file_exists(room, name, tree):
    candidates = [f"core/src/{room}/{name}.cpp", f"core/src/{room}/{name}.hpp",
                  f"core/include/gainsched/engine/{room}/{name}.hpp",
                  f"core/include/gainsched/{name}.hpp",
                  f"core/include/gainsched/{room}/{name}.hpp"]
    if any(c in tree for c in candidates):
        return True
    plugin = any(f"{kind}/{name}" in tree for kind in ("plants", "plugins", "estimators",
                                                        "optimizers"))
    command = f"core/cli/{name}_command.cpp" in tree
    return plugin or command or name in METHODS


def check(root, page, tree):
    text = (root / page).read_text(encoding="utf-8")
    errors = []
    for number, token in named_paths(text):
        if is_path(token) and not exists(token, tree):
            errors.append(f"{page}:{number}: names `{token}`, which is not in the source tree")
    for number, room, name in room_names(text):
        if not room_file_exists(room, name, tree):
            errors.append(f"{page}:{number}: the row of `{room}/` names `{name}`, which is no "
                          f"file of core/src/{room}/, engine/{room}/ or the SDK")
    return errors


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", required=True, type=Path)
    parser.add_argument("--expect-error", action="append", default=[])
    parser.add_argument("pages", nargs="+")
    args = parser.parse_args()
    root = args.source.resolve()
    tree = tree_paths(root)
    errors = []
    for page in args.pages:
        errors += check(root, page, tree)
    if not args.expect_error:
        for error in errors:
            print(error)
        return 1 if errors else 0
    # Self-test: each pattern matches exactly one error, and every error is matched.
    unmatched = [p for p in args.expect_error if sum(bool(re.search(p, e)) for e in errors) != 1]
    extra = [e for e in errors if not any(re.search(p, e) for p in args.expect_error)]
    for p in unmatched:
        print(f"expected exactly one error matching {p!r}")
    for e in extra:
        print(f"unexpected error: {e}")
    print("\n".join(errors) if errors else "(no errors)")
    return 1 if unmatched or extra else 0


if __name__ == "__main__":
    sys.exit(main())
