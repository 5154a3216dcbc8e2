"""``io.outputs.write_table`` formats CSV tables itself, without pandas (issue 14). The reference is pandas'
``DataFrame.to_csv`` with the options the writer used before (``index=False, float_format="%.8g", na_rep=""``,
``lineterminator="\\n"``, boolean columns as true/false): the bytes must be equal for floats (NaN, signed zeros,
tiny and huge magnitudes), None, integers, booleans and strings with commas, quotes and line breaks."""

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rotornoise.io.outputs import write_table


def _pandas_csv(columns) -> bytes:
    """The former writer: pandas' C writer with booleans replaced by true/false."""
    frame = pd.DataFrame(dict(columns))
    for name in frame.columns:
        if frame[name].dtype == bool:
            frame[name] = np.where(frame[name], "true", "false")
    return frame.to_csv(index=False, float_format="%.8g", na_rep="", lineterminator="\n").encode()


_FLOATS = st.floats(allow_infinity=False, allow_nan=True, width=64)
_TEXT = st.text(alphabet=st.sampled_from(list('ab ,"\n\r;é=-.0')), max_size=6)
_NAMES = st.text(alphabet=st.sampled_from(list('xy_ ,"\n')), min_size=0, max_size=4)


@st.composite
def _tables(draw):
    n = draw(st.integers(0, 6))
    kinds = draw(st.lists(st.sampled_from(["float", "float_list", "int", "bool", "str", "str_none", "float32"]),
                          min_size=1, max_size=5))
    names = draw(st.lists(_NAMES, min_size=len(kinds), max_size=len(kinds), unique=True))
    columns = {}
    for name, kind in zip(names, kinds):
        if kind == "float":
            columns[name] = np.array(draw(st.lists(_FLOATS, min_size=n, max_size=n)), dtype=float)
        elif kind == "float_list":  # None is "no value", as NaN
            columns[name] = draw(st.lists(st.one_of(st.none(), st.floats(allow_nan=False, allow_infinity=False)),
                                          min_size=n, max_size=n))
        elif kind == "float32":
            columns[name] = np.array(draw(st.lists(st.floats(width=32, allow_infinity=False), min_size=n,
                                                   max_size=n)), dtype=np.float32)
        elif kind == "int":
            columns[name] = np.array(draw(st.lists(st.integers(-2**62, 2**62), min_size=n, max_size=n)),
                                     dtype=np.int64)
        elif kind == "bool":
            columns[name] = np.array(draw(st.lists(st.booleans(), min_size=n, max_size=n)), dtype=bool)
        elif kind == "str":
            columns[name] = draw(st.lists(_TEXT, min_size=n, max_size=n))
        else:
            columns[name] = np.array(draw(st.lists(st.one_of(st.none(), _TEXT), min_size=n, max_size=n)),
                                     dtype=object)
    return columns


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(columns=_tables())
def test_bytes_equal_pandas_to_csv(columns, tmp_path):
    path = write_table(tmp_path / "t.csv", columns)
    assert path.read_bytes() == _pandas_csv(columns)


def test_a_dataframe_is_read_by_its_columns(tmp_path):
    """A DataFrame (duck-typed: ``.columns`` and ``[name]``) writes as the mapping of its columns."""
    columns = {"observer": ["a", 'b "c"', "d,e"], "x_m": [1.0, np.nan, -0.0], "n": [1, 2, 3],
               "ok": [True, False, True]}
    write_table(tmp_path / "frame.csv", pd.DataFrame(columns))
    assert (tmp_path / "frame.csv").read_bytes() == _pandas_csv(columns)
    assert (tmp_path / "frame.csv").read_text().splitlines() == [
        "observer,x_m,n,ok", "a,1,1,true", '"b ""c""",,2,false', '"d,e",-0,3,true']


@pytest.mark.parametrize("bad", [np.array([1.0, np.inf]), [1.0, -math.inf], np.array([None, -np.inf], dtype=object)])
def test_infinities_are_refused(bad, tmp_path):
    with pytest.raises(ValueError, match="refusing to write a non-finite number"):
        write_table(tmp_path / "inf.csv", {"a": [1, 2], "b": bad})
    assert not (tmp_path / "inf.csv").exists()


def test_unequal_columns_are_refused(tmp_path):
    with pytest.raises(ValueError, match="'b' has 1 rows, the first column has 2"):
        write_table(tmp_path / "bad.csv", {"a": [1.0, 2.0], "b": [1.0]})


def test_a_long_table_equals_pandas(tmp_path):
    """A long-form table of 10^5 cells (an observer-name column and four float columns with NaN over ten decades,
    as spectra_narrowband.csv) is written byte for byte as pandas writes it (its speed:
    benchmarks/bench_tables.py)."""
    rng = np.random.default_rng(4)
    n = 20_000
    columns = {"observer": np.repeat(np.array([f"theta={k}deg" for k in range(100)], dtype=object), n // 100)}
    for j in range(4):
        c = rng.normal(size=n) * 10.0 ** rng.integers(-5, 5, size=n)
        c[rng.random(n) < 0.1] = np.nan
        columns[f"spl_{j}_dB"] = c
    write_table(tmp_path / "ours.csv", columns)
    assert (tmp_path / "ours.csv").read_bytes() == _pandas_csv(columns)


def test_mixed_object_columns_write_numbers_as_numeric_columns(tmp_path):
    """In a column of mixed Python objects, None and NaN are empty and numbers and booleans are written as in numeric
    columns (8 significant digits, true/false), strings quoted as needed."""
    column = np.array(["a,b", None, 1 / 3, np.nan, True, 7, ""], dtype=object)
    write_table(tmp_path / "mixed.csv", {"v": column, "k": np.arange(7)})
    assert (tmp_path / "mixed.csv").read_text() == 'v,k\n"a,b",0\n,1\n0.33333333,2\n,3\ntrue,4\n7,5\n,6\n'
