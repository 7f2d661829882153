# picked up automatically by Snakemake (>= 8) when run from the project folder
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: false
max-checksum-file-size: 16MB  # a gather re-run byte-identical re-runs nothing after it (docs/workflow.md, Re-running one stage)
