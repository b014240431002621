#!/usr/bin/env python3
"""Tests tools/check-structure.py on the fixtures in structure_fixtures/.

Each fixture line that carries `// expect: TEXT` must be reported as
`file:LINE: TEXT`, and nothing else may be reported. The file-length limit is
checked on generated files at and just over the limit.
"""

import os
import re
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
CHECKER = os.path.join(HERE, "..", "..", "tools", "check-structure.py")
FIXTURES = os.path.join(HERE, "structure_fixtures")
EXPECT = re.compile(r"//\s*expect:\s*(.*?)\s*$")


def run(*args):
    return subprocess.run([sys.executable, CHECKER, *args], capture_output=True, text=True, timeout=120)


def expected_reports(path):
    found = []
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            m = EXPECT.search(line)
            if m:
                found.append(f"{path}:{number}: {m.group(1)}")
    return found


class CheckStructureTest(unittest.TestCase):
    def fixture(self, name):
        return os.path.join(FIXTURES, name)

    def check_fixture(self, name, expect_flags):
        path = self.fixture(name)
        want = expected_reports(path)
        self.assertEqual(bool(want), expect_flags, f"{name}: fixture annotations")
        result = run(path)
        got = result.stdout.splitlines()
        self.assertEqual(got, want, result.stderr)
        self.assertEqual(result.returncode, 1 if want else 0, result.stdout + result.stderr)

    def test_long_free_function_is_flagged_and_one_at_the_limit_is_not(self):
        self.check_fixture("long_function.cpp", True)

    def test_braces_in_literals_comments_and_tables_are_not_counted(self):
        self.check_fixture("literals.cpp", True)

    def test_members_in_and_out_of_class_constructors_and_operators(self):
        self.check_fixture("members.cpp", True)

    def test_lambdas_count_toward_their_enclosing_function(self):
        self.check_fixture("lambdas.cpp", True)

    def test_header_functions_and_allman_braces(self):
        self.check_fixture("header.h", True)

    def test_directory_walk_reports_every_fixture(self):
        result = run(FIXTURES)
        want = []
        for name in sorted(os.listdir(FIXTURES)):
            want += expected_reports(os.path.join(FIXTURES, name))
        self.assertEqual(sorted(result.stdout.splitlines()), sorted(want))
        self.assertEqual(result.returncode, 1)

    def test_file_length_limit(self):
        with tempfile.TemporaryDirectory() as tmp:
            at_limit = os.path.join(tmp, "at_limit.cpp")
            over = os.path.join(tmp, "over.cpp")
            header = os.path.join(tmp, "long_header.h")
            for path, count in ((at_limit, 450), (over, 451), (header, 600)):
                with open(path, "w") as f:
                    f.write("".join(f"int v{i} = {i};\n" for i in range(count)))
            self.assertEqual(run(at_limit).returncode, 0)
            self.assertEqual(run(header).returncode, 0, "only .cpp files have a length limit")
            result = run(over)
            self.assertEqual(result.stdout.splitlines(), [f"{over}:1: file is 451 lines (at most 450)"])
            self.assertEqual(result.returncode, 1)

    def test_help_and_missing_path(self):
        result = run("--help")
        self.assertEqual(result.returncode, 0)
        self.assertIn("450", result.stdout)
        self.assertIn("80", result.stdout)
        result = run(os.path.join(FIXTURES, "no_such_file.cpp"))
        self.assertEqual(result.returncode, 2)
        self.assertIn("no such file", result.stderr)


if __name__ == "__main__":
    unittest.main()
