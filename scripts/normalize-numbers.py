#!/usr/bin/env python3
"""Rewrites every decimal number on stdin as the shortest string that
round-trips to the same IEEE double (Python's repr), so files that hold the
same values in different spellings (1.5, 1.5000000000000000, 1.5e+00) become
byte-identical, and files whose values differ in any bit stay different.
Used by scripts/snapshot-outputs.sh."""
import re
import sys

NUMBER = re.compile(rb"(?<![\w.])-?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w.])")


def normalize(match: re.Match) -> bytes:
    text = match.group(0)
    value = float(text)
    if value == int(value) and abs(value) < 2**53 and b"." not in text and b"e" not in text.lower():
        return text  # an integer stays an integer
    return repr(value).encode()


sys.stdout.buffer.write(NUMBER.sub(normalize, sys.stdin.buffer.read()))
