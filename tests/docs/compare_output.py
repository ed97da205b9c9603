"""Compares what a command printed with the output block that documents it.

Token by token (whitespace separates tokens): each token is split into numbers and the text
between them; the text must be equal and each number equal to a relative tolerance,
|a - b| <= tolerance * max(|a|, |b|).
"""

import math
import re

NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|[-+]?(?:nan|inf)\b")


def split_token(token):
    """['text', number, 'text', number, ...]: a token split at its numbers."""
    parts, start = [], 0
    for match in NUMBER.finditer(token):
        parts.append(token[start:match.start()])
        parts.append(float(match[0]))
        start = match.end()
    parts.append(token[start:])
    return parts


def numbers_agree(expected, actual, tolerance):
    if math.isnan(expected) or math.isnan(actual):
        return math.isnan(expected) and math.isnan(actual)
    if expected == actual:
        return True
    return abs(expected - actual) <= tolerance * max(abs(expected), abs(actual))


def first_difference(expected_text, actual_text, tolerance):
    """None when the texts agree, else a sentence saying where and how they differ."""
    expected_lines = expected_text.strip("\n").splitlines()
    actual_lines = actual_text.strip("\n").splitlines()
    expected = [(n + 1, t) for n, line in enumerate(expected_lines) for t in line.split()]
    actual = [(n + 1, t) for n, line in enumerate(actual_lines) for t in line.split()]
    for index in range(min(len(expected), len(actual))):
        (line, want), (_, got) = expected[index], actual[index]
        if want == got:
            continue
        want_parts, got_parts = split_token(want), split_token(got)
        same = len(want_parts) == len(got_parts) and all(
            (w == g) if isinstance(w, str) else numbers_agree(w, g, tolerance)
            for w, g in zip(want_parts, got_parts))
        if same:
            continue
        detail = ""
        if len(want_parts) == len(got_parts):
            for w, g in zip(want_parts, got_parts):
                if not isinstance(w, str) and not numbers_agree(w, g, tolerance):
                    relative = abs(w - g) / max(abs(w), abs(g))
                    detail = f" (relative difference {relative:.3g} > tolerance {tolerance:g})"
                    break
        return (f"line {line} of the output, token {index + 1}: expected '{want}', "
                f"the command printed '{got}'{detail}")
    if len(expected) != len(actual):
        if len(expected) > len(actual):
            line, token = expected[len(actual)]
            return (f"the command printed {len(actual)} tokens, the block has {len(expected)}: "
                    f"'{token}' (line {line} of the block) and after it are missing")
        line, token = actual[len(expected)]
        return (f"the command printed {len(actual)} tokens, the block has {len(expected)}: the "
                f"command also printed '{token}' (line {line} of its output) and after it")
    return None
