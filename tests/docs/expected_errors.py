"""The checkers' self-test mode: the errors of a fixture must be exactly the expected ones."""

import re


def report_expected(errors, patterns):
    """0 when each pattern (a regex; `.` matches newlines too) matches one error and no error is left over, else 1 (both printed)."""
    unmatched, missing = list(errors), []
    for pattern in patterns:
        hit = next((e for e in unmatched if re.search(pattern, e, re.S)), None)
        if hit is None:
            missing.append(pattern)
        else:
            unmatched.remove(hit)
    for pattern in missing:
        print(f"SELF-TEST FAIL: no error matched '{pattern}'")
    for error in unmatched:
        print(f"SELF-TEST FAIL: unexpected error: {error}")
    if missing or unmatched:
        return 1
    print(f"self-test: the {len(patterns)} expected error(s) were reported, and no other")
    return 0
