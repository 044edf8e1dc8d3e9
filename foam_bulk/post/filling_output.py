"""Write the report of a filling case: ``CASE/report/`` with report.json, the plots and
report.md (as a discharge's, written whole or not at all; no OpenFOAM utility is started).
"""

from __future__ import annotations

from pathlib import Path

from foam_bulk._util import write_text_atomic
from foam_bulk.errors import ReportError
from foam_bulk.post.compare import compare_lines, compare_report
from foam_bulk.post.filling import build_filling_report
from foam_bulk.post.filling_plots import plot_filling
from foam_bulk.post.filling_read import read_filling
from foam_bulk.post.filling_text import definitions, filling_rows, hopper_lines
from foam_bulk.post.markdown import ReportFiles, _en1991_lines
from foam_bulk.post.output import check_directory, staged_directory
from foam_bulk.post.references import Options, check_options
from foam_bulk.post.report import Report, save_json

__all__ = ["filling_markdown", "write_filling_report"]

_CAPTIONS = {
    "wall_stress.png": "Wall normal and shear stress of the silo at rest against height",
    "vertical_stress.png": "Section-mean vertical stress of the silo at rest",
    "residuals.png": "bulkStressFoam's equilibrium and plastic residuals",
    "compare_wall_stress.png": "Filling and discharge: wall stresses",
    "compare_vertical_stress.png": "Filling and discharge: vertical stress",
}


def filling_markdown(rep: Report, images: list[Path]) -> str:
    """report.md of a filling case: the verdict, the numbers, EN 1991-4, the pictures."""
    n = rep.numbers
    lines = [f"# Silo report, filling (at rest): {rep.data.case.name}", ""]
    lines += ["## Verdict", ""] + [f"- {v}" for v in rep.verdict] + [""]
    lines += ["## Numbers", "", "| quantity | value |", "|---|---|"]
    lines += [f"| {a} | {b} |" for a, b in filling_rows(n)] + [""]
    en = [ln.replace("K_m from phi_i, factors", "K_m = 1.1 lambda by Annex C, factors")
          for ln in _en1991_lines(n.en1991) if "hopper loads" not in ln]
    lines += en[:-1] + hopper_lines(n) + [""] if en else []
    lines += compare_lines(n)
    lines += ["## Pictures", ""]
    for img in images:
        lines += [f"![{_CAPTIONS.get(img.name, img.stem)}]({img.name})", ""]
    if rep.notes:
        lines += ["## Notes", ""] + [f"- {note}" for note in rep.notes] + [""]
    lines += ["## Definitions", "", definitions(n), ""]
    return "\n".join(lines)


def write_filling_report(case: Path | str, options: Options | None = None,
                         out_dir: Path | str | None = None, *, time: str | None = None,
                         latest_finite: bool = False, out_option: str = "",
                         compare: Path | str | None = None) -> ReportFiles:
    """Read the filling case ``case`` and write its report into ``out_dir`` (default
    ``CASE/report``); ``compare``: a discharge case of the same silo, drawn beside it."""
    check_options(options or Options())
    if latest_finite:
        msg = ("--latest-finite: a filling case writes its last iteration only when it ends: "
               "expected --time T or the latest write")
        raise ReportError(msg)
    out = Path(out_dir) if out_dir is not None else Path(case).resolve() / "report"
    check_directory(out, out_option)
    data, extra = read_filling(case, time=time)
    rep = build_filling_report(data, extra, options)
    other = None if compare is None else compare_report(rep, Path(compare), options)
    with staged_directory(out, out_option) as tmp:
        images = plot_filling(rep, tmp)
        if other is not None:
            images += other.plot(tmp)
        save_json(rep, tmp / "report.json")
        write_text_atomic(tmp / "report.md", filling_markdown(rep, images))
    return ReportFiles(directory=out, json=out / "report.json", markdown=out / "report.md",
                       images=[out / img.name for img in images], report=rep)
