"""CSV table writing: ``rotornoise.io.outputs.write_table`` against pandas' ``DataFrame.to_csv`` (the former
writer, the baseline of the same run) on a long-form table of 10^6 cells like ``spectra_narrowband.csv`` (an
observer-name column and four float columns with NaN over ten decades). The bytes are checked equal; best of
``REPEAT`` (not a test).

Run: ``PYTHONPATH=src python benchmarks/bench_tables.py [REPEAT]``. Report the load of the machine (printed).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rotornoise.io.outputs import write_table


def _columns(n_rows: int) -> dict:
    rng = np.random.default_rng(4)
    columns = {"observer": np.repeat(np.array([f"theta={k}deg" for k in range(100)], dtype=object), n_rows // 100)}
    for j in range(4):
        c = rng.normal(size=n_rows) * 10.0 ** rng.integers(-5, 5, size=n_rows)
        c[rng.random(n_rows) < 0.1] = np.nan
        columns[f"spl_{j}_dB"] = c
    return columns


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(repeat: int = 3) -> None:
    print(f"load average at start {' '.join(f'{v:.2f}' for v in os.getloadavg())}, {os.cpu_count()} CPUs")
    columns = _columns(200_000)
    with tempfile.TemporaryDirectory() as tmp:
        ours_path, theirs_path = Path(tmp) / "ours.csv", Path(tmp) / "pandas.csv"
        ours = _best(lambda: write_table(ours_path, columns), repeat)
        theirs = _best(lambda: theirs_path.write_text(pd.DataFrame(columns).to_csv(
            index=False, float_format="%.8g", na_rep="", lineterminator="\n")), repeat)
        same = ours_path.read_bytes() == theirs_path.read_bytes()
    print(f"10^6 cells: write_table {ours:.3f} s, pandas to_csv {theirs:.3f} s: {theirs / ours:.2f}x "
          f"(bytes equal: {same})")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
