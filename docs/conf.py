"""Sphinx configuration of the wetgranular documentation site.

Built offline by ``make docs`` (``sphinx-build -W``: every warning is an error) into
``docs/_build/html``. Nothing is downloaded at build time: no intersphinx, no remote images.
The gallery (``docs/examples/plot_*.py``, sphinx-gallery) and the notebook pages (user guide
and tutorial, MyST-NB) are executed on every build.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import wetgranular  # noqa: E402

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

project = "wetgranular"
author = "the wetgranular developers"
copyright = "2026, the wetgranular developers"  # noqa: A001
version = release = wetgranular.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_nb",
    "sphinx_gallery.gen_gallery",
    "wg_apigen",
    "wg_links",
]

# The topic files docs/*.md (also read on GitHub) are folded into the user guide pages in
# docs/guide/ with ``{include}``; they are not pages of their own.
exclude_patterns = [
    "_build",
    "Thumbs.db",
    ".DS_Store",
    "auto_examples/**.ipynb",
    "auto_examples/**.py",
    "auto_examples/**.zip",
    "auto_examples/**.json",
    "auto_examples/**.md5",
    "examples",
    "_templates",
    "_ext",
] + sorted(p.name for p in HERE.glob("*.md") if p.name != "index.md")
templates_path = ["_templates"]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
nitpicky = False
# The topic files use ```csv blocks, for which Pygments has no lexer (shown as plain text).
suppress_warnings = ["misc.highlighting_failure"]

# ------------------------------------------------------------------ API reference
autosummary_generate = True
autosummary_ignore_module_all = False
autosummary_imported_members = False
autodoc_default_options = {"members": False}
autodoc_typehints = "none"  # the numpydoc sections state types and units
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# ------------------------------------------------------------------ notebooks (MyST-NB)
myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 3
nb_execution_mode = "force"
nb_execution_timeout = 300
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
# The kernels' sockets are encrypted with CurveZMQ keys that the kernel manager writes into
# each connection file: ipykernel >= 7 warns "Kernel is running over TCP without encryption"
# on stderr at every kernel start otherwise. (IPC transport would silence it too, but its
# socket files are named relative to each process's working folder, and MyST-NB starts the
# kernels in the page's folder: the kernel and this process would not meet.) The key pair is
# jupyter_client's ``curve_publickey`` / ``curve_secretkey`` of every kernel manager; MyST-NB
# creates its kernel managers (through jupyter-cache and nbclient) without a traitlets config
# to pass them in, so their defaults are set here, for this build process only.
import zmq  # noqa: E402
from jupyter_client.connect import ConnectionFileMixin  # noqa: E402

_public, _secret = zmq.curve_keypair()
ConnectionFileMixin.curve_publickey.default_value = _public
ConnectionFileMixin.curve_secretkey.default_value = _secret

# ------------------------------------------------------------------ gallery (sphinx-gallery)
os.environ.setdefault("WETGRANULAR_DOCS", "1")
sphinx_gallery_conf = {
    "examples_dirs": ["examples"],
    "subsection_order": [
        "examples/model",
        "examples/lab",
        "examples/scale",
        "examples/patterns",
    ],
    "gallery_dirs": ["auto_examples"],
    "filename_pattern": r"/plot_",
    "ignore_pattern": r"__init__\.py|_common\.py",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "min_reported_time": 0,
    "remove_config_comments": True,
    "download_all_examples": False,
    "backreferences_dir": None,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    # first the pyplot-free figures (while pyplot's own still have a manager), then pyplot's
    "image_scrapers": ("wg_scrapers.figure_objects", "matplotlib"),
    "reset_modules": ("matplotlib",),
    "write_computation_times": True,
}

# ------------------------------------------------------------------ HTML
html_theme = "pydata_sphinx_theme"
html_title = f"wetgranular {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"**": ["sidebar-nav-bs"]}
html_show_sourcelink = False
