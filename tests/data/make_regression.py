"""Regenerate tests/data/regression_tiny.h5 (run deliberately, after a reviewed change)."""

from pathlib import Path
import tempfile

import h5py

import sys
sys.path.insert(0, str(Path(__file__).parent.parent))
from tinycase import tiny  # noqa: E402
from valvedep.cases.runner import run_case  # noqa: E402

with tempfile.TemporaryDirectory() as d:
    s = run_case(tiny(), out_dir=Path(d) / "run")
    with h5py.File(Path(d) / "run" / "results.h5") as g:
        vol = g["deposition/volume"][:].sum(axis=(1, 2))
with h5py.File(Path(__file__).parent / "regression_tiny.h5", "w") as f:
    for key in ("deposited", "escaped", "blocked", "injected", "deposited_mass_kg",
                "leakage_m3_per_s", "deposition_rate_kg_per_h"):
        f.attrs[key] = s[key]
    f.create_dataset("volume_per_bin", data=vol)
    f.attrs["how"] = "python tests/data/make_regression.py"
print("wrote regression_tiny.h5", {k: s[k] for k in ("deposited", "escaped", "blocked")})
