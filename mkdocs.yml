site_name: cagekit
site_description: Whole-hand caging manipulation for back-drivable robot hands
repo_name: cagekit
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  /hooks/
  /figures/*.py
hooks:
  - docs/hooks/cli_reference.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    primary: indigo
nav:
  - Getting started: index.md
  - The model: model.md
  - "Tutorial: design your own hand": tutorial.md
  - Example notebook: notebook.md
  - Hand files: handfiles.md
  - "Importing MJCF / URDF": import.md
  - Command line: cli.md
  - API reference: api.md
  - Architecture: architecture.md
  - Studies:
      - Planar design study: design.md
      - The T42 in metres: t42.md
      - Reproducing the dissertation: reproduction.md
  - Changelog: changelog.md
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_signature_annotations: true
            separate_signature: false
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 3
            show_submodules: false
validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
