# Sphinx configuration of the Python client's API reference, rendered from the docstrings of
# client/python/crater_client (Debian's python3-sphinx; tests/py_example_notebook.py builds it
# with -W). Build by hand:
#   PYTHONPATH=client/python python3 -m sphinx -b html docs/api build/api-html
import crater_client

project = "crater_client"
author = "the crater project"
version = release = crater_client.__version__
extensions = ["sphinx.ext.autodoc"]
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "description"

html_theme = "alabaster"
html_title = f"crater_client {release}"
html_static_path = []
exclude_patterns = ["_build"]


def plain_text_docstring(app, what, name, obj, options, lines):
    """The package's docstrings are plain text (indented examples, x * y, δ_i): shown as written,
    in a literal block, rather than parsed as reStructuredText."""
    if any(line.strip() for line in lines):
        lines[:] = ["::", ""] + ["   " + line for line in lines] + [""]


def setup(app):
    app.connect("autodoc-process-docstring", plain_text_docstring)
