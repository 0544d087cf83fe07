# Conda environment for the report stage (for users who run with --software-deployment-method conda).
# The exact pins match requirements.txt.
channels:
  - conda-forge
  - bioconda
dependencies:
  - python=3.11
  - pip
  - pip:
      - numpy==2.4.6
      - scipy==1.17.1
      - pandas==3.1.2
      - pyyaml==6.0.4
      - matplotlib==3.11.2
