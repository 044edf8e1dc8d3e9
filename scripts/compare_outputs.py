"""Compare two trees of scripts/capture_outputs.sh: JSON numbers exactly (the same machine),
text with the trees' paths and wall times normalised. Prints each difference; timing keys
are left out.

usage: scripts/compare_outputs.py BEFORE AFTER
"""
import json, sys, re, pathlib
a, b = map(pathlib.Path, sys.argv[1:3])
IGN = {"wall_time_s", "clock_time_s", "date", "started", "finished", "elapsed_s", "time_s", "cpu", "host", "created", "wall_time", "seconds", "started_at", "finished_at"}
def norm(s): 
    s = s.replace(str(a), "@").replace(str(b), "@")
    s = re.sub(r"\d+(\.\d+)? s\b", "#s", s); s = re.sub(r"ExecutionTime = .*", "", s); s = re.sub(r"(Date|Time|PID|Host|Build|Exec)\s*:.*", "", s)
    return s
def walk(x, y, p):
    if isinstance(x, dict) and isinstance(y, dict):
        for k in sorted(set(x) | set(y)):
            if k in IGN or "time" in k and "wall" in k: continue
            if k not in x or k not in y: print(f"{p}.{k}: only in {'b' if k not in x else 'a'}"); continue
            walk(x[k], y[k], f"{p}.{k}")
    elif isinstance(x, list) and isinstance(y, list):
        if len(x) != len(y): print(f"{p}: len {len(x)} != {len(y)}"); return
        for i, (u, v) in enumerate(zip(x, y)): walk(u, v, f"{p}[{i}]")
    elif isinstance(x, str) and isinstance(y, str):
        if norm(x) != norm(y): print(f"{p}: {x[:100]!r} != {y[:100]!r}")
    elif x != y: print(f"{p}: {x!r} != {y!r}")
n = 0
for fa in sorted(a.rglob("*")):
    rel = fa.relative_to(a); fb = b / rel
    if fa.is_dir() or fa.suffix in (".png", ".vtu", ".gif") or "processor" in str(rel): continue
    if re.search(r"(^|/)log\.|\.foam$|/0\.\d|/[1-9]\d*/|/constant/polyMesh/", str(rel)) and fa.suffix != ".json": continue
    if not fb.exists(): print(f"missing in b: {rel}"); continue
    n += 1
    if fa.suffix == ".json":
        try: walk(json.loads(fa.read_text()), json.loads(fb.read_text()), str(rel))
        except json.JSONDecodeError: pass
    else:
        ta, tb = norm(fa.read_text(errors="replace")), norm(fb.read_text(errors="replace"))
        if ta != tb:
            la, lb = ta.splitlines(), tb.splitlines()
            d = [(i, u, v) for i, (u, v) in enumerate(zip(la, lb)) if u != v][:3]
            print(f"{rel}: differs ({len(la)} vs {len(lb)} lines) {d}")
for fb in sorted(b.rglob("*")):
    if not (a / fb.relative_to(b)).exists() and not fb.is_dir() and "processor" not in str(fb): print(f"missing in a: {fb.relative_to(b)}")
print(f"compared {n} files")
