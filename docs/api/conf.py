"""Sphinx configuration of the API reference, built from the docstrings (tests/test_docs.py
builds it with warnings as errors): python -m sphinx -W -b html docs/api docs/api/_build."""

project = "rockassess"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_mock_imports = ["torch"]
napoleon_numpy_docstring = True
napoleon_google_docstring = False
nitpicky = False
html_theme = "alabaster"
exclude_patterns = ["_build"]
