"""The solver core's shape (issue 13): no function over 60 lines and no file over 400 lines in
solver/crater/, so that a change to one phase stays readable on a screen. A function is a
definition starting at column 0 (the code does not indent namespaces) whose body runs to the
next closing brace at column 0; member functions defined inside a class are not measured.

usage: py_code_shape.py --source-dir REPO --binary-dir BUILD
"""
import pathlib

from crater_test_support import CraterTestCase, run_tests

MAX_FUNCTION_LINES = 60
MAX_FILE_LINES = 400
# Files over the limit that predate it, with the reason they are not split yet.
LONG_FILES = {
    # The JSON reader of every spec section: one `take` line per field, in the proto's order.
    "solver/crater/spec/spec_adapter.cpp",
}
NOT_FUNCTIONS = ("namespace", "struct", "class", "enum", "using", "template", "public", "private",
                 "extern", "static_assert")


def long_functions(text, limit=MAX_FUNCTION_LINES):
    """(first line, length, signature) of each column-0 function longer than `limit` lines."""
    lines = text.splitlines()
    found, i = [], 0
    while i < len(lines):
        line = lines[i]
        if line[:1].isalpha() and not line.startswith(NOT_FUNCTIONS) and not line.rstrip().endswith(";"):
            opening = next((j for j in range(i, min(i + 8, len(lines))) if lines[j].rstrip().endswith("{")),
                           None)
            if opening is not None and not lines[opening].rstrip().endswith("= {"):
                end = next((k for k in range(opening + 1, len(lines)) if lines[k].startswith("}")), len(lines) - 1)
                if end - i + 1 > limit:
                    found.append((i + 1, end - i + 1, line.strip()))
                i = end
        i += 1
    return found


class CodeShapeTest(CraterTestCase):
    def core_files(self):
        root = pathlib.Path(self.source_dir)
        files = sorted(p for p in (root / "solver" / "crater").rglob("*") if p.suffix in (".cpp", ".hpp"))
        self.assertGreater(len(files), 50, "the solver core's sources were found")
        return root, files

    def test_the_checker_finds_a_long_function(self):
        body = "\n".join(f"  x += {k};" for k in range(70))
        text = f"namespace a {{\n\nint long_one(int x,\n             int y) {{\n{body}\n  return x;\n}}\n\n" \
               f"int short_one() {{\n  return 1;\n}}\n}}  // namespace a\n"
        found = long_functions(text)
        self.assertEqual([(3, 74)], [(first, length) for first, length, _ in found])

    def test_no_function_of_the_core_is_longer_than_a_screen(self):
        root, files = self.core_files()
        for path in files:
            for first, length, signature in long_functions(path.read_text()):
                self.expect(False, f"{path.relative_to(root)}:{first}: {length} lines > {MAX_FUNCTION_LINES}: "
                                   f"{signature}")

    def test_no_file_of_the_core_is_over_400_lines(self):
        root, files = self.core_files()
        for path in files:
            name = str(path.relative_to(root))
            if name in LONG_FILES:
                continue
            count = len(path.read_text().splitlines())
            if count > MAX_FILE_LINES:
                self.expect(False, f"{name}: {count} lines > {MAX_FILE_LINES}")


if __name__ == "__main__":
    run_tests()
