"""Sphinx configuration of the liggghts-sinter documentation: Markdown (MyST) pages, the
pydata theme, the Python API from docstrings. Build: ``python3 -m sphinx -W -b html docs
docs/_build/html`` (``./run-tests.sh`` builds it, tests/test_docs.py); open
``docs/_build/html/index.html``. Tables of measured numbers and the figure gallery are rendered
at build time from the result files of the repository (docs/_ext/results.py)."""
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / "postproc" / "src"), str(HERE / "_ext")]

project = "liggghts-sinter"
author = "the liggghts-sinter developers"
copyright = "2026, the liggghts-sinter developers"

extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax", "results",
              "loop_figures", "gallery"]
myst_enable_extensions = ["colon_fence", "dollarmath", "deflist"]
myst_heading_anchors = 3
source_suffix = {".md": "markdown"}
exclude_patterns = ["_build", "_generated", "results/loop_alumina", "gallery/README.md"]
html_theme = "pydata_sphinx_theme"
html_title = "liggghts-sinter"
html_theme_options = {"navigation_depth": 2, "show_toc_level": 2}
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False}
napoleon_google_docstring = False
nitpicky = False
suppress_warnings = ["myst.header"]
