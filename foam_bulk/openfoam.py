"""Where OpenFOAM, the plug-in and foam-bulk's solvers live, and the environment OpenFOAM's
binaries need.

Running and compiling need different ``WM_PROJECT_DIR`` values: the Debian binaries want
``/usr/share/openfoam``; wmake wants the source tree in ``build/toolchain/OpenFOAM``.
Only :func:`run_env` is used to start solvers; the Makefile handles compiling.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from foamlib import FoamFile

from foam_bulk._util import replace_atomically
from foam_bulk.errors import ToolchainError

__all__ = [
    "COLUMN_FLOOR_OBJECT",
    "COLUMN_KE_OBJECT",
    "CONVERGENCE_OBJECT",
    "DISCHARGE_FLUX_OBJECT",
    "DISCHARGE_SILO_OBJECT",
    "FILLING_JUDGED_FIELDS",
    "FILLING_SOLVER",
    "JUDGED_FIELDS",
    "MALLOC_ENV",
    "OPENFOAM_RUN_DIR",
    "OWN_SOLVERS",
    "PLUGIN_LIBRARY",
    "SEQUENCE_DIR",
    "TWO_PHASE_BINARY",
    "TWO_PHASE_JUDGED_FIELDS",
    "TWO_PHASE_SOLVER",
    "function_object_rows",
    "judged_fields",
    "plugin_library",
    "project_root",
    "require_binary",
    "run_env",
    "solver_bin_dir",
    "solver_binary",
    "stop_at_write_now",
]

#: WM_PROJECT_DIR for Debian's OpenFOAM binaries.
OPENFOAM_RUN_DIR = "/usr/share/openfoam"
#: File name of the viscosity plug-in, as written in a case's ``libs (...)``.
PLUGIN_LIBRARY = "libDruckerPragerCapViscosity.so"
#: the residuals convergence is judged on (the x-z plane of the case; the wedge's Uy stalls)
JUDGED_FIELDS = ("p", "Ux", "Uz")
#: controlDict's runTimeControl function object that stops a converged solver; it has one
#: condition per judged field, named after it
CONVERGENCE_OBJECT = "converged"
#: an interFoam silo's function objects, a row per step: the powder's volume flux out
#: through the outlet, and its volume in the silo (templates/system/controlDict.interFoam)
DISCHARGE_FLUX_OBJECT = "outletPowder"
DISCHARGE_SILO_OBJECT = "siloPowder"
#: a column case's function objects, a row per step: the powder's kinetic energy and its
#: area on the floor (templates/column/system/controlDict; foam-bulk run's rest watch)
COLUMN_KE_OBJECT = "powderKE"
COLUMN_FLOOR_OBJECT = "powderFloor"
#: foam-bulk's static solver of the filled silo at rest (src/bulkStressFoam, make solver)
FILLING_SOLVER = "bulkStressFoam"
#: what a bulkStressFoam run is judged on: its equilibrium residual (force imbalance over
#: the weight) and its plastic residual (change of the plastic strain); it stops by itself
FILLING_JUDGED_FIELDS = ("equilibrium", "plastic")
#: the solver of powder and air together (VOF; [solver] name = "interFoam"), as named in
#: controlDict's ``application``
TWO_PHASE_SOLVER = "interFoam"
#: the binary foam-bulk starts for it: interFoam with the cell reconstruction written out
#: (src/bulkInterFoam, make solver; docs/numerics/2026-12-18-interfoam-hopper.md)
TWO_PHASE_BINARY = "bulkInterFoam"
#: foam-bulk's own solvers (build/bin): the application's name -> the binary's
OWN_SOLVERS = {FILLING_SOLVER: FILLING_SOLVER, TWO_PHASE_SOLVER: TWO_PHASE_BINARY}
#: what an interFoam run is judged on: its p is p_rgh (p - rho gh, in Pa)
TWO_PHASE_JUDGED_FIELDS = ("p_rgh", "Ux", "Uz")
#: where a case keeps its coarser mesh levels ([solver] mesh_sequence): CASE/sequence/LEVEL
SEQUENCE_DIR = "sequence"


def function_object_rows(text: str) -> list[tuple[float, float]]:
    """(time, first value) of each complete line of a function object's .dat file
    (volFieldValue, surfaceFieldValue): '#' lines and lines that are no numbers skipped."""
    rows: list[tuple[float, float]] = []
    for line in text.splitlines():
        parts = line.split()
        if len(parts) < 2 or line.startswith("#"):
            continue
        try:
            rows.append((float(parts[0]), float(parts[1])))
        except ValueError:
            continue
    return rows


def project_root() -> Path:
    """The checkout that holds ``foam_bulk/`` (editable install)."""
    return Path(__file__).resolve().parent.parent


def plugin_library() -> Path:
    """Path of the built plug-in, ``FOAM_BULK_LIB`` or ``build/lib`` of the checkout."""
    env = os.environ.get("FOAM_BULK_LIB")
    lib_dir = Path(env) if env else project_root() / "build" / "lib"
    return lib_dir / PLUGIN_LIBRARY


def solver_bin_dir() -> Path:
    """Where foam-bulk's own solvers are: ``FOAM_BULK_BIN`` or ``build/bin`` of the
    checkout."""
    env = os.environ.get("FOAM_BULK_BIN")
    return Path(env) if env else project_root() / "build" / "bin"


def solver_binary(app: str) -> str:
    """The command that starts solver ``app`` (controlDict's application): the full path of
    foam-bulk's own binary for bulkStressFoam and interFoam (:data:`OWN_SOLVERS`; a
    ToolchainError with the fix when it is not built), else ``app`` (OpenFOAM's, on
    PATH)."""
    binary = OWN_SOLVERS.get(app)
    if binary is None:
        return app
    path = solver_bin_dir() / binary
    if not (path.is_file() and os.access(path, os.X_OK)):
        what = binary if binary == app else f"{binary} (started for {app} cases)"
        msg = f"{path}: foam-bulk's solver {what} is not built"
        hint = "run 'make solver' (or set FOAM_BULK_BIN to the directory that holds it)"
        raise ToolchainError(f"{msg}\n{hint}")
    return str(path)


def judged_fields(app: str) -> tuple[str, ...]:
    """The residuals a run of solver ``app`` is judged on."""
    if app == TWO_PHASE_SOLVER:
        return TWO_PHASE_JUDGED_FIELDS
    return FILLING_JUDGED_FIELDS if app == FILLING_SOLVER else JUDGED_FIELDS


#: glibc's allocator kept from handing each field temporary back to the kernel: a solver
#: allocates and frees fields of a few hundred kB every operation, above glibc's default
#: mmap threshold, and the page faults took 15 % of a small discharge's CPU time; with
#: these the kernel's share falls to 1 % and the results are the same to every digit
#: (measured, docs/numerics/2026-12-18-hopper-outlet-cells.md). A value set is kept.
MALLOC_ENV: dict[str, str] = {
    "MALLOC_MMAP_THRESHOLD_": str(32 * 2**20),
    "MALLOC_TRIM_THRESHOLD_": str(256 * 2**20),
    "MALLOC_TOP_PAD_": str(64 * 2**20),
}


def run_env(extra_lib_dirs: list[Path] | None = None) -> dict[str, str]:
    """Environment for OpenFOAM binaries: WM_PROJECT_DIR, the plug-in on LD_LIBRARY_PATH and
    MALLOC_ENV where unset."""
    env = dict(os.environ)
    for key, value in MALLOC_ENV.items():
        env.setdefault(key, value)
    env["WM_PROJECT_DIR"] = OPENFOAM_RUN_DIR
    dirs = [str(plugin_library().parent), *(str(d) for d in extra_lib_dirs or [])]
    old = env.get("LD_LIBRARY_PATH")
    env["LD_LIBRARY_PATH"] = os.pathsep.join([*dirs, old] if old else dirs)
    env.setdefault("FOAM_SIGFPE", "true")
    env["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
    env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    return env


def require_binary(name: str) -> str:
    """Full path of an OpenFOAM (or MPI) binary, or foam-bulk's own solver
    (:func:`solver_binary`), or a ToolchainError with the fix."""
    if name in OWN_SOLVERS:
        return solver_binary(name)
    path = shutil.which(name)
    if path is None:
        msg = f"{name}: not found on PATH (OpenFOAM v1912 from Debian's 'openfoam' package)"
        hint = "run 'make setup' to install it"
        raise ToolchainError(f"{msg}\n{hint}")
    return path


def stop_at_write_now(case: Path) -> None:
    """Set the case's controlDict to ``stopAt writeNow``, replacing the file whole: a solver
    that re-reads it at run time (runTimeModifiable) never sees it half written (it stops
    with "problem while reading header for object controlDict", measured)."""
    control = case / "system" / "controlDict"

    def write(staged: str) -> None:
        shutil.copyfile(control, staged)
        with FoamFile(staged) as f:
            f["stopAt"] = "writeNow"

    replace_atomically(control, write)
