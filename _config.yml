# Jupyter Book 1.x configuration. The book is built from the repository root: `make book`.
title: "Another Model of the World"
author: "The worldmodel authors, after H. Mellmann (2011)"
copyright: "2026"
logo: ""
description: >-
  An executable, tested companion to H. Mellmann's diploma thesis "Ein anderes Modell der
  Welt - Alternative Methoden zur Lokalisierung mobiler Roboter" (HU Berlin, 2011).

only_build_toc_files: true
exclude_patterns:
  - .venv
  - .venv/**
  - _build
  - _build/**
  - src
  - tests
  - benchmarks
  - figures
  - .ci
  - "**/.ipynb_checkpoints"
  - .pytest_cache
  - .hypothesis
  - tools
  - exercises/solutions
  - README.md
  - _config.ci.yml

execute:
  # tools/execute_chapters.py fills the cache first (two notebooks at a time); the build and the
  # PDF build take every notebook from it (`make test` empties it first: see the Makefile)
  execute_notebooks: cache
  # per cell (s): the slowest cell takes ~40 s; a lost kernel message fails the build here,
  # naming the chapter and the cell, instead of waiting 15 minutes
  timeout: 300
  allow_errors: false
  run_in_temp: false

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - deflist
    - dollarmath
    - html_image
    - substitution

bibtex_bibfiles:
  - book/references.bib

# The book's published repository: the one setting for its address. While it is empty, the
# site shows no repository or launch button and no page names an address (book/_ext/
# repository.py, which also turns the repository button on once it is set).
repository:
  url: ""
  path_to_book: ""
  branch: main

# Binder starts JupyterLab from the repository, whose chapters open as notebooks (jupytext).
# No Colab button: Colab opens .ipynb only, and the chapters are MyST Markdown; the executed
# .ipynb of each page is in the page's download menu.
launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: "https://mybinder.org"

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: false
  extra_footer: >-
    Built from the tested package <code>worldmodel</code>; every figure is computed when the
    book is built.

# The PDF edition, `make pdf`: LaTeX with xelatex (jupyter-book's pdflatex builder; its
# pdfhtml path does not work with this book). book/_ext/latex_numbers.py writes the thesis'
# numbers into the LaTeX and picks the LaTeX class; README.md lists the Debian packages.
latex:
  latex_engine: xelatex
  latex_documents:
    targetname: worldmodel.tex

sphinx:
  local_extensions:
    thesis_numbers: book/_ext
    site_fixes: book/_ext
    bibstyle: book/_ext
    latex_numbers: book/_ext
    solutions: book/_ext
    shared_forms: book/_ext
    api_reference: book/_ext
    repository: book/_ext
  extra_extensions:
    # the API reference (book/api): autodoc reads the installed package's docstrings,
    # numpydoc renders their Parameters/Returns/Raises sections
    - sphinx.ext.autodoc
    - numpydoc
    - sphinx_proof
    - sphinx_exercise
    - sphinx-mathjax-offline
  config:
    autodoc_typehints: none
    autodoc_member_order: bysource
    numpydoc_show_class_members: false
    numpydoc_class_members_toctree: false
    numpydoc_xref_param_type: false
    # the book's math macros, one definition for every page: MathJax reads them here, the
    # PDF's preamble is written from them (book/_ext/latex_numbers.py), the JupyterLab copy
    # expands them (tools/lab_notebooks.py); operators are upright, not products of letters
    mathjax3_config:
      tex:
        macros:
          Amb: "\\operatorname{Amb}"
          IK: "\\operatorname{IK}"
          atantwo: "\\operatorname{atan2}"
    numfig: true
    math_numfig: true
    math_eqref_format: "({number})"
    numfig_format:
      figure: "Figure %s"
      table: "Table %s"
      code-block: "Listing %s"
      section: "Section %s"
    html_show_copyright: false
    # pydata-sphinx-theme logs "invalid theme mode" on a first visit without it
    html_context:
      default_mode: auto
    html_last_updated_fmt: ""
    bibtex_reference_style: author_year
    bibtex_default_style: worldmodel
    nb_merge_streams: true
    nb_render_markdown_format: myst
    # plotting.explorer() outputs a live ipywidgets view *and* a kernel-free text/html control
    # (range inputs + precomputed images); without a kernel the widget would be a dead slider,
    # so the HTML builders rank text/html (30) above the widget view (default 10).
    nb_mime_priority_overrides:
      - [html, application/vnd.jupyter.widget-view+json, 35]
      - [dirhtml, application/vnd.jupyter.widget-view+json, 35]
      - [singlehtml, application/vnd.jupyter.widget-view+json, 35]
    # offline ipywidgets: the html-manager and require.js are vendored from npm into
    # _build/vendor by `make book` (never committed) and copied to the site root.
    html_extra_path:
      - _build/vendor
    nb_ipywidgets_js:
      "../vendor/require.min.js":
        "data-worldmodel": "vendored"
      "../vendor/widgets-shim.js":
        "data-worldmodel": "vendored"
      "../vendor/html-manager/dist/embed-amd.js":
        "data-jupyter-widgets-cdn": "../vendor/npm/"
        "data-jupyter-widgets-cdn-only": "true"
