#!/usr/bin/env python3
"""The docs test: checks every fenced block of one markdown page against the build.

  check_docs.py --source DIR --build DIR PAGE [--expect-error REGEX]...

PAGE is relative to the source folder (README.md, docs/training.md) or absolute (a fixture).
The convention is in docs_blocks.py. Blocks run in a scratch copy of the source tree whose
build/ points at the build tree, so `build/bin/gainsched` and the plugins work as in the tree
(and `gainsched` is on PATH). The blocks of a page run in order in one scratch copy, so a block
can use what an earlier one wrote.

Every error names the block (page:line) and says what is wrong; the command's output follows.
With --expect-error (the checker's self-test on tests/docs/fixtures), the page must produce
exactly the errors given, each matching one REGEX, and the exit status says whether it did.
"""

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_output import first_difference  # noqa: E402
from docs_blocks import FEATURES, read_blocks  # noqa: E402
from expected_errors import report_expected  # noqa: E402

RUN_TIMEOUT_SECONDS = 300
# The plugin whose compile line a C++ block gets: the flags a plugin built by
# gainsched_add_plugin() gets (minus -Werror, which users' plugins do not get).
REFERENCE_PLUGIN_TARGET = "gainsched_plant_cstr"
REFERENCE_PLUGIN_SOURCE = "plants/cstr/cstr.cpp"


class YamlLoader(yaml.SafeLoader):
    """YAML 1.2 numbers (1e-8 is a float, as yaml-cpp reads it)."""


YamlLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)$|"
               r"^[-+]?(?:[0-9][0-9_]*)\.[0-9_]*$|^[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?$|"
               r"^[-+]?\.(?:inf|Inf|INF)$|^\.(?:nan|NaN|NAN)$"),
    list("-+0123456789."))


def deep_merge(base, upper):
    """Mappings merge key by key (the upper one wins); any other value replaces the base's."""
    if isinstance(base, dict) and isinstance(upper, dict):
        merged = dict(base)
        for key, value in upper.items():
            merged[key] = deep_merge(base[key], value) if key in base else value
        return merged
    return upper


def make_scratch(source, build):
    scratch = Path(tempfile.mkdtemp(prefix="gainsched-docs-"))
    root = scratch / "project"
    shutil.copytree(source, root, symlinks=True,
                    ignore=shutil.ignore_patterns(".git", "build", "build-*", "results"))
    (root / "build").symlink_to(build.resolve(), target_is_directory=True)
    return scratch, root


def run_environment(build):
    env = dict(os.environ)
    env["PATH"] = f"{build / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env.pop("GAINSCHED_PLUGIN_PATH", None)  # only the build tree's plugins
    return env


def run_command(argv, cwd, env, timeout=RUN_TIMEOUT_SECONDS):
    started = time.monotonic()
    try:
        done = subprocess.run(argv, cwd=cwd, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, timeout=timeout)
        return done.returncode, done.stdout, time.monotonic() - started
    except subprocess.TimeoutExpired as expired:
        output = expired.stdout.decode() if isinstance(expired.stdout, bytes) else (expired.stdout or "")
        return None, output, time.monotonic() - started


def indented(text):
    return "".join(f"    | {line}\n" for line in text.rstrip("\n").splitlines())


def plugin_compile_command(build):
    """The compile line of the reference plugin, as a list, without its output and dependency files."""
    listing = subprocess.run(["ninja", "-C", str(build), "-t", "commands", REFERENCE_PLUGIN_TARGET],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in listing.stdout.splitlines():
        if line.rstrip().endswith(REFERENCE_PLUGIN_SOURCE):
            argv = shlex.split(line)
            break
    else:
        raise RuntimeError(f"no compile line for {REFERENCE_PLUGIN_SOURCE} in `ninja -C {build} -t "
                           f"commands {REFERENCE_PLUGIN_TARGET}` (the docs test needs a Ninja build): "
                           f"{listing.stderr.strip()}")
    if Path(argv[0]).name == "ccache":
        argv = argv[1:]
    command, skip = [], False
    for word in argv:
        if skip:
            skip = False
        elif word in ("-MT", "-MF", "-o", "-c"):
            skip = True
        elif word not in ("-MD", "-Werror"):
            command.append(word)
    return command


def read_cache_options(build):
    """The BOOL options of the build's CMakeCache.txt, by name."""
    options = {}
    cache = build / "CMakeCache.txt"
    if cache.is_file():
        for line in cache.read_text().splitlines():
            match = re.fullmatch(r"(\w+):BOOL=(\S*)", line)
            if match:
                options[match[1]] = match[2].upper() in ("ON", "1", "TRUE", "YES", "Y")
    return options


class PageCheck:
    def __init__(self, page_name, page_text, source, build):
        self.page_name = page_name
        self.blocks = read_blocks(page_text, page_name)
        self.source, self.build = source, build
        self.errors = []  # (block, message)
        self.counts = {}
        self.skipped = []  # (block, why)
        self.compile_command = None
        self.build_options = read_cache_options(build)

    def error(self, block, message, output=None):
        text = f"{block.where}: {message}"
        if output is not None:
            text += "\n" + (indented(output) if output.strip() else "    (no output)\n")
        self.errors.append(text.rstrip("\n"))
        print(f"FAIL {text.rstrip()}", flush=True)

    def count(self, kind):
        self.counts[kind] = self.counts.get(kind, 0) + 1

    def run(self):
        scratch, root = make_scratch(self.source, self.build)
        env = run_environment(root / "build")
        try:
            previous = None
            last_output = None  # (block, output) of the last `sh run` block
            for block in self.blocks:
                for message in block.errors:
                    self.error(block, message)
                if block.errors:
                    previous = block
                    continue
                missing = self.missing_feature(block, previous)
                if missing:
                    self.skipped.append((block, missing))
                    previous = block
                    self.count("skip")
                    continue
                if block.kind == "run":
                    last_output = (block, self.run_block(block, root, env))
                elif block.kind == "output":
                    self.check_output(block, previous, last_output)
                elif block.kind == "experiment":
                    self.validate_yaml(block, root, env, block.text, root)
                elif block.kind == "fragment":
                    self.validate_fragment(block, root, env)
                elif block.kind == "compile":
                    self.compile_cpp(block, scratch)
                elif block.kind == "skip":
                    self.skipped.append((block, f"{block.language} skip: {block.reason}"))
                if block.kind != "plain":
                    self.count(block.kind)
                previous = block
        finally:
            shutil.rmtree(scratch, ignore_errors=True)

    def missing_feature(self, block, previous):
        """Why this build does not run a block: its `needs=` part is left out of the build (and
        then the `text output` block right after it goes unchecked too); None when it runs."""
        needs = block.needs
        if block.kind == "output" and previous is not None and previous.kind == "run":
            needs = previous.needs
        if not needs or self.build_options.get(FEATURES[needs], False):
            return None
        return f"needs {needs}, which this build leaves out ({FEATURES[needs]}=OFF)"

    def run_block(self, block, root, env):
        script = root.parent / f"block-{block.line}.sh"
        script.write_text(block.text)
        status, output, seconds = run_command(["bash", "-e", "-o", "pipefail", str(script)], root, env)
        if status is None:
            self.error(block, f"sh run: still running after {RUN_TIMEOUT_SECONDS} s; its output so far:", output)
        elif status != 0:
            self.error(block, f"sh run: exited with status {status} (must exit 0); its output:", output)
        else:
            print(f"ok   {block.where}: sh run ({seconds:.1f} s)", flush=True)
        return output

    def check_output(self, block, previous, last_output):
        if previous is None or previous.kind != "run" or last_output is None or last_output[0] is not previous:
            self.error(block, "a 'text output' block must come right after the 'sh run' block whose "
                              "output it shows")
            return
        difference = first_difference(block.text, last_output[1], block.tolerance)
        if difference:
            self.error(block, f"text output: differs from what the block at {previous.where} printed: "
                              f"{difference}; it printed:", last_output[1])
        else:
            print(f"ok   {block.where}: text output (tolerance {block.tolerance:g})", flush=True)

    def validate_yaml(self, block, root, env, text, folder, what="yaml"):
        # Next to the file its relative paths are meant from (the project root, or a fragment's base).
        file = folder / f"docs-block-{Path(self.page_name).stem}-{block.line}.yaml"
        file.write_text(text)
        status, output, _ = run_command([str(root / "build" / "bin" / "gainsched"), "validate",
                                         str(file.relative_to(root))], root, env)
        file.unlink()
        if status != 0:
            self.error(block, f"{what}: `gainsched validate` refuses it (status {status}):", output)
        else:
            print(f"ok   {block.where}: {what} (valid)", flush=True)

    def validate_fragment(self, block, root, env):
        base_file = root / block.base
        if not base_file.is_file():
            self.error(block, f"yaml fragment={block.base}: no such base experiment in the project")
            return
        try:
            base = yaml.load(base_file.read_text(), Loader=YamlLoader)
            fragment = yaml.load(block.text, Loader=YamlLoader)
        except yaml.YAMLError as e:
            self.error(block, f"yaml fragment={block.base}: not YAML: {e}")
            return
        if not isinstance(fragment, dict):
            self.error(block, f"yaml fragment={block.base}: expected a mapping of experiment keys")
            return
        merged = yaml.safe_dump(deep_merge(base, fragment), sort_keys=False)
        self.validate_yaml(block, root, env, merged, base_file.parent,
                           what=f"yaml fragment={block.base}")

    def compile_cpp(self, block, scratch):
        if self.compile_command is None:
            self.compile_command = plugin_compile_command(self.build)
        file = scratch / f"block-{block.line}.cpp"
        file.write_text(block.text)
        status, output, seconds = run_command(self.compile_command + ["-fsyntax-only", str(file)],
                                              scratch, dict(os.environ))
        if status != 0:
            # The compiler's line numbers, as lines of the page.
            output = re.sub(re.escape(str(file)) + r":(\d+)",
                            lambda m: f"{self.page_name}:{block.line + int(m[1])}", output)
            self.error(block, "cpp: does not compile against the SDK (the flags of a plugin, "
                              "-fsyntax-only):", output.replace(str(file), block.where))
        else:
            print(f"ok   {block.where}: cpp (compiles, {seconds:.1f} s)", flush=True)

    def summary(self):
        parts = ", ".join(f"{n} {kind}" for kind, n in sorted(self.counts.items()))
        print(f"{self.page_name}: {len(self.blocks)} blocks ({parts or 'none checked'}); "
              f"{len(self.errors)} error(s)")
        for block, reason in self.skipped:
            print(f"skip {block.where}: {reason}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("page")
    parser.add_argument("--source", required=True, type=Path)
    parser.add_argument("--build", required=True, type=Path)
    parser.add_argument("--expect-error", action="append", default=[], metavar="REGEX")
    args = parser.parse_args()
    page = Path(args.page)
    page_file = page if page.is_absolute() else args.source / page
    page_name = page.name if page.is_absolute() else str(page)
    check = PageCheck(page_name, page_file.read_text(), args.source.resolve(), args.build.resolve())
    check.run()
    check.summary()
    if not args.expect_error:
        if check.errors:
            print(f"\n{len(check.errors)} error(s) in {page_name}:\n" + "\n".join(check.errors))
            return 1
        return 0
    return report_expected(check.errors, args.expect_error)

if __name__ == "__main__":
    sys.exit(main())
