# The documentation site: `pip install -e ".[docs]" && mkdocs build --strict` (CI runs it).
site_name: graspcli
site_description: Batch statics of robotic grasping, legged robots and cable-driven parallel robots
docs_dir: docs
site_dir: site
# Plain file names (page.html, not page/index.html), so the built site also opens from disk.
use_directory_urls: false
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  font: false            # no web fonts: the site makes no request off the machine
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
extra:
  generator: false      # no footer link off the site
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
  - pymdownx.highlight
  - attr_list
nav:
  - Home: index.md
  - Commands: commands.md
  - Systems:
      - Grasp specs: systems/grasp.md
      - Sampling and synthesis: systems/sampling.md
      - Target hands: systems/hands.md
      - Sampling with a gripper: systems/gripper.md
      - Legged robots: systems/legged.md
      - Cable robots: systems/cable.md
      - Contact kinematics: systems/kinematics.md
  - Concepts:
      - Conventions and contact models: concepts/contact-models.md
      - Force closure: concepts/force-closure.md
      - Quality metrics: concepts/quality.md
      - Force optimisation: concepts/forces.md
      - Batch and scale-out: concepts/batch.md
      - Outputs: concepts/outputs.md
      - Pictures: concepts/pictures.md
      - Limits and bad input: concepts/limits.md
      - Performance: concepts/performance.md
  - Python API: api.md
  - Development: development.md
