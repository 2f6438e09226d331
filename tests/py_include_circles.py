"""No circle among the solver's files (issue 31): a file and its header are one unit
(crater/simulation.{hpp,cpp} is `crater/simulation`), a unit depends on the units whose headers
any of its files includes, and no chain of those dependencies comes back to where it started.
Such a circle (simulation.cpp -> diagnostics/energy.hpp -> simulation.hpp, say) means the two
cannot be read, tested or moved into libraries of their own apart. The Python client's modules
are checked the same way by their imports.

The solver's folders are checked the same way one level up: a folder (crater/contact/, the files
at the top of crater/ as ".") depends on the folders its files include, no folder comes back to
itself through them, and each folder's library in solver/CMakeLists.txt (FOLDER_LIBRARIES) links
exactly the folders' libraries its files include, so that the include arrows and the link arrows
are the same and a static library in a circle cannot hide one.

usage: py_include_circles.py --source-dir REPO --binary-dir BUILD
"""
import ast
import pathlib
import re

from crater_test_support import CraterTestCase, run_tests

INCLUDE = re.compile(r'^#include "([^"]+)"', re.M)
# Each folder of solver/crater/ and its library, lowest layer first (docs/engine.md, "Where things
# live"); "." is the files at the top of crater/, the assembly.
FOLDER_LIBRARIES = {
    "core": "crater_core", "contact": "crater_contact", "state": "crater_state",
    "admission": "crater_admission", "model/scaling": "crater_scaling_laws", "model": "crater_model",
    "files": "crater_files", "io": "crater_io", "neighbor": "crater_neighbor",
    "forces": "crater_forces", "parallel": "crater_parallel", "mpi": "crater_mpi",
    "diagnostics": "crater_diagnostics", "simulation": "crater_simulation",
    "observers": "crater_observers", "spec": "crater_spec", ".": "crater_engine",
    "analysis": "crater_analysis", "run": "crater_run",
}
# Folders of generated headers (the build's crater/v1/*.pb.h) and the library that makes them.
GENERATED_FOLDERS = {"v1": "crater_proto"}
LINK_KEYWORDS = {"PUBLIC", "PRIVATE", "INTERFACE"}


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


def folder_of(path):
    """The folder of a path under crater/: "crater/model/scaling/x.hpp" -> "model/scaling",
    "crater/run_plan.hpp" -> "."."""
    parent = pathlib.PurePosixPath(path).parent.as_posix()
    return "." if parent == "crater" else parent.removeprefix("crater/")


def folder_includes(root):
    """folder -> the other folders its files include, for the files under root/crater/ (root is
    solver/); a generated folder counts as included, though its headers are in the build."""
    graph = {}
    for path in sorted(list((root / "crater").rglob("*.hpp")) + list((root / "crater").rglob("*.cpp"))):
        folder = folder_of(path.relative_to(root).as_posix())
        targets = graph.setdefault(folder, set())
        for included in INCLUDE.findall(path.read_text()):
            if not included.startswith("crater/"):
                continue
            other = folder_of(included)
            if other != folder and ((root / included).exists() or other in GENERATED_FOLDERS):
                targets.add(other)
    return graph


def cmake_links(text):
    """library -> the targets its target_link_libraries calls name, and the libraries the text
    declares (add_library, or this project's crater_folder), from a CMakeLists.txt."""
    code = re.sub(r"#.*", "", text)
    declared = set(re.findall(r"\b(?:add_library|crater_folder)\(\s*([\w:]+)", code))
    links = {}
    for name, items in re.findall(r"\btarget_link_libraries\(\s*([\w:]+)([^)]*)\)", code):
        links.setdefault(name, set()).update(w for w in items.split() if w not in LINK_KEYWORDS)
    return declared, links


def wrong_links(graph, links, libraries):
    """What each folder's library links against its files' includes: "<library> lacks <other>"
    for an included folder whose library it does not link, "<library> links <other> but includes
    nothing of it" for a folder library it links without including it."""
    found = []
    for folder, included in sorted(graph.items()):
        library = libraries[folder]
        wanted = {libraries.get(other, f"crater/{other}'s library") for other in included}
        linked = links.get(library, set()) & set(libraries.values())
        found += [f"{library} lacks {other}" for other in sorted(wanted - linked)]
        found += [f"{library} links {other} but includes nothing of it" for other in sorted(linked - wanted)]
    return found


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

    def folders(self):
        solver = pathlib.Path(self.source_dir) / "solver"
        graph = folder_includes(solver)
        self.assertGreater(len(graph), 10, "the solver's folders were found")
        return solver, graph

    def test_the_folder_checker_finds_a_missing_link_and_one_too_many(self):
        declared, links = cmake_links(
            "add_library(lib_a STATIC a.cpp)  # add_library(not_one)\n"
            "crater_folder(lib_b b)\n"
            "target_link_libraries(lib_a PUBLIC lib_c\n  Eigen3::Eigen)\n"
            "target_link_libraries(lib_b INTERFACE lib_c)\n")
        self.assertEqual({"lib_a", "lib_b"}, declared)
        self.assertEqual({"lib_a": {"lib_c", "Eigen3::Eigen"}, "lib_b": {"lib_c"}}, links)
        libraries = {"a": "lib_a", "b": "lib_b", "c": "lib_c"}
        self.assertEqual(["lib_a lacks lib_b", "lib_a links lib_c but includes nothing of it"],
                         wrong_links({"a": {"b"}, "b": {"c"}, "c": set()}, links, libraries))
        self.assertEqual([], wrong_links({"a": {"c"}, "b": {"c"}, "c": set()}, links, libraries))
        self.assertEqual([["a", "b"]], circles({"a": {"b"}, "b": {"a"}, "c": {"a"}}))

    def test_the_folder_graph_sees_folders_subfolders_and_the_top(self):
        self.assertEqual("model/scaling", folder_of("crater/model/scaling/lambert_w.hpp"))
        self.assertEqual(".", folder_of("crater/run_plan.hpp"))
        _, graph = self.folders()
        self.assertIn("diagnostics", graph["simulation"])
        self.assertIn("v1", graph["spec"], "a generated header counts")
        self.assertIn("model/scaling", graph["model"])

    def test_every_folder_of_the_solver_is_a_library(self):
        solver, graph = self.folders()
        declared, _ = cmake_links((solver / "CMakeLists.txt").read_text())
        for folder in sorted(set(graph) - set(GENERATED_FOLDERS)):
            self.expect(folder in FOLDER_LIBRARIES, f"crater/{folder} has a library in FOLDER_LIBRARIES")
        for folder, library in FOLDER_LIBRARIES.items():
            self.expect(library in declared, f"{library} (crater/{folder}) is declared in solver/CMakeLists.txt")

    def test_no_circle_among_the_solver_folders(self):
        _, graph = self.folders()
        for component in circles(graph):
            self.expect(False, "folders that include each other: " + ", ".join(component))

    def test_each_folder_library_links_exactly_the_folders_it_includes(self):
        solver, graph = self.folders()
        _, links = cmake_links((solver / "CMakeLists.txt").read_text())
        libraries = {**FOLDER_LIBRARIES, **GENERATED_FOLDERS}
        graph = {folder: included for folder, included in graph.items() if folder in FOLDER_LIBRARIES}
        for problem in wrong_links(graph, links, libraries):
            self.expect(False, problem)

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
