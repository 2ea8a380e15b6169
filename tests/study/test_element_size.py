"""The paper's element-size study (Fig. 5) from the CLI."""

from pathlib import Path

import pandas as pd

from bridgecheck.cli.app import main

ROOT = Path(__file__).resolve().parents[2]


def test_element_study_cli(tmp_path):
    out = tmp_path / "es.csv"
    rc = main(
        [
            "sweep",
            str(ROOT / "examples" / "crh3_32m.toml"),
            "--speeds",
            "200:300:100",
            "--element-sizes",
            "1,8",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert rc == 0
    df = pd.read_csv(out)
    assert set(df.element_size_m) == {1.0, 8.0} and len(df) == 4
    # 1 m elements reproduce the exact modal solution to 1e-4 % (Hermite load vectors are exact
    # for point loads; what is left is modal truncation of the FE model, < 1e-5)
    assert df[df.element_size_m == 1.0].error_pct.abs().max() < 1e-4
    # 4 elements: still < 0.5 % (measured 0.07 %), but clearly larger than at 1 m
    e8 = df[df.element_size_m == 8.0].error_pct.abs().max()
    assert 1e-3 < e8 < 0.5


def test_element_study_bad_size(tmp_path, capsys):
    out = tmp_path / "es.csv"
    rc = main(
        [
            "sweep",
            str(ROOT / "examples" / "crh3_32m.toml"),
            "--speeds",
            "200:300:100",
            "--element-sizes",
            "1,-2",
            "--out",
            str(out),
        ]
    )
    assert rc == 2 and not out.exists()
    assert "--element-sizes" in capsys.readouterr().err
