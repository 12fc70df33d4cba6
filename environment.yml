# Conda environment for drillsim. pyproject.toml is the source of truth for the
# dependencies; keep this list in step with it.
#   conda env create -f environment.yml && conda activate drillsim
name: drillsim
channels:
  - conda-forge
  - bioconda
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
  - snakemake>=8.4.9
  - pytest>=7
  - pip:
      - -e .
