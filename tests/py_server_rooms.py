"""The server's rooms (issue 31, docs/server.md): a file in server/ includes only from its own
room and the rooms below it, so the arrows run one way and there is no circle. The order is
the one of server/CMakeLists.txt's add_subdirectory lines; api/ and dashboard/ are two front
ends on one level and include neither the other. The daemon (the files at the top of server/)
may include every room. No file in server/ is over 400 lines. craterd links no HDF5 and no MPI
(the parallel HDF5 build is not thread-safe, and the daemon has no ranks).

usage: py_server_rooms.py --source-dir REPO --binary-dir BUILD
"""
import pathlib
import re
import subprocess

from crater_test_support import CraterTestCase, run_tests

# Lowest first; a room's level is its index, and a room may include a level up to its own.
LEVELS = [("common",), ("config",), ("store",), ("launch",), ("jobs",), ("studies",), ("api", "dashboard")]
TOP = len(LEVELS)  # the daemon itself
MAX_FILE_LINES = 400
SOLVER_ONLY_LIBRARIES = re.compile(r"^\s*(lib(?:hdf5\S*|mpi\S*))\s", re.M)
INCLUDE = re.compile(r'^#include "server/(?:([a-z_]+)/)?[a-z_0-9.]+"', re.M)


def level_of(room):
    """The level of a room's name, TOP for the files at the top of server/ (room None)."""
    if room is None:
        return TOP
    return next((i for i, names in enumerate(LEVELS) if room in names), None)


def wrong_way(room, text):
    """The rooms that text, a file of `room`, includes against the order."""
    own = level_of(room)
    found = []
    for included in INCLUDE.findall(text):
        included = included or None
        if included == room:
            continue
        level = level_of(included)
        if level is None or level > own or (level == own and included != room):
            found.append(included or "server/ (the daemon)")
    return found


class ServerRoomsTest(CraterTestCase):
    def server_files(self):
        root = pathlib.Path(self.source_dir)
        files = sorted(p for p in (root / "server").rglob("*") if p.suffix in (".cpp", ".hpp"))
        self.assertGreater(len(files), 60, "the server's sources were found")
        return root, files

    def test_the_checker_finds_an_include_upwards(self):
        self.assertEqual(["jobs"], wrong_way("store", '#include "server/jobs/scheduler.hpp"\n'))
        self.assertEqual(["dashboard"], wrong_way("api", '#include "server/dashboard/http.hpp"\n'))
        self.assertEqual(["server/ (the daemon)"], wrong_way("jobs", '#include "server/daemon.hpp"\n'))
        self.assertEqual([], wrong_way("studies", '#include "server/jobs/job_id.hpp"\n'
                                                  '#include "server/config/craterd_config.pb.h"\n'))

    def test_every_room_is_known(self):
        root, files = self.server_files()
        for path in files:
            parts = path.relative_to(root / "server").parts
            room = parts[0] if len(parts) > 1 else None
            if level_of(room) is None:
                self.expect(False, f"{path.relative_to(root)}: a room not in LEVELS")

    def test_includes_run_from_higher_rooms_to_lower_ones(self):
        root, files = self.server_files()
        for path in files:
            parts = path.relative_to(root / "server").parts
            room = parts[0] if len(parts) > 1 else None
            for included in wrong_way(room, path.read_text()):
                self.expect(False, f"{path.relative_to(root)} ({room or 'daemon'}) includes from {included}")

    def test_no_file_of_the_server_is_over_400_lines(self):
        root, files = self.server_files()
        for path in files:
            count = len(path.read_text().splitlines())
            if count > MAX_FILE_LINES:
                self.expect(False, f"{path.relative_to(root)}: {count} lines > {MAX_FILE_LINES}")

    def solver_only_libraries(self, executable):
        """The HDF5 and MPI libraries the dynamic loader resolves for an executable, by ldd."""
        path = pathlib.Path(self.binary_dir) / executable
        self.assertTrue(path.exists(), f"{path} was built")
        listing = subprocess.run(["ldd", str(path)], capture_output=True, text=True, check=True).stdout
        return sorted(set(SOLVER_ONLY_LIBRARIES.findall(listing)))

    def test_craterd_links_no_hdf5_and_no_mpi(self):
        # The solver does, through the same ldd reading: the check can see them.
        solver = self.solver_only_libraries("solver/crater-solve")
        self.assertTrue(any(name.startswith("libhdf5") for name in solver), solver)
        self.assertTrue(any(name.startswith("libmpi") for name in solver), solver)
        self.assertEqual([], self.solver_only_libraries("server/craterd"))


if __name__ == "__main__":
    run_tests()
