#!/bin/bash
# The insertion study (Table II: attitudes A-E x 3 stiffness methods = 15 runs, seed 0) of an old
# commit, run with this repository's venv: record, learn and evaluate experiment=insertion_stiffness.
# Written to re-measure the cell before issue 15's rework (README, "The cell before this rework").
#
#   bench/old_insertion_study.sh 63c024c      # in a detached worktree /tmp/wt-study-<commit> (removed after)
#   cp bench/old_insertion_study.sh /tmp/ && git bisect start 4d6a710 edf59a4 -- workbench conf \
#     && git bisect run /tmp/old_insertion_study.sh --bisect 14   # good = 14 of 15 insert
#
# Prints one line per run and "INSERTED n/15". --bisect N: runs the checked-out tree and exits 0 when
# n = N, 1 otherwise, 125 when the commit does not run. Logs: /tmp/old-insertion-study-<commit>.log.
# Old code is not edited. One setting is supplied: the venv's installed workbench metadata names the
# plug-in modules of today's main (entry points), which older trees lack, so a dist-info with the
# tree's own pyproject entry points goes first on PYTHONPATH (importlib.metadata keeps the first).
set -u
REPO=$(git rev-parse --show-toplevel) && cd "$REPO" || exit 125
VENV=$(cd "$(git rev-parse --git-common-dir)/.." && pwd)/.venv
if [ "${1:-}" = --bisect ]; then
  WANT=$2; T=$REPO; CLEANUP=""
else
  WANT=""; C=$(git rev-parse --short "$1") || exit 2
  T=/tmp/wt-study-$C; git worktree add --detach "$T" "$C" >/dev/null || exit 2
  CLEANUP=$T
fi
C=$(git -C "$T" rev-parse --short HEAD)
LOG=/tmp/old-insertion-study-$C.log; META=/tmp/old-insertion-study-meta-$C
: >"$LOG"; rm -rf "$META" "$T/recordings/insertion_stiffness"
PY=$VENV/bin/python
$PY - "$T" "$META" <<'EOF' || exit 125
import pathlib, sys, tomllib
tree, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
proj = tomllib.loads((tree / "pyproject.toml").read_text())["project"]
d = out / f"workbench-{proj['version']}.dist-info"
d.mkdir(parents=True)
(d / "METADATA").write_text(f"Metadata-Version: 2.1\nName: workbench\nVersion: {proj['version']}\n")
lines = ["[console_scripts]"] + [f"{k} = {v}" for k, v in proj.get("scripts", {}).items()]
for group, eps in proj.get("entry-points", {}).items():
    lines += ["", f"[{group}]"] + [f"{k} = {v}" for k, v in eps.items()]
(d / "entry_points.txt").write_text("\n".join(lines) + "\n")
EOF
workbench() {  # the tree's own CLI, niced (the machine is shared)
  echo "+ workbench $*" >>"$LOG"
  (cd "$T" && PYTHONPATH="$T:$META" nice -n 5 "$PY" -c \
    'import sys; from workbench.cli import main; sys.argv[0] = "workbench"; sys.exit(main())' "$@") >>"$LOG" 2>&1
}
OK=1
workbench record experiment=insertion_stiffness record.rerun=false \
  && workbench learn experiment=insertion_stiffness \
  && workbench evaluate experiment=insertion_stiffness || OK=0
N=""
if [ $OK = 1 ]; then
  RUN=$(ls -d "$T"/recordings/insertion_stiffness/*/ | tail -1)
  OUT=$($PY - "$RUN" <<'EOF'
import json, pathlib, sys
runs = json.loads((pathlib.Path(sys.argv[1]) / "evaluation.json").read_text())["insertion"]["runs"]
print("method             att steps ferr_mN fmax_mN height_mm lateral_um success")
for r in runs:
    print(f"{r['method']:18s} {r['attitude']:3s} {r['time_steps']:5d} {r['max_force_error_mN']:7.1f} "
          f"{r.get('max_force_mN', float('nan')):7.1f} {r.get('height_mm', float('nan')):9.3f} "
          f"{r.get('lateral_um', float('nan')):10.1f} {r['success']}")
print(f"INSERTED {sum(bool(r['success']) for r in runs)}/{len(runs)}")
EOF
)
  echo "$C"; echo "$OUT"; N=$(echo "$OUT" | sed -n 's/^INSERTED \([0-9]*\)\/.*/\1/p')
else
  echo "$C: the study did not run (see $LOG)"
fi
rm -rf "$META"
[ -n "$CLEANUP" ] && git worktree remove --force "$CLEANUP"
if [ -n "$WANT" ]; then
  [ -z "$N" ] && exit 125
  [ "$N" = "$WANT" ] && exit 0 || exit 1
fi
[ -n "$N" ]
