# Snakemake profile for SLURM clusters (snakemake-executor-plugin-slurm 2.8.0, pinned in
# requirements.txt). From the repository root, on the login node:
#   snakemake --profile profiles/slurm --configfile config/population.yaml
# Edit for your cluster (see README.md, "Cluster use (SLURM)"):
#   default-resources.slurm_partition   your CPU partition (`sinfo -s` lists them)
#   default-resources.slurm_account     uncomment and set, if your cluster bills an account
#   set-resources.dense.slurm_partition your GPU partition; set-resources.dense.gpu the GPU count
# Each rule's own `resources:` (mem_mb, runtime in minutes) and `threads:` size it for the demo;
# `set-resources` / `set-threads` below override them for full-size captures (~300 phone photos).
# They are first guesses: after a first run, benchmarks/<stage>/<sample>.tsv holds each job's
# peak memory (max_rss, MB) and wall time (s); size the entries from those.
executor: slurm
jobs: 100                        # SLURM jobs queued or running at once
latency-wait: 60                 # seconds to wait for outputs to appear on the shared filesystem
keep-going: true                 # a failed sample does not stop the other samples
rerun-incomplete: true           # outputs of jobs killed mid-way are redone, not trusted
retries: 1                       # resubmit a failed job once (node failures, preemption)
printshellcmds: true
show-failed-logs: true
default-resources:
  slurm_partition: compute
  # slurm_account: my_account
  mem_mb: 4000
  runtime: 60                    # minutes
  cpus_per_task: threads         # one CPU per Snakemake thread of the rule
set-threads:
  sfm: 8
  dense: 8
set-resources:
  sfm:                           # SIFT and matching of ~300 full-resolution phone images
    mem_mb: 32000
    runtime: 480
  dense:                         # COLMAP PatchMatch stereo needs CUDA: run it on a GPU node
    slurm_partition: gpu
    gpu: 1
    mem_mb: 64000
    runtime: 480
  model:                         # scales the dense cloud (millions of points) to mm
    mem_mb: 16000
  tiller:                        # segments the full-size model into organs
    mem_mb: 16000
    runtime: 60
