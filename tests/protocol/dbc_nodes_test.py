#!/usr/bin/python3
"""tools/dbc: the DBC for node N has node N's ids and is otherwise the shipped file; the
all-nodes DBC has every message for nodes 0..15 under unique names, and every comment,
attribute and value table refers to a message it defines.

  dbc_nodes_test.py TOOLS_DBC SHIPPED_DBC
"""
import re
import subprocess
import sys
import unittest

TOOL, SHIPPED = sys.argv[1], sys.argv[2]
BY_ID = re.compile(r'^(?:BO_ |CM_ BO_ |CM_ SG_ |BA_ "[^"]*" BO_ |VAL_ )(\d+)\b')


def run(*args):
    return subprocess.run([TOOL, *args], capture_output=True, text=True, timeout=60)


def ids(text):
    return [int(m.group(1)) for m in map(BY_ID.match, text.splitlines()) if m]


class DbcNodesTest(unittest.TestCase):
    def setUp(self):
        with open(SHIPPED) as f:
            self.shipped = f.read()

    def test_node_n_shifts_every_id_and_keeps_the_rest(self):
        r = run("--node", "5")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(ids(r.stdout), [i + 5 for i in ids(self.shipped)])
        strip = lambda t: [re.sub(r"\d+", "#", line) for line in t.splitlines()
                           if line.strip() and not line.startswith('CM_ "')]
        self.assertEqual(strip(r.stdout), strip(self.shipped))
        self.assertIn("The ids below are node 5", r.stdout)

    def test_node_0_is_the_shipped_layout(self):
        r = run("--node", "0")
        self.assertEqual(ids(r.stdout), ids(self.shipped))

    def test_all_nodes_unique_names_and_consistent_references(self):
        r = run("--all-nodes")
        self.assertEqual(r.returncode, 0, r.stderr)
        bo = re.findall(r"^BO_ (\d+) (\w+):", r.stdout, re.M)
        shipped_bo = re.findall(r"^BO_ (\d+) (\w+):", self.shipped, re.M)
        self.assertEqual(len(bo), 16 * len(shipped_bo))
        self.assertEqual(len({name for _, name in bo}), len(bo), "message names unique")
        self.assertEqual(len({i for i, _ in bo}), len(bo), "ids unique")
        self.assertTrue(all(int(i) <= 0x7FF for i, _ in bo), "11-bit ids")
        defined = {int(i) for i, _ in bo}
        self.assertTrue(set(ids(r.stdout)) <= defined)
        self.assertEqual(r.stdout.count("\nCM_ SG_ "), 16 * self.shipped.count("\nCM_ SG_ "))
        self.assertIn("State_Node15", r.stdout)

    def test_bad_node_exits_2(self):
        r = run("--node", "16")
        self.assertEqual(r.returncode, 2)
        self.assertIn("0..15", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
