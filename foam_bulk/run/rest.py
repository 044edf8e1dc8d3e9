"""When a column collapse has come to rest: the powder's kinetic energy, the integral of
alpha |U|^2 over the cells that controlDict's ``powderKE`` function object writes every
step (postProcessing/powderKE/<start>/volFieldValue.dat), below :data:`REST_RATIO` of its
peak after the peak. A case without that function object has no rest watch."""

from __future__ import annotations

from pathlib import Path

from foam_bulk.openfoam import function_object_rows

__all__ = ["KE_OBJECT", "MIN_ROWS", "REST_RATIO", "RestWatch", "Tail"]

#: the function object of the powder's kinetic energy (make-case's column case)
KE_OBJECT = "powderKE"
#: at rest below this share of the peak kinetic energy
REST_RATIO = 1e-3
#: the fewest steps before the rest is judged (the start, when it is at rest already)
MIN_ROWS = 10


class Tail:
    """The rows a function object's newest .dat file (under ``directory``) gained since the
    last call: complete lines only."""

    def __init__(self, directory: Path) -> None:
        self.dir = directory
        self._file: Path | None = None
        self._offset = 0

    def rows(self) -> list[tuple[float, float]]:
        files = sorted(self.dir.glob("*/*.dat"), key=lambda p: p.stat().st_mtime)
        if not files:
            return []
        if files[-1] != self._file:  # a restart's new time directory: read it from the top
            self._file, self._offset = files[-1], 0
        with files[-1].open(encoding="utf-8") as f:
            f.seek(self._offset)
            text = f.read()
        complete = text[: text.rfind("\n") + 1]
        self._offset += len(complete.encode("utf-8"))
        return function_object_rows(complete)


class RestWatch:
    """Reads the kinetic energy file as it grows; :meth:`at_rest` says whether it is low."""

    #: what a run stopped by this watch ends as
    status = "converged"

    def __init__(self, case: Path) -> None:
        self.tail = Tail(case / "postProcessing" / KE_OBJECT)
        self.peak = 0.0
        self.peak_time = 0.0
        self.last = (0.0, 0.0)
        self.rows = 0

    @classmethod
    def of(cls, case: Path) -> RestWatch | None:
        """A watch if the case's controlDict has the function object, else None."""
        control = case / "system" / "controlDict"
        if not control.is_file() or KE_OBJECT not in control.read_text(encoding="utf-8"):
            return None
        return cls(case)

    def _read(self) -> None:
        for t, ke in self.tail.rows():
            self.rows += 1
            self.last = (t, ke)
            if ke > self.peak:
                self.peak, self.peak_time = ke, t

    def at_rest(self) -> bool:
        """The kinetic energy fell below REST_RATIO of its peak (after MIN_ROWS steps)."""
        self._read()
        t, ke = self.last
        return self.rows >= MIN_ROWS and t > self.peak_time and ke < REST_RATIO * self.peak

    def at_end(self, end_time: float) -> tuple[str, str] | None:
        """A collapse that reaches its end time is judged as any run (None)."""
        return None

    def reason(self) -> str:
        t, ke = self.last
        return (f"at rest at t = {t:g} s: the powder's kinetic energy {ke:.3g} is below "
                f"{REST_RATIO:g} of its peak {self.peak:.3g} (t = {self.peak_time:g} s)")
