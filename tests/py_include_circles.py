"""No circle among the solver's files (issue 31): a file and its header are one unit
(crater/simulation.{hpp,cpp} is `crater/simulation`), a unit depends on the units whose headers
any of its files includes, and no chain of those dependencies comes back to where it started.
Such a circle (simulation.cpp -> diagnostics/energy.hpp -> simulation.hpp, say) means the two
cannot be read, tested or moved into libraries of their own apart. The Python client's modules
are checked the same way by their imports.

usage: py_include_circles.py --source-dir REPO --binary-dir BUILD
"""
import ast
import pathlib
import re

from crater_test_support import CraterTestCase, run_tests

INCLUDE = re.compile(r'^#include "([^"]+)"', re.M)


def circles(graph):
    """The strongly connected sets of more than one unit (Tarjan's algorithm, iterative)."""
    index, low, on_stack, stack, found = {}, {}, set(), [], []
    counter = 0
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in graph:
                    continue
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def include_graph(root):
    """unit -> the units it includes, for the .hpp and .cpp files under root."""
    graph = {}
    for path in sorted(list(root.rglob("*.hpp")) + list(root.rglob("*.cpp"))):
        unit = path.relative_to(root).with_suffix("").as_posix()
        targets = graph.setdefault(unit, set())
        for included in INCLUDE.findall(path.read_text()):
            target = pathlib.PurePosixPath(included).with_suffix("").as_posix()
            if target != unit and (root / included).exists():
                targets.add(target)
    return graph


def imported_modules(text):
    """The names of the crater_client modules a module's code imports, wherever in the code (a
    function's late import too) and in any form: `from .x import`, `from . import x, y`,
    `from crater_client import x`, `import crater_client.x`. Docstrings are not code."""
    names = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if (node.level and not module) or module == "crater_client":
                names.update(alias.name for alias in node.names)
            elif node.level:
                names.add(module.split(".")[0])
            elif module.startswith("crater_client."):
                names.add(module.split(".")[1])
        elif isinstance(node, ast.Import):
            names.update(alias.name.split(".")[1] for alias in node.names
                         if alias.name.startswith("crater_client."))
    return names


def import_graph(package):
    graph = {}
    for path in sorted(package.glob("*.py")):
        graph[path.stem] = {name for name in imported_modules(path.read_text())
                            if name != path.stem and (package / f"{name}.py").exists()}
    return graph


class IncludeCirclesTest(CraterTestCase):
    def test_the_checker_finds_a_circle(self):
        self.assertEqual([["a", "b", "c"]], circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}))
        self.assertEqual([], circles({"a": {"b"}, "b": {"c"}, "c": set(), "d": {"a", "c"}}))

    def test_the_graph_sees_a_source_including_a_header_that_includes_its_own(self):
        # the circle the issue found: simulation.cpp includes energy.hpp, which included simulation.hpp
        graph = include_graph(pathlib.Path(self.source_dir) / "solver")
        self.assertIn("crater/simulation/simulation", graph)
        self.assertIn("crater/diagnostics/energy", graph["crater/simulation/simulation"])
        self.assertGreater(len(graph), 100, "the solver's files were found")

    def test_no_circle_among_the_solver_files(self):
        graph = include_graph(pathlib.Path(self.source_dir) / "solver")
        for component in circles(graph):
            self.expect(False, "units that include each other: " + ", ".join(component))

    def test_the_python_graph_sees_every_form_of_import(self):
        self.assertEqual({"a", "b", "c", "d", "e"}, imported_modules(
            "from . import a, b\n"
            "def late():\n    from .c import f\n"
            "from crater_client import d\n"
            "import crater_client.e\n"
            '"""from .docstring import nothing"""\n'))
        graph = import_graph(pathlib.Path(self.source_dir) / "client" / "python" / "crater_client")
        self.assertIn("study", graph["__init__"], "__init__'s late `from . import study`")

    def test_no_circle_among_the_python_client_modules(self):
        package = pathlib.Path(self.source_dir) / "client" / "python" / "crater_client"
        graph = import_graph(package)
        self.assertGreater(len(graph), 5, "the client's modules were found")
        for component in circles(graph):
            self.expect(False, "modules that import each other: " + ", ".join(component))


if __name__ == "__main__":
    run_tests()
