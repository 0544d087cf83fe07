# Conda environment for the grain classification stage (for users who run with
# --software-deployment-method conda). The exact pins match requirements.txt.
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
      - scikit-learn==1.9.1
      - xgboost==3.2.0
      - joblib==1.6.0
      - threadpoolctl==3.8.0             # cereal3d.classify.cv: one thread per fit
      - opencv-python-headless==4.14.0.94   # cereal3d.grains.traits (the trait registry)
