# Conda environment of every pipeline job (`conda:` on the rules), used with
#   snakemake --sdm conda --cores 2 all
# It holds drillsim's dependencies and setuptools (the build backend), with their bounds in
# pyproject.toml, the one source of them (tests/test_dependencies.py fails when this list
# differs from it); drillsim itself is installed from this checkout by
# drillsim.post-deploy.sh (editable, so the jobs run the sources whose fingerprint the
# pipeline records). Snakemake (the workflow extra) is not needed in it: the jobs only run
# `drillsim ...` and Python scripts.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - setuptools>=64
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
