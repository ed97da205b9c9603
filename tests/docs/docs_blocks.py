"""Fenced blocks of a markdown page and their markings (the documentation convention).

The convention (README.md and docs/*.md; enforced by check_docs.py):
  ```sh run                 run from the project root of a scratch copy; must exit 0
  ```sh run needs=python    the same, in a build with that part (FEATURES); a build without it
                            skips the block and the `text output` after it, saying why
  ```sh skip: <reason>      shown, not run; counted
  ```text output [tolerance=<t>]   what the `sh run` block just above printed
  ```yaml                   a complete experiment that `gainsched validate` accepts
  ```yaml fragment=<base>   merged over the experiment <base>, then validated
  ```yaml skip: <reason>    not an experiment
  ```cpp                    a whole translation unit, compiled against the SDK
  ```cpp skip: <reason>
  ```text                   plain text, not checked
Any other language (cmake, json, ...) is shown and not checked. A block without an info string,
or a shell block without `run` or `skip:`, is an error: nothing slips through unmarked.
"""

import re
from dataclasses import dataclass, field

SHELL_LANGUAGES = {"sh", "bash", "shell", "console"}
# What a `sh run needs=<feature>` block may need: the CMake option of the build that has it.
FEATURES = {"python": "GAINSCHED_PYTHON", "mpi": "GAINSCHED_MPI"}
CPP_LANGUAGES = {"cpp", "c++", "cxx"}
DEFAULT_TOLERANCE = 1e-6

FENCE = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|~{3,})(?P<info>.*)$")


@dataclass
class Block:
    page: str
    line: int  # of the opening fence, from 1
    language: str
    words: str  # the info string after the language
    text: str
    kind: str = ""  # run, skip, output, experiment, fragment, compile, plain
    reason: str = ""  # of a skip
    base: str = ""  # of a fragment
    tolerance: float = DEFAULT_TOLERANCE
    needs: str = ""  # of a run block: a key of FEATURES
    errors: list = field(default_factory=list)

    @property
    def where(self):
        return f"{self.page}:{self.line}"


def read_blocks(page_text, page_name):
    """Every fenced block of the page, in order, with its kind or its marking errors."""
    blocks = []
    lines = page_text.splitlines()
    i = 0
    while i < len(lines):
        opening = FENCE.match(lines[i])
        if not opening:
            i += 1
            continue
        indent, fence = opening["indent"], opening["fence"]
        info = opening["info"].strip()
        body = []
        j = i + 1
        while j < len(lines):
            closing = re.match(r"^[ \t]*" + re.escape(fence[0]) + "{" + str(len(fence)) + r",}[ \t]*$",
                               lines[j])
            if closing:
                break
            body.append(lines[j][len(indent):] if lines[j].startswith(indent) else lines[j].lstrip())
            j += 1
        language, _, words = info.partition(" ")
        block = Block(page_name, i + 1, language.lower(), words.strip(), "\n".join(body) + "\n")
        if j == len(lines):
            block.errors.append("the block is never closed")
        classify(block)
        blocks.append(block)
        i = j + 1
    return blocks


def parse_skip(block):
    match = re.fullmatch(r"skip:\s*(.*)", block.words)
    if not match:
        return False
    block.kind = "skip"
    block.reason = match[1].strip()
    if not block.reason:
        block.errors.append(f"'{block.language} skip:' needs a reason ('{block.language} skip: <why>')")
    return True


def classify(block):
    words = block.words
    if not block.language:
        block.errors.append("a fenced block without an info string: give its language and marking "
                            "(sh run, sh skip: <reason>, text output, text, yaml, yaml fragment=<base>, "
                            "yaml skip: <reason>, cpp, cpp skip: <reason>)")
        return
    if block.language in SHELL_LANGUAGES:
        first, _, rest = words.partition(" ")
        if first == "run":
            block.kind = "run"
            for word in rest.split():
                match = re.fullmatch(r"needs=(\S+)", word)
                if match and match[1] in FEATURES:
                    block.needs = match[1]
                else:
                    block.errors.append(f"'{block.language} {words}': expected 'sh run' or 'sh run "
                                        f"needs=<{'|'.join(sorted(FEATURES))}>'")
        elif not parse_skip(block):
            info = f"{block.language} {words}".strip()
            block.errors.append(f"an unmarked shell block (info string '{info}'): mark it 'sh run' "
                                "(run by the docs test) or 'sh skip: <reason>'")
        return
    if block.language == "yaml":
        if not words:
            block.kind = "experiment"
        elif words.startswith("fragment="):
            block.kind = "fragment"
            block.base = words[len("fragment="):].strip()
            if not block.base or " " in block.base:
                block.errors.append(f"'yaml {words}': expected 'yaml fragment=<base experiment>'")
        elif not parse_skip(block):
            block.errors.append(f"'yaml {words}': expected 'yaml' (a complete experiment), "
                                "'yaml fragment=<base>' or 'yaml skip: <reason>'")
        return
    if block.language in CPP_LANGUAGES:
        if not words:
            block.kind = "compile"
        elif not parse_skip(block):
            block.errors.append(f"'{block.language} {words}': expected '{block.language}' (a whole "
                                f"translation unit) or '{block.language} skip: <reason>'")
        return
    if block.language == "text" and words.split(" ")[0] == "output":
        block.kind = "output"
        for word in words.split()[1:]:
            match = re.fullmatch(r"tolerance=(\S+)", word)
            try:
                block.tolerance = float(match[1]) if match else -1.0
            except ValueError:
                block.tolerance = -1.0
            if block.tolerance < 0:
                block.errors.append(f"'text {words}': expected 'text output' or "
                                    "'text output tolerance=<relative tolerance>'")
        return
    if parse_skip(block):
        return
    block.kind = "plain"
