"""``foam-bulk fit`` on bad data: one clear line (file, line, value, what was expected), exit 2,
no traceback, and nothing written (an existing material.json stays as it was).

One test per kind of bad lab data, each through the real command line.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from foam_bulk.cli import main

# three loci of the example powder (cases/example-powder), in Pa
SHEAR = """\
# a small valid shear test: three yield loci
locus,kind,sigma,tau,rho_b
A,preshear,2000,1648,496.6
A,shear,400,751,
A,shear,800,997,
A,shear,1200,1190,
A,shear,1600,1451,

B,preshear,4000,3091,510.0
B,shear,800,1309,
B,shear,1600,1750,
B,shear,2400,2244,
B,shear,3200,2659,
C,preshear,8000,5871,523.7
C,shear,1600,2401,
C,shear,3200,3335,
C,shear,4800,4180,
C,shear,6400,5124,
"""
LAMBDA = """\
sigma_v,sigma_h,rho_b
2000,977,482.9
3000,1505,490.6
5000,2500,500.7
8000,4035,510.5
12000,5990,518.2
18000,8980,526.7
"""


def _lines(text: str) -> list[str]:
    return text.splitlines()


def _run(tmp_path: Path, capsys: pytest.CaptureFixture[str], shear: str = SHEAR,
         lam: str = LAMBDA, extra: tuple[str, ...] = ()) -> tuple[int, str, str, Path]:
    (tmp_path / "shear.csv").write_text(shear)
    (tmp_path / "lambda.csv").write_text(lam)
    out = tmp_path / "material.json"
    rc = main(["fit", str(tmp_path / "shear.csv"), "--compaction", str(tmp_path / "lambda.csv"),
               "--rho-s", "1400", "-o", str(out), *extra])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err, out


def _fails(tmp_path: Path, capsys: pytest.CaptureFixture[str], *parts: str,
           shear: str = SHEAR, lam: str = LAMBDA, extra: tuple[str, ...] = ()) -> str:
    """Run on bad data: exit 2, one error line containing ``parts``, nothing written."""
    out = tmp_path / "material.json"
    out.write_text('{"previous": true}\n')
    rc, stdout, stderr, _ = _run(tmp_path, capsys, shear, lam, extra)
    assert rc == 2
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    assert lines and lines[0].startswith("foam-bulk fit: error: ")
    assert all(line.startswith("  ") for line in lines[1:])  # at most hint lines
    for part in parts:
        assert part in lines[0], (part, lines[0])
    assert json.loads(out.read_text()) == {"previous": True}  # untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["lambda.csv", "material.json",
                                                          "shear.csv"]  # no temp files left
    assert stdout == ""
    return lines[0]


def test_valid_data_fits(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc, stdout, stderr, out = _run(tmp_path, capsys)
    assert rc == 0, stderr
    mat = json.loads(out.read_text())
    assert mat["schema"] == "foam-bulk/material/1"
    assert len(mat["loci"]) == 3
    assert "tan_phi_beta" in stdout and "wrote" in stdout


def test_kpa_header_means_kpa(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc, _, _, out = _run(tmp_path, capsys)
    assert rc == 0
    pa = json.loads(out.read_text())
    lines = _lines(SHEAR)
    kpa = [lines[0], "locus,kind,sigma_kPa,tau_kPa,rho_b"]
    for line in lines[2:]:
        if not line.strip():
            kpa.append("   ")
            continue
        lo, kind, s, t, rho = line.split(",")
        kpa.append(f"{lo},{kind},{float(s) / 1000},{float(t) / 1000},{rho}")
    lam = ["sigma_v_kPa,sigma_h_kPa,rho_b"] + [
        ",".join([str(float(a) / 1000), str(float(b) / 1000), c])
        for a, b, c in (row.split(",") for row in _lines(LAMBDA)[1:])]
    out.unlink()
    rc, _, _, out = _run(tmp_path, capsys, "\n".join(kpa) + "\n", "\n".join(lam) + "\n")
    assert rc == 0
    k = json.loads(out.read_text())
    for key, value in pa["drucker_prager"].items():
        assert k["drucker_prager"][key] == pytest.approx(value, rel=1e-9)


def test_missing_column(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("locus,kind,sigma,tau,rho_b", "locus,kind,sigma,rho_b")
    _fails(tmp_path, capsys, "shear.csv:2:", "lacks column(s) 'tau'", "expected locus,kind",
           shear=bad)


def test_missing_column_lambda(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = LAMBDA.replace("sigma_v,sigma_h,rho_b", "sigma_v,rho_b")
    _fails(tmp_path, capsys, "lambda.csv:1:", "'sigma_h'", lam=bad)


def test_unknown_column(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("locus,kind,sigma,tau,rho_b", "locus,kind,sigma,tau,rho_b,temperature")
    _fails(tmp_path, capsys, "shear.csv:2:", "unknown column 'temperature'", shear=bad)


def test_non_numeric_value(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("B,shear,1600,1750,", "B,shear,1600,1.75 kPa,")
    _fails(tmp_path, capsys, "shear.csv:11:", "column 'tau'", "'1.75 kPa' is not a number",
           "expected a shear stress in Pa", shear=bad)


def test_non_numeric_value_lambda(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = LAMBDA.replace("5000,2500,500.7", "5000,2500,nan")
    _fails(tmp_path, capsys, "lambda.csv:4:", "column 'rho_b'", "'nan' is not finite", lam=bad)


def test_negative_stress(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("A,shear,400,751,", "A,shear,-400,751,")
    _fails(tmp_path, capsys, "shear.csv:4:", "column 'sigma'", "-400 Pa is not positive",
           shear=bad)


def test_zero_stress_lambda(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = LAMBDA.replace("3000,1505,490.6", "0,1505,490.6")
    _fails(tmp_path, capsys, "lambda.csv:3:", "column 'sigma_v'", "0 Pa is not positive",
           lam=bad)


def test_locus_without_preshear(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("B,preshear,4000,3091,510.0\n", "")
    _fails(tmp_path, capsys, "shear.csv:", "locus 'B'", "has no preshear row", shear=bad)


def test_locus_with_one_shear_point(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("C,shear,3200,3335,\nC,shear,4800,4180,\nC,shear,6400,5124,\n", "")
    _fails(tmp_path, capsys, "shear.csv:14:", "locus 'C' has 1 shear point(s)",
           "expected at least 2", shear=bad)


def test_shear_point_above_preshear_stress(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("A,shear,1600,1451,", "A,shear,2400,1900,")
    _fails(tmp_path, capsys, "shear.csv:7:", "sigma = 2400 Pa >= the pre-shear normal stress "
           "2000 Pa (line 3)", shear=bad)


def test_non_positive_slope(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = (SHEAR.replace("B,shear,800,1309,", "B,shear,800,2659,")
           .replace("B,shear,3200,2659,", "B,shear,3200,1309,"))
    _fails(tmp_path, capsys, "shear.csv:9:", "locus 'B'", "slope tan(phi_i) = -", "<= 0",
           shear=bad)


def test_fewer_than_two_loci(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = "\n".join(line for line in _lines(SHEAR) if not line.startswith(("B", "C"))) + "\n"
    _fails(tmp_path, capsys, "shear.csv:", "1 yield locus ('A')", "expected at least 2",
           shear=bad)


def test_lambda_outside_0_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = "sigma_v,sigma_h,rho_b\n" + "".join(
        f"{sv},{1.1 * sv:.0f},{rho}\n" for sv, rho in ((2000, 483), (5000, 500), (12000, 518)))
    _fails(tmp_path, capsys, "lambda.csv:", "lambda = 1.1", "is outside (0, 1)",
           "sigma_h < sigma_v", lam=bad)


def test_cap_through_no_compaction_point_is_left_undetermined(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The lambda-meter's densities 15 kg/m3 lower: at the loci's densities it needs so much
    more stress than steady-state flow that the compaction points lie above the cone. No cap
    (eq 13) passes through them: the material is written without one, and says why."""
    rows = [r.split(",") for r in _lines(LAMBDA)[1:]]
    bad = "sigma_v,sigma_h,rho_b\n" + "".join(f"{a},{b},{float(c) - 15:.1f}\n" for a, b, c in rows)
    rc, stdout, stderr, out = _run(tmp_path, capsys, lam=bad)
    assert rc == 0, stderr
    mat = json.loads(out.read_text())
    assert mat["drucker_prager"]["R0"] is None and mat["drucker_prager"]["GammaR"] is None
    assert all(lo["R"] is None for lo in mat["loci"])
    why = mat["cap_undetermined"]
    assert why.startswith("no cap (eq 13) passes through the compaction point of loci 'A' "
                          "(q_lambda = ")
    assert "'B'" in why and "'C'" in why and "q_lambda >= d + p_e tan(phi_beta)" in why
    warnings = [line for line in stderr.splitlines() if line.startswith("foam-bulk fit: warning")]
    assert warnings[0].startswith("foam-bulk fit: warning: ")
    assert any("shear.csv:3: locus 'A': the cap cannot pass through the compaction point: "
               "q_lambda = " in w and "p_lambda = " in w for w in warnings)
    assert warnings[-1].endswith(why)
    assert "R (eq 7)        not determined (R0, GammaR null)" in stdout
    # the cone, hardening and densities are fitted as with the matching lambda-meter
    rc, _, _, good = _run(tmp_path, capsys)
    assert rc == 0
    dp_good = json.loads(good.read_text())["drucker_prager"]
    for key in ("tan_phi_beta", "d0", "md", "rho_b0", "Gamma"):
        assert mat["drucker_prager"][key] == pytest.approx(dp_good[key], rel=1e-12), key


def test_too_few_load_steps_after_transient(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    _fails(tmp_path, capsys, "lambda.csv:", "1 load step(s) with sigma_v >= 15000 Pa",
           extra=("--lambda-min-stress", "15000"))


def test_output_is_a_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "shear.csv").write_text(SHEAR)
    (tmp_path / "lambda.csv").write_text(LAMBDA)
    (tmp_path / "out").mkdir()
    rc = main(["fit", str(tmp_path / "shear.csv"), "--compaction", str(tmp_path / "lambda.csv"),
               "--rho-s", "1400", "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and "is an existing directory" in err and len(err.splitlines()) == 1


def test_pre_shear_point_above_the_line_is_a_warning(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("B,preshear,4000,3091,510.0", "B,preshear,4000,3400,510.0")
    rc, _, stderr, out = _run(tmp_path, capsys, bad)
    assert rc == 0
    assert "warning:" in stderr and "locus 'B'" in stderr and "above the yield locus" in stderr
    mat = json.loads(out.read_text())
    assert any("above the yield locus" in w for w in mat["warnings"])


def test_repeated_column(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = SHEAR.replace("locus,kind,sigma,tau,rho_b", "locus,kind,sigma,tau_kPa,rho_b,tau")
    _fails(tmp_path, capsys, "shear.csv:2:", "column 'tau' given twice", shear=bad)


def test_density_falling_with_consolidation(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    bad = (SHEAR.replace("A,preshear,2000,1648,496.6", "A,preshear,2000,1648,530.0")
           .replace("C,preshear,8000,5871,523.7", "C,preshear,8000,5871,490.0"))
    _fails(tmp_path, capsys, "shear.csv:", "bulk density does not rise with consolidation",
           "expected Gamma > 0 (eq 5)", shear=bad)
