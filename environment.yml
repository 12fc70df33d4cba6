# Conda environment for drillsim: the library's dependencies, Snakemake (the workflow extra),
# pytest with pytest-xdist (`make test` uses it) and psutil (the pipeline tests), with their
# bounds in pyproject.toml, the one source of them (tests/test_dependencies.py fails when
# this list differs from it).
# Snakemake comes from PyPI (conda's is bioconda's), so that conda-forge is the only channel.
#   conda env create -f environment.yml && conda activate drillsim
name: drillsim
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - numpy>=1.26
  - scipy>=1.11
  - numba>=0.59
  - xarray>=2024.1
  - netcdf4>=1.6
  - chaospy>=4.3
  - matplotlib>=3.8
  - pyyaml>=6
  - jsonschema>=4
  - pandas>=1.5
  - docutils>=0.18
  - pytest>=7
  - pytest-xdist>=3.5
  - psutil>=5.9
  - pip:
      - snakemake>=8.4.9
      - -e .
