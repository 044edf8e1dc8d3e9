#!/usr/bin/env bash
# Captures every command's outputs on a set of scenes, for a before/after comparison.
# usage: scripts/capture_outputs.sh OUTDIR   (from the checkout to capture; plug-in built)
set -euo pipefail
out=$1; rm -rf "$out"; mkdir -p "$out"
root=$(cd "$(dirname "$0")/.." && pwd)
fb=$root/.venv/bin/foam-bulk
export PYTHONPATH=$PWD
py=$root/.venv/bin/python
$fb fit cases/example-powder/shear.csv --compaction cases/example-powder/lambda.csv --rho-s 1400 \
  --lambda-min-stress 1500 -o "$out/material.json" --plots "$out/fit" > "$out/fit.out"
$fb --help > "$out/help.out"
for c in toolchain make-case run fit report export study; do $fb $c --help > "$out/help-$c.out"; done
mk() { # name, extra toml (appended after sed edits)
  local name=$1; shift
  sed "s|../example-powder/material.json|$PWD/cases/example-powder/material.json|" cases/paper-silo/scene.toml > "$out/$name.toml"
  for e in "$@"; do $py - "$out/$name.toml" "$e" <<'PY'
import sys,re
p,e=sys.argv[1],sys.argv[2]; s=open(p).read()
sec,kv=e.split(".",1); k,v=kv.split("=",1)
lines=s.splitlines(); out=[]; i=0; done=False; insec=False
for ln in lines:
    if ln.strip().startswith("["): insec = ln.strip()==f"[{sec}]"
    if insec and re.match(rf"^{k}\s*=",ln): out.append(f"{k} = {v}"); done=True; continue
    out.append(ln)
if not done:
    if f"[{sec}]" in s:
        j=out.index(f"[{sec}]"); out.insert(j+1,f"{k} = {v}")
    else: out += ["",f"[{sec}]",f"{k} = {v}"]
open(p,"w").write("\n".join(out)+"\n")
PY
  done
  $fb make-case "$out/$name.toml" -o "$out/$name" > "$out/$name.make.out" 2>&1 || true
  $fb run "$out/$name" -q > "$out/$name.run.out" 2>&1 || true
  $fb report "$out/$name" > "$out/$name.report.out" 2>&1 || true
}
mk paper
mk flat 'silo.hopper_half_angle_deg=90.0'
mk slot 'silo.shape="plane"'
mk noslip 'wall.type="noSlip"'
mk rounded 'silo.transition_radius=2.0'
mk density 'model.state="density"'
mk history 'model.state="history"' 'solver.iterations=300'
mk free 'outlet.type="free"' 'solver.iterations=400'
mk pimple 'solver.name="pimpleFoam"'
mk medium 'mesh.level="medium"'
mk particle 'material.particle_size=0.001' 'wall.en1991_material="cement"'
$fb export "$out/paper" -o "$out/paper.vtu" > "$out/export.out" 2>&1 || true
$fb study "$out/paper.toml" -o "$out/study" --mesh coarse,medium --nu-max 1e4,3e4 > "$out/study.out" 2>&1 || true
echo done
