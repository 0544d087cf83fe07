# Snakemake profile for one machine (the demo, a laptop, a workstation):
#   snakemake --profile profiles/local
cores: 2                 # raise to the cores you have; outputs do not depend on it
keep-going: true         # a failed sample does not stop the other samples
rerun-incomplete: true   # outputs of jobs killed mid-way are redone, not trusted
printshellcmds: true
show-failed-logs: true
