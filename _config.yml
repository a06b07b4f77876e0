# Jupyter Book 1.x configuration. The book must build offline: nothing here may
# point at a CDN or a launch service (Binder, Thebe, Colab, repository buttons).
title: "Contact, friction and impact in elastic structures"
author: "The vibrocontact authors, after R. Barauskas (Vibrotechnika 67, 1992)"
copyright: "2026"

# Only files in _toc.yml are built; the rest of the repository is not a book.
only_build_toc_files: true
exclude_patterns:
  - src/*
  - tests/*
  - .venv/*
  - .venv-*/*
  - build/*
  - _build/*
  - benchmarks/*
  - tools/*
  - .ci/*
  - .git/*
  - .pytest_cache/*
  - .hypothesis/*
  - .cache/*
  - "**.ipynb_checkpoints"
  - README.md

execute:
  # Every build re-runs every notebook: jupyter-cache hashes code cells only, so a
  # change in src/ would otherwise go unseen. tools/build-book.sh runs them first, in
  # parallel, into an empty _build/.jupyter_cache, and builds with a copy of this file
  # that reads it (execute_notebooks: cache); a plain `jupyter-book build .` runs them
  # here, one after the other.
  execute_notebooks: force
  timeout: 600
  allow_errors: false
  stderr_output: show

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence
    - deflist

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_download_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true
  comments:
    hypothesis: false
    utterances: false

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""
  deepnote_url: ""

sphinx:
  config:
    # Jupyter Book's default extensions without sphinx_thebe, plus the offline
    # MathJax. sphinx_thebe would put a CDN URL (unpkg) in every page, and in
    # this Sphinx it is set up twice ("THEBE_JS_URL has already been declared").
    # This list replaces the defaults, so sphinx.extra_extensions would be
    # ignored: add any new extension here.
    extensions:
      - sphinx_togglebutton
      - sphinx_copybutton
      - myst_nb
      - jupyter_book
      - sphinx_comments
      - sphinx_external_toc
      - sphinx.ext.intersphinx
      - sphinx_design
      - sphinx_book_theme
      # Serves MathJax 3 from _static/mathjax instead of a CDN.
      - sphinx-mathjax-offline
      # Exercises with toggled solutions, the algorithm box, the bibliography: each adds
      # only a local stylesheet (no script, no CDN).
      - sphinx_exercise
      - sphinx_proof
      - sphinxcontrib.bibtex
    # The toc is numbered, so the book's own equations and figures are numbered per
    # chapter, (3.2) and Fig. 5.1, and cannot be mistaken for the paper's (17) or Fig. 3
    # (which the text always cites in words: "paper, eq. (17)").
    numfig: true
    math_numfig: true
    math_eqref_format: "({number})"
    numfig_secnum_depth: 1
    numfig_format:
      figure: "Fig. %s"
      table: "Table %s"
      code-block: "Listing %s"
    bibtex_bibfiles:
      - book/references.bib
    bibtex_reference_style: author_year
    bibtex_default_style: plain
    # myst-nb would load require.js and the widget html-manager from CDNs on any
    # page with widget state; display.interact keeps widgets out of the built
    # pages, and this keeps the CDN scripts out even if one slips through.
    nb_ipywidgets_js: {}
    nb_merge_streams: true
    # Markdown shown by code cells (display(Markdown(...))) is parsed as MyST, so $...$ is math
    nb_render_markdown_format: myst
    html_show_sourcelink: false
    # pydata-sphinx-theme reads the colour mode from the page context; left
    # empty, its script logs "Got invalid theme mode" as a console error
    html_context:
      default_mode: light
    html_theme_options:
      use_download_button: false
      use_fullscreen_button: true
      use_repository_button: false
      use_issues_button: false
      use_edit_page_button: false
      launch_buttons: {}
      search_bar_text: "Search the book..."
