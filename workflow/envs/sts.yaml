# Software environment of every rule (used with --sdm conda). The README's setup installs the
# same packages into a virtual environment instead; both install the project itself from
# the repository root.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
