"""Convert Alfano's (2009) test-case spreadsheets to ``tests/data/pc/alfano2009_epoch_tca.json``.

Source: nasa/CARA_Analysis_Tools, ``DataFiles/AlfanoInputData/Alfano_2009_Test_Cases/``
("Case<k> data at Epoch Time.xls" and "Case<k> data at TCA.xls", k = 1..12; S. Alfano,
"Satellite Conjunction Monte Carlo Analysis", AAS 09-233, 2009). Each sheet holds both objects'
ECI positions (m), velocities (m/s) and 6x6 covariances (m, s); the TCA sheet's title gives the
TCA in seconds after the epoch. The hard-body radii are those of CARA's unit tests
(``Pc3D_Hall_UnitTest.m``, ``AlfanoHBR``).

Run once, by hand (it needs ``xlrd``, not a SpaceNav dependency), on a checkout of that repository::

    python tools/convert_alfano_2009.py PATH/TO/Alfano_2009_Test_Cases tests/data/pc/alfano2009_epoch_tca.json
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

#: combined hard-body radii (m) of cases 1..12: CARA's Pc3D_Hall_UnitTest.m, AlfanoHBR
HARD_BODY_RADII_M = (15, 4, 15, 15, 10, 10, 10, 4, 6, 6, 4, 4)


def read_sheet(path: Path) -> dict:
    """Title, and both objects' state (6,) and covariance (6, 6) of one spreadsheet."""
    import xlrd

    sheet = xlrd.open_workbook(str(path)).sheet_by_index(0)
    rows = [sheet.row_values(r) for r in range(sheet.nrows)]
    numbers = [row for row in rows if isinstance(row[0], float)]  # the 16 numeric rows, labels skipped
    if len(numbers) != 16:
        raise SystemExit(f"{path}: expected 16 numeric rows, found {len(numbers)}")

    def block(first: int) -> dict:
        return {"r_m": numbers[first][:3], "v_mps": numbers[first + 1][:3],
                "covariance": [row[:6] for row in numbers[first + 2:first + 8]]}

    return {"title": rows[0][0], "primary": block(0), "secondary": block(8)}


def main(folder: str, out: str) -> None:
    cases = []
    for k in range(1, 13):
        epoch = read_sheet(Path(folder) / f"Case{k} data at Epoch Time.xls")
        tca = read_sheet(Path(folder) / f"Case{k} data at TCA.xls")
        seconds = float(re.search(r"(\d+) seconds after epoch", tca["title"]).group(1))
        cases.append({"case": k, "tca_after_epoch_s": seconds, "hard_body_radius_m": HARD_BODY_RADII_M[k - 1],
                      "epoch": {"primary": epoch["primary"], "secondary": epoch["secondary"]},
                      "tca": {"primary": tca["primary"], "secondary": tca["secondary"]},
                      "titles": [epoch["title"], tca["title"]]})
    text = json.dumps({"source_repo": "nasa/CARA_Analysis_Tools",
                       "source_commit": "a80d01639ad80b55ae4dddd9429fcc0d471e1c26",
                       "source_path": "DataFiles/AlfanoInputData/Alfano_2009_Test_Cases/",
                       "reference": "S. Alfano, Satellite Conjunction Monte Carlo Analysis, AAS 09-233 (2009)",
                       "units": "m, m/s, s; ECI; covariances 6x6 [r v]", "cases": cases}, indent=1)
    Path(out).write_text(text + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:3])
