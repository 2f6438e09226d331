"""Writes generated files, or (--check) lists those that differ from what would be written: the
ladder's scenes and studies are generated and committed, and a test checks them."""
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def write_or_check(files, what, generator):
    """`files`: {path: text}. Writes each (printing its name), or with --check in the command line
    exits naming the stale ones and `generator`, the script that writes them."""
    stale = []
    for path, text in files.items():
        if "--check" in sys.argv:
            if not path.exists() or path.read_text() != text:
                stale.append(path.name)
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")
    if stale:
        sys.exit(f"stale {what} (run {generator}): {', '.join(stale)}")
