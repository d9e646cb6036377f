"""Sphinx configuration of bnp's documentation: the theory page and the API reference (numpydoc)."""

import bnp

project = "bnp"
author = "the bnp developers"
release = version = bnp.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
templates_path = ["_templates"]
myst_heading_anchors = 3

autosummary_generate = True
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
# every public function and class states its parameters and what it returns (warnings are errors in CI)
numpydoc_validation_checks = {"GL08", "PR01", "PR02", "PR03", "PR04", "PR05", "RT01", "RT02"}
numpydoc_validation_exclude = {r"\.__init__$", r"\._[a-z]"}
numpydoc_xref_param_type = False


html_theme = "alabaster"
html_theme_options = {"page_width": "1240px", "sidebar_width": "230px"}
html_title = f"bnp {release}"
# every cross-reference must resolve (CI builds with -W)
nitpicky = True
