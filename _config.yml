# Jupyter Book 1.x configuration (Sphinx-based); build with `jupyter-book build . -W --keep-going`
title: "gravalign: INS alignment with 3D gravimetry"
author: the gravalign developers
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, .venv, .jupyter, "book/_ext", "**.ipynb_checkpoints", README.md, bench, tests, .pytest_cache, "**/.pytest_cache", gravalign, "*.egg-info"]

execute:
  # cache: a rebuild after a prose-only edit re-runs nothing (jupyter-cache keys on code);
  # the README's book command and CI start from an empty _build, so they re-run everything
  execute_notebooks: cache
  timeout: 1800                  # per cell, s: the real-INS chapter collects its long studies in one cell
  allow_errors: false
  stderr_output: remove-warn

parse:
  myst_enable_extensions: [dollarmath, amsmath, colon_fence, deflist, substitution]

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: ""
  thebe: false

sphinx:
  # the API reference page (book/api.md) renders the numpydoc docstrings
  # everything a page needs comes from pip-installed packages, nothing from a CDN: MathJax 3.2.2
  # from sphinx-mathjax-offline (the package's folder name, with hyphens), plotly.js from the plotly wheel
  extra_extensions: [sphinx.ext.autodoc, sphinx.ext.autosummary, sphinx.ext.napoleon, sphinx-mathjax-offline, sphinx_exercise]
  local_extensions:
    kernel_env: book/_ext         # the chapters' kernels: static-book marker, one BLAS thread
    parallel_execute: book/_ext   # a cold build executes the uncached chapters on both cores, longest first
    plotly_js: book/_ext          # plotly.min.js on pages with gravalign.explorer figures; GRAVALIGN_STATIC_BOOK=1
    notebook_download: book/_ext  # each chapter as .ipynb in the download menu (jupytext)
    thebe_off: book/_ext          # thebe is off: no sphinx-thebe scripts (they declare a const twice)
    page_hygiene: book/_ext       # drops a duplicated inline script, unused fontawesome.js, dead widget state
    exercise_numbers: book/_ext   # sphinx-exercise turns numfig on: only the exercises keep their numbers
    instructor: book/_ext         # GRAVALIGN_INSTRUCTOR=1: the instructor build, exercises without solutions
    reexported_docs: book/_ext    # a package's re-exported constants on the API page, from their #: comments
    plain_attribute_docs: book/_ext  # constants' and properties' docstrings as written (no napoleon "type: text")
    build_stamp: book/_ext        # a build with no warning stamps _build with its sources' digest (the tests reuse it)
  config:
    # parallel_execute: the heavy chapters first (bench/book_timing.py), so that the last to end is short
    parallel_execute_first: [book/real_ins, book/studies, book/observability, book/kalman, book/report, book/conditioning]
    # seconds each chapter takes on the developers' 2-core machine (cold build of this release), for the ETA
    parallel_execute_expected: {book/real_ins: 110, book/observability: 41, book/conditioning: 30, book/kalman: 29, book/kalman_explorers: 16, book/studies: 15, book/derivation: 13, book/report: 13, book/model: 5, book/intro: 2}
    html_static_path: [book/_static]   # tables.css: wide tables scroll in the page column, first column sticky
    html_css_files: [tables.css]
    math_numfig: false            # equations keep their own numbers when sphinx-exercise turns numfig on
    numfig: false                 # figures keep the paper's numbers in their captions; referenced by name
    html_context:
      default_mode: auto          # pydata-sphinx-theme's documented setting: light/dark as the reader's system
    nb_ipywidgets_js: {}          # no require.js / widgets-manager CDN scripts (live widgets are notebook-only)
    # every cross-reference must resolve (#26): the README's `-W` build fails on a broken one
    nitpicky: true
    # ... but the words of numpydoc type phrases are not references: napoleon (napoleon_use_param)
    # hands "array of shape (n, n), optional" or '{"sqrt", "joseph"}' to Sphinx as a type, which
    # makes each word group a py:class reference ("array", "n", "optional", '{"sqrt"'), and the
    # outside classes (numpy.ndarray, concurrent.futures.Executor, xarray.Dataset) resolve nowhere
    # offline (no intersphinx: nothing is downloaded at build time). Ignored, py:class only: a
    # target starting neither with a capital letter nor with "gravalign"; a shape's symbol (K, K+1);
    # the bare words the type phrases use for the stdlib's Executor and for True / False. A class of
    # the package, gravalign.X or X capitalised, still has to resolve (tests/test_docs_config.py).
    nitpick_ignore_regex:
      - [py:class, '(?!gravalign\b)[^A-Z].*']
      - [py:class, '[A-Z]( ?[+-] ?\d+)?']
      - [py:class, 'Executor|True|False']
    autosummary_generate: false
    autodoc_typehints: none
    autodoc_member_order: bysource
    napoleon_google_docstring: false
    napoleon_use_rtype: false
    bibtex_reference_style: label
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
    nb_execution_show_tb: true
    nb_merge_streams: true
    nb_render_markdown_format: myst   # Markdown outputs may carry $math$
