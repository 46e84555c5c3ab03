# @package hydra.launcher
# Slurm preset for `workbench record --multirun`: the installed hydra-submitit-launcher's
# `submitit_slurm` config with defaults sized for one recording job (one sweep point = one job).
#
#   workbench record --multirun seed=0,1,2,3 hydra/launcher=slurm hydra.launcher.partition=cpu
#   workbench record --multirun seed=range(16) demos=20 hydra/launcher=slurm \
#       hydra.launcher.partition=cpu hydra.launcher.timeout_min=30 hydra.launcher.account=myproj
#
# (or `hydra/launcher=submitit_slurm` for the plugin's bare defaults; locally use
# `hydra/launcher=joblib` or `hydra/launcher=submitit_local`.) Every key of submitit_slurm can be
# overridden with hydra.launcher.KEY=...; `--cfg hydra -p hydra.launcher` prints them all.
#
# The jobs run the submitting interpreter (this venv's python) on the compute nodes, so the repo and
# the venv must be on a shared filesystem; hydra.launcher.setup='[module load ...]' adds shell lines
# to the sbatch script. Recordings go to the sweep dir, ${recordings_dir}/${name}/multirun_<time>/<job num>;
# submitit's logs and pickles go to <sweep dir>/.submitit/<job id>/.
defaults:
  - submitit_slurm

# Slurm partition (sbatch --partition); null = the cluster's default partition.
partition: null
# Wall-clock limit per job, minutes (sbatch --time). A demonstration takes ~10 s of one core
# (default config, 1 ms physics), so 60 min covers a few hundred demos per job. Size it so the
# sweep point finishes: signal_delay_s (120 s) before the limit, submitit signals the job (USR2)
# and ends it by raising an exception in it; the demo in progress is cut short.
timeout_min: 60
# CPUs per job: the simulation process plus the writer process that encodes images and writes
# the MCAP and Rerun files beside it.
cpus_per_task: 2
# Memory per node, GB (sbatch --mem). A default run peaks at ~0.5 GB (simulation + writer).
mem_gb: 2
# One task on one node: a recording is a single process (plus its writer), not an MPI job.
nodes: 1
tasks_per_node: 1
# Times a timed-out job is requeued. A requeued job restarts from demo 0 in the same directory
# (the recorder does not resume), so keep 0 (the plugin's default) and raise timeout_min instead.
# (A job preempted by Slurm is requeued by submitit whatever this says: it also restarts at demo 0.)
max_num_timeout: 0
