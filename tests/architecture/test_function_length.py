#!/usr/bin/python3
"""tests/architecture: check_function_length.py finds every function and
reports each one over 80 lines: long functions (C++ free, member, in a class
body, behind braces hidden in comments, strings and preprocessor lines;
Python) injected one at a time into a copy of the tree are reported with
their file, line and length; test code is not measured; an allowlist entry
that is not over the limit is an error."""
import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_function_length as length  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def copy_tree(dst):
    for top in length.CPP_TOPS + length.PY_TOPS:
        shutil.copytree(os.path.join(ROOT, top), os.path.join(dst, top),
                        symlinks=True,
                        ignore=shutil.ignore_patterns("data", "corpus", "__pycache__", "*.dbc"))


def body_lines(count, indent="  ", line="x += 1;"):
    return "".join(f"{indent}{line}\n" for _ in range(count))


# A function of `lines` lines in total: signature, body, closing brace.
def cpp_function(name, lines, prefix=""):
    return f"{prefix}int {name}(int x) {{\n" + body_lines(lines - 3) + "  return x;\n}\n"


# Braces the scanner must not count: in comments, strings, characters, raw
# strings, a preprocessor line, a digit separator next to a character literal.
NOISE = ('  // } } {\n  /* { */\n  const char* s = "}{\\"}";\n  char c = \'}\';\n'
         '  const char* r = R"x(}})x";\n#define HIL_BRACE }\n  x += 1\'000 + \'{\';\n')


class FunctionLengthTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.allowlist = []  # the real tree has no exemption

    def test_tree_has_no_function_over_80_lines(self):
        report, problems = length.check(ROOT, allowlist=self.allowlist)
        self.assertEqual(problems, 0, "\n".join(report))
        self.assertEqual(len([r for r in report if r.startswith("  ")]), 5, "five longest")

    def check_copy(self, rel, text, name):
        """Appends text to rel in a copy of the tree: (report, problems the
        text added, "rel:line" of name in it)."""
        with tempfile.TemporaryDirectory() as tmp:
            copy_tree(tmp)
            before = length.check(tmp)[1]
            path = os.path.join(tmp, rel)
            with open(path, "a", encoding="utf-8") as f:
                first = sum(1 for _ in open(path, encoding="utf-8")) + 1
                f.write(text)
            report, problems = length.check(tmp)
            name_line = first + text[:text.index(name.split("::")[-1] + "(")].count("\n")
            return report, problems - before, f"{rel}:{name_line}"

    def assert_reported(self, rel, text, name, lines):
        report, problems, where = self.check_copy(rel, text, name)
        self.assertEqual(problems, 1, "\n".join(report))
        self.assertIn(f"{where}: {name} is {lines} lines (limit 80)", report)

    def test_a_long_cpp_function_is_reported(self):
        self.assert_reported("hil_plant/sim/hil_sim_main.cpp", cpp_function("TooLong", 81),
                             "TooLong", 81)

    def test_an_80_line_function_is_not(self):
        _, problems, _ = self.check_copy("hil_plant/sim/hil_sim_main.cpp",
                                         cpp_function("JustFits", 80), "JustFits")
        self.assertEqual(problems, 0)

    def test_braces_in_comments_strings_and_preprocessor_lines_do_not_count(self):
        # 80 lines with the noise inside: not reported; one line more: reported.
        text = "int Noisy(int x) {\n" + NOISE + body_lines(80 - 3 - NOISE.count("\n")) + \
               "  return x;\n}\n"
        _, problems, _ = self.check_copy("common/control/pd_controller.hpp", text, "Noisy")
        self.assertEqual(problems, 0)
        longer = text.replace("  return x;", "  x += 2;\n  return x;")
        self.assert_reported("common/control/pd_controller.hpp", longer, "Noisy", 81)

    def test_member_functions_in_and_out_of_their_class_are_reported(self):
        inline = ("struct Widget : public Base<int> {\n  int a_{1};\n public:\n"
                  "  Widget() : a_{2}, b_(3) {}\n"
                  + cpp_function("Grow", 82, "  ").replace("\n", "\n  ").rstrip(" ")
                  + "  int b_;\n};\n")
        self.assert_reported("firmware/app/control_task.hpp", inline, "Widget::Grow", 82)
        self.assert_reported("hil_plant/run/run_log.cpp", cpp_function("RunLog::Shrink", 90),
                             "RunLog::Shrink", 90)

    def test_a_long_python_function_in_tools_and_in_test_support_is_reported(self):
        text = "\n\ndef too_long(x):\n" + body_lines(80, "    ", "x += 1") + "    return x\n"
        self.assert_reported("tools/hilbench/codec.py", text, "too_long", 82)
        self.assert_reported("tests/qemu/trace_costs.py", text, "too_long", 82)

    def test_test_code_is_not_measured(self):
        body = body_lines(100, "    ", "x += 1")
        for rel, name, text in [
                ("tests/hil/hil_test.py", "helper", "\n\ndef helper(x):\n" + body),
                ("tools/hilbench/codec.py", "test_in_a_tool", "\n\ndef test_in_a_tool(x):\n" + body),
                ("tests/model/plant_test.cpp", "Long", cpp_function("Long", 120))]:
            with self.subTest(file=rel):
                report, problems, _ = self.check_copy(rel, text, name)
                self.assertEqual(problems, 0, "\n".join(report))

    def test_an_allowlist_entry_not_over_the_limit_is_an_error(self):
        _, before = length.check(ROOT, allowlist=self.allowlist)
        report, problems = length.check(ROOT, allowlist=self.allowlist + ["tools/plot:main"])
        self.assertEqual(problems, before + 1)
        self.assertIn("allowlist entry tools/plot:main is not over 80 lines (or not found): "
                      "remove it", report)

    def test_unbalanced_braces_stop_the_check(self):
        with self.assertRaises(length.ScanError):
            length.cpp_functions("x.cpp", "int F() {\n  if (x) {\n  return 1;\n}\n")


if __name__ == "__main__":
    unittest.main(verbosity=2)
