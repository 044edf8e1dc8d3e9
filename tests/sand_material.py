"""A cohesionless sand (phi_i 32 deg, d0 = md = 0) fitted by ``foam-bulk fit`` from the
forward model's synthetic lab data, for the tests of powder and air together."""

from __future__ import annotations

from pathlib import Path

import test_fit_free_flowing as free

from foam_bulk.cli import main
from foam_bulk.fitting.lab_data import compaction_csv_text, shear_csv_text
from foam_bulk.model.synthetic import synthesise_lambda_test, synthesise_loci


def fit_sand(d: Path) -> Path:
    """material.json of the sand, fitted into ``d``."""
    loci = synthesise_loci([2000.0, 4000.0, 8000.0, 16000.0], tan_phi_beta=free.TAN_PHI_BETA,
                           d0=0.0, md=0.0, **free.SAND)
    steps = synthesise_lambda_test([3000.0, 6000.0, 12000.0, 24000.0, 48000.0],
                                   lambda_=free.LAMBDA, rho_b_lambda=free.RHO_B_LAMBDA,
                                   rho_s=free.SAND["rho_s"], Gamma=free.SAND["Gamma"],
                                   p0=free.SAND["p0"])
    (d / "shear.csv").write_text(shear_csv_text(loci))
    (d / "lambda.csv").write_text(compaction_csv_text(steps))
    rc = main(["fit", str(d / "shear.csv"), "--compaction", str(d / "lambda.csv"),
               "--rho-s", "2650", "-o", str(d / "material.json"), "-q"])
    assert rc == 0
    return d / "material.json"
