#!/usr/bin/python3
"""`odeatlas fields`: the field table as the user sees it, and the copy of it in docs/jobs.md.
Usage: test_fields_cli.py PATH/TO/odeatlas PATH/TO/docs/jobs.md
With --update (after the two paths), rewrites the table in docs/jobs.md instead."""
import re
import subprocess
import sys
import unittest

BIN, DOC = sys.argv[1], sys.argv[2]
UPDATE = "--update" in sys.argv
del sys.argv[1:]
BEGIN, END = "<!-- fields table: begin -->\n", "<!-- fields table: end -->\n"


def fields(*args):
    p = subprocess.run([BIN, "fields", *args], capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        raise AssertionError(f"exit {p.returncode}: {p.stderr}")
    return p.stdout


def documented():
    text = open(DOC).read()
    a, b = text.index(BEGIN) + len(BEGIN), text.index(END)
    return text, a, b


class Fields(unittest.TestCase):
    def test_docs_table_is_the_field_table(self):
        text, a, b = documented()
        self.assertEqual(text[a:b], fields("--markdown"),
                         f"docs/jobs.md's fields table is not the code's: run {sys.argv[0]} BIN DOC --update")

    def test_every_field_is_listed_once_with_its_type(self):
        rows = [l for l in fields("--markdown").splitlines()[2:] if l.startswith("| `")]
        names = [re.match(r"\| `(\w+)`", l).group(1) for l in rows]
        self.assertEqual(len(names), len(set(names)))
        for name in ("status", "y_end", "sections", "period", "lyapunov", "event_state", "min_speed"):
            self.assertIn(name, names)
        plain = fields()
        for name in names:
            self.assertRegex(plain, rf"(?m)^{name} +(int8|int32|int64|float64) ")


if __name__ == "__main__":
    if UPDATE:
        text, a, b = documented()
        open(DOC, "w").write(text[:a] + fields("--markdown") + text[b:])
        print(f"{DOC}: fields table rewritten")
    else:
        unittest.main()
