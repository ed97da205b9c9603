#!/usr/bin/env python3
"""The settings tables of the docs against the keys the code accepts.

  check_settings_tables.py --source DIR --settings-keys EXE [--tables PAGE]... [--paths PATH...]
                           [--expect-error REGEX]...

The code's list is what its ConfigNode::allow_only() calls allow, recorded by EXE
(tests/docs/settings_keys.cpp) while it loads every example experiment, every complete
experiment block of the pages, and the experiments of tests/docs/settings_coverage/ (which reach
the sections no example uses). The docs' list is every settings table of the pages (default
docs/experiment-files.md and docs/training.md). Both directions are checked:
  * a key a table lists must be accepted by the code at that place;
  * a key the code accepts must be in a table, or, for a small nested mapping without its own
    table (`bounds: {kp: ..., tau_i: ..., tau_d: ...}`), named in the row of its parent key.
Every error names the key, the key path and the table (page:line, heading).
"""

import argparse
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from docs_blocks import read_blocks  # noqa: E402
from expected_errors import report_expected  # noqa: E402

DEFAULT_PAGES = ["docs/experiment-files.md", "docs/training.md"]

# Where each settings table's keys live, as key paths ('.' is the top level, '*' any name,
# '[]' any element, 'controller:<plugin>' a controller's settings). A table is found by its
# heading and, where a heading has several tables, by the line that introduces it.
TABLE_PATHS = [
    ("Top level", None, ["."]),
    ("`plant`", None, ["plant"]),
    ("`integrator`", None, ["integrator", "analysis.steady_state.integrator", "analysis.rga.integrator"]),
    ("`loop`", None, ["loop"]),
    ("`scenarios`", None, ["scenarios.*"]),
    ("`controllers` and `controller_defaults`", None, ["controllers.*"]),
    ("Settings of the `pid` controller", "Each entry of `loops`", ["controller:pid.loops[]"]),
    ("Settings of the `pid` controller", None, ["controller:pid"]),
    ("Settings of the `cirl` controller", None, ["controller:cirl"]),
    ("Settings of the `mlp` controller", None, ["controller:mlp"]),
    ("`observation` and `network`", None, ["controller:cirl", "controller:mlp"]),
    ("Settings of the `gain_table` controller", None, ["controller:gain_table"]),
    ("Settings of the `nmpc` controller", None, ["controller:nmpc"]),
    ("Settings of the `open_loop` controller", None, ["controller:open_loop"]),
    ("`simulate`", None, ["simulate"]),
    ("`run`", None, ["run"]),
    ("`analysis`", "Keys common to both", ["analysis.steady_state", "analysis.rga"]),
    ("`analysis`", "`steady_state` also takes", ["analysis.steady_state"]),
    ("`analysis`", "`rga` also takes", ["analysis.rga"]),
    ("The `training:` section of a controller", None, ["controllers.*.training"]),
]

# The chapters (## headings) whose tables are settings tables.
SETTINGS_SECTIONS = {"Key reference", "The `training:` section of a controller"}
# allow_only() calls whose allowed keys are the plant's or the loop's variable names, not
# settings keys: the tables document them as "name -> ...".
NAME_MAPS = {"loop.cost.setpoint_error", "scenarios.*.setpoints", "scenarios.*.sub_episodes[].setpoints"}
# Mappings of names: the key after them is a name.
NAMED_ENTRIES = {"scenarios", "controllers", "budgets", "sweep", "controller_defaults", "setpoints",
                 "disturbances"}
# Small mappings documented in a chapter's prose and tables rather than in a settings table: every
# key the code accepts there must be named in that chapter (a schedule: `blocks`, `block_steps`,
# `steps`, `values`, in "Schedules").
PROSE = {"schedule": "Schedules"}
SCHEDULE = re.compile(r"\.(setpoints|disturbances)\.\*$")
SECTION = re.compile(r"^(#+)\s+(.*?)\s*$")
IDENTIFIER = re.compile(r"`([A-Za-z_][A-Za-z0-9_]*(?:\.(?:<[a-z_]+>|[A-Za-z_][A-Za-z0-9_]*))*)`")


@dataclass
class Table:
    page: str
    line: int
    heading: str
    lead: str
    rows: list  # (line, [keys], row text)

    @property
    def where(self):
        return f"{self.page}:{self.line} (table under '{self.heading}')"


def read_chapters(text):
    """{chapter heading: its text}, for the ## chapters of a page."""
    chapters, current = {}, None
    for line in text.splitlines():
        match = re.match(r"^##\s+(.*?)\s*$", line)
        if match:
            current = match[1]
            chapters[current] = ""
        elif current is not None:
            chapters[current] += line + "\n"
    return chapters


def read_tables(page_name, text):
    """Every table of a settings section (SETTINGS_SECTIONS) whose header's first cell starts with
    'key', with its heading and lead-in line."""
    tables, heading, lead, current, chapter = [], "", "", None, ""
    in_fence = False
    for number, line in enumerate(text.splitlines(), start=1):
        if line.lstrip().startswith(("```", "~~~")):
            in_fence = not in_fence
            continue
        if in_fence:
            continue
        if current is not None:
            if line.startswith("|"):
                if not re.match(r"^\|\s*-", line):
                    first = line.strip("|").split("|")[0]
                    current.rows.append((number, [k.replace("<name>", "*") for k in IDENTIFIER.findall(first)], line))
                continue
            current = None
        section = SECTION.match(line)
        if section:
            heading, lead = re.sub(r"\s*\(`[^)]*\)$", "", section[2]), ""
            if len(section[1]) <= 2:
                chapter = heading
        elif line.startswith("|"):
            first = line.strip("|").split("|")[0].strip()
            if first.startswith("key") and chapter in SETTINGS_SECTIONS:
                current = Table(page_name, number, heading, lead, [])
                tables.append(current)
        elif line.strip():
            lead = line.strip()
    return tables


def table_paths(table):
    for heading, lead, paths in TABLE_PATHS:
        if table.heading == heading and (lead is None or table.lead.startswith(lead)):
            return paths
    return None


def join(path, key):
    return key if path == "." else f"{path}.{key}"


def documented_keys(tables, errors):
    """{path: {key: (table, row text)}} from the tables."""
    documented = {}
    for table in tables:
        paths = table_paths(table)
        if paths is None:
            errors.append(f"{table.where}: a settings table the check does not know where to look "
                          "for: add its heading to TABLE_PATHS in tests/docs/check_settings_tables.py")
            continue
        for path in paths:
            for _, keys, text in table.rows:
                for dotted in keys:
                    parent = path
                    for part in dotted.split("."):
                        documented.setdefault(parent, {}).setdefault(part, (table, text))
                        parent = join(parent, part)
    return documented


def normalise(path, controllers, optimizers):
    """A recorded key path as the tables write it."""
    if path == ".":
        return path
    parts = re.sub(r"\[\d+\]", "[]", path).split(".")
    if len(parts) >= 2 and parts[0] == "controller_defaults":
        parts = [f"controller:{parts[1]}"] + parts[2:]
    elif len(parts) >= 3 and parts[0] == "controllers" and parts[2] == "settings":
        parts = [f"controller:{controllers.get(parts[1], '?')}"] + parts[3:]
    elif len(parts) >= 4 and parts[0] == "controllers" and parts[2] == "training" and parts[-1] == "settings":
        parts = [f"optimizer:{optimizers.get(parts[1], '?')}"]
    path = ".".join("*" if i > 0 and parts[i - 1] in NAMED_ENTRIES else part for i, part in enumerate(parts))
    return "schedule" if SCHEDULE.search(path) else path


def recorded_keys(settings_keys, experiments, cwd):
    done = subprocess.run([str(settings_keys)] + [str(e) for e in experiments], cwd=cwd,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise SystemExit(f"settings_keys failed (status {done.returncode}):\n{done.stderr}{done.stdout}")
    controllers, optimizers, raw = {}, {}, []
    for line in done.stdout.splitlines():
        words = line.split()
        if words[0] == "controller":
            controllers[words[1]] = words[2]
        elif words[0] == "optimizer":
            optimizers[words[1]] = words[2]
        elif words[0] == "keys":
            raw.append((words[1], words[2:]))
    accepted = {}
    for path, keys in raw:
        accepted.setdefault(normalise(path, controllers, optimizers), set()).update(keys)
    return accepted


def compare(documented, accepted, chapters):
    errors = []
    for path, keys in sorted(documented.items()):
        if path not in accepted:
            # An intermediate of a dotted key is fine when the code reaches its parent.
            if not any(p.startswith(path + ".") or p.startswith(path + "[") for p in accepted):
                for key, (table, _) in keys.items():
                    errors.append(f"{table.where}: lists `{key}` under `{path}`, but no experiment the "
                                  f"check loads reaches the code that reads `{path}` (add one that uses "
                                  "it to tests/docs/settings_coverage/), or the code has no such section")
            continue
        for key, (table, _) in sorted(keys.items()):
            if key not in accepted[path] and key != "*":
                errors.append(f"{table.where}: lists `{key}` under `{path}`, which the code does not "
                              f"accept (it accepts: {', '.join(sorted(accepted[path])) or 'no keys'})")
    for path, keys in sorted(accepted.items()):
        if path in NAME_MAPS or path.startswith("optimizer:") or path.startswith("plant.settings"):
            continue
        if path in PROSE:
            page, text = chapters.get(PROSE[path], ("?", ""))
            for key in sorted(keys):
                if not re.search(rf"`[^`]*\b{re.escape(key)}\b[^`]*`", text):
                    errors.append(f"{page} (chapter '{PROSE[path]}'): does not name `{key}`, which the "
                                  f"code accepts in a {path}")
            continue
        if path in documented:
            for key in sorted(keys - set(documented[path])):
                table = next(iter(documented[path].values()))[0]
                errors.append(f"{table.where}: does not list `{key}`, which the code accepts under "
                              f"`{path}` (its allow_only call)")
            continue
        row = parent_row(path, documented)
        if row is None:
            errors.append(f"the code accepts {', '.join(f'`{k}`' for k in sorted(keys))} under `{path}`, "
                          "and no settings table documents that section")
            continue
        (table, text), key_of_row = row
        for key in sorted(keys):
            if not re.search(rf"\b{re.escape(key)}\b", text):
                errors.append(f"{table.where}: the row of `{key_of_row}` does not name `{key}`, which the "
                              f"code accepts under `{path}` (a mapping without its own table)")
    return errors


def parent_row(path, documented):
    """The table row of the nearest documented ancestor of `path`, and that ancestor's key."""
    while True:
        cut = max(path.rfind("."), path.rfind("["))
        if cut < 0:  # a top-level key
            row = documented.get(".", {}).get(path)
            return (row, path) if row else None
        parent, key = path[:cut], path[cut + 1:] if path[cut] == "." else path[cut:]
        key = key.removesuffix("[]")
        if not key:  # path ended in "[]": the row is the sequence's
            path = parent
            continue
        if key in documented.get(parent or ".", {}):
            return documented[parent or "."][key], key
        path = parent


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--source", required=True, type=Path)
    parser.add_argument("--settings-keys", required=True, type=Path)
    parser.add_argument("--tables", action="append", default=[], metavar="PAGE")
    parser.add_argument("--paths", nargs="+", metavar="PATH",
                        help="compare these key paths only (the self-test's fixture)")
    parser.add_argument("--expect-error", action="append", default=[], metavar="REGEX")
    args = parser.parse_args()
    source = args.source.resolve()
    pages = args.tables or DEFAULT_PAGES
    errors, tables, chapters = [], [], {}
    # The pages' complete experiments are copied to a scratch folder: the check reads keys, so
    # relative paths in them need not resolve (none of them has any).
    with tempfile.TemporaryDirectory(prefix="gainsched-keys-") as scratch:
        experiments = sorted(p for p in (source / "examples").rglob("*.yaml") if "custom_plant" not in p.parts)
        experiments += sorted((source / "tests" / "docs" / "settings_coverage").glob("*.yaml"))
        for page in pages:
            page_file = Path(page) if Path(page).is_absolute() else source / page
            name = page_file.name if Path(page).is_absolute() else page
            text = page_file.read_text()
            tables += read_tables(name, text)
            chapters.update({c: (name, t) for c, t in read_chapters(text).items()})
            for block in read_blocks(text, name):
                if block.kind == "experiment" and not block.errors:
                    file = Path(scratch) / f"{Path(name).stem}-{block.line}.yaml"
                    file.write_text(block.text)
                    experiments.append(file)
        accepted = recorded_keys(args.settings_keys, experiments, source)
    documented = documented_keys(tables, errors)
    if args.paths:
        documented = {p: k for p, k in documented.items() if p in args.paths}
        accepted = {p: k for p, k in accepted.items() if p in args.paths}
    errors += compare(documented, accepted, chapters)
    print(f"{len(tables)} settings tables ({sum(len(k) for k in documented.values())} documented keys), "
          f"{len(accepted)} key paths seen in {len(experiments)} experiments; {len(errors)} error(s)")
    for error in errors:
        print(f"FAIL {error}")
    if not args.expect_error:
        return 1 if errors else 0
    return report_expected(errors, args.expect_error)

if __name__ == "__main__":
    sys.exit(main())
