# Jupyter Book 1.0.4 configuration for the polarsmc book.
title: "polarsmc: sliding-mode tracking in polar coordinates, reproduced"
author: polarsmc developers
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, .venv, "**.ipynb_checkpoints", polarsmc, tests, benchmarks, README.md]

execute:
  # cache: `make book` first drops from the cache each notebook whose key (its code, the
  # package's sources, the lock: book/_ext/downloads.py) changed, executes those into it
  # two at a time and then builds; run on its own, a build reuses that cache (e.g.
  # `make pdf` after `make book` shows the same numbers), so always build through make
  execute_notebooks: cache
  cache: _build/.jupyter_cache
  timeout: 600
  allow_errors: false
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath
    - substitution
  myst_dmath_double_inline: true

bibtex_bibfiles:
  - book/references.bib

html:
  favicon: book/_static/favicon.png
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_download_button: true
  use_multitoc_numbering: true
  home_page_in_navbar: true
  comments:
    hypothesis: false
    utterances: false

launch_buttons:
  thebe: false
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""

repository:
  url: ""

sphinx:
  extra_extensions:
    - sphinx_proof
  local_extensions:
    offline: book/_ext
    # the download menu offers the executed notebook (with outputs) beside the source
    downloads: book/_ext
  config:
    # everything the HTML needs is served with it: no CDN, no intersphinx
    html_static_path: [book/_static]
    html_css_files: [print.css]
    html_extra_path: [book/_extra]
    mathjax_path: mathjax/tex-chtml.js
    mathjax3_config:
      tex:
        tags: none
    numfig_format:
      figure: "Figure %s"
      table: "Table %s"
    nb_execution_raise_on_error: true
    nb_execution_show_tb: true
    intersphinx_mapping: {}
    html_context:
      default_mode: light
    html_theme_options:
      use_download_button: true
      use_fullscreen_button: false
      search_bar_text: Search the book
    bibtex_reference_style: author_year
    suppress_warnings: ["mystnb.unknown_mime_type"]
