# The flexsat documentation site: `pip install ".[docs]"`, then `mkdocs build --strict`
# (or `mkdocs serve`). The build regenerates docs/reference.md from flexsat.model.SCHEMA
# (the hook below); tests/test_docs.py builds the site with --strict.
site_name: flexsat
site_description: Dynamics of flexible spacecraft and flexible multibody systems built from geometrically exact rods
docs_dir: docs

theme:
  name: mkdocs
  navigation_depth: 3

hooks:
  - docs/gen_reference.py  # on_pre_build: writes docs/reference.md

# The Python API page (docs/api.md) from the docstrings; naming plugins drops the default
# search, so it is named too.
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]  # from a checkout; an installed flexsat is found on sys.path
          options:
            docstring_style: null  # prose docstrings, no Args:/Returns: sections
            extensions:
              - docs/griffe_roles.py  # :class:`X` and the like as code
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            show_attribute_values: false  # SCHEMA is hundreds of lines
            show_if_no_docstring: true
            heading_level: 3
            members_order: [__all__, source]
            filters: ["!^_"]  # nor dunders: __init__ is merged into the class
            merge_init_into_class: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true

# Scripts in docs/ are tools, not pages.
exclude_docs: |
  *.py

markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - attr_list

# Everything that is a warning fails `mkdocs build --strict`: a page missing from the nav, a
# nav entry or a link to a missing page or anchor.
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn

nav:
  - Home: index.md
  - User guide: user-guide.md
  - Troubleshooting: troubleshooting.md
  - Parameter sweeps: sweeps.md
  - Gallery:
      - gallery/index.md
      - bend45: gallery/bend45.md
      - cantilever-rollup: gallery/cantilever-rollup.md
      - flying-beam-3d: gallery/flying-beam-3d.md
      - closed-loop-chain: gallery/closed-loop-chain.md
      - flying-scissors: gallery/flying-scissors.md
      - hub-appendages: gallery/hub-appendages.md
      - satellite-libration: gallery/satellite-libration.md
      - satellite-libration-dt100: gallery/satellite-libration-dt100.md
      - orbit-transfer: gallery/orbit-transfer.md
      - free-free-beam-modes: gallery/free-free-beam-modes.md
      - column-near-buckling: gallery/column-near-buckling.md
      - hub-appendages-modes: gallery/hub-appendages-modes.md
      - spinning-blade-modes: gallery/spinning-blade-modes.md
      - spin-up: gallery/spin-up.md
      - slew-manoeuvre: gallery/slew-manoeuvre.md
      - gravity-gradient: gallery/gravity-gradient.md
      - boom-libration: gallery/boom-libration.md
  - Reference:
      - Model-file reference: reference.md
      - Model files: model-format.md
      - Command line: cli.md
      - Python API: api.md
      - Plots: plot.md
      - Results files: results.md
      - Reliability: reliability.md
      - Conventions: conventions.md
  - Design:
      - Architecture: architecture.md
      - Theory: theory.md
      - Theory notes: theory-notes.md
