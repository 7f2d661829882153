# Software environment of every rule (used with `snakemake --use-conda`): the same pinned
# packages as environment.txt, plus fishbeam itself from this checkout.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r ../../environment.txt
      - -e ../..
