# picked up automatically by Snakemake (>= 8) when run from the project folder
cores: 2
printshellcmds: true
rerun-incomplete: true
keep-going: false
