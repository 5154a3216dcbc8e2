"""rotornoise.outputs.forked: a writer run in a forked child returns its value to the parent, raises its error
there, can be cancelled, and runs in-process with ROTORNOISE_SERIAL_WRITERS=1; a child forked in advance
(standing_by) prepares its module and takes the first call of it."""

import os
import sys

import pytest

from rotornoise.errors import InputError
from rotornoise.outputs import forked
from rotornoise.outputs.forked import standing_by, start


def _pid_and_double(x):
    return os.getpid(), 2 * x


def _fail():
    raise InputError("bad value", source="[output] plots")


def test_value_comes_back_from_another_process():
    pid, value = start(_pid_and_double, 21).result()
    assert value == 42 and pid != os.getpid()


def test_error_is_raised_in_the_parent():
    with pytest.raises(InputError, match=r"\[output\] plots: bad value"):
        start(_fail).result()


def test_cancel_reaps_the_child():
    job = start(_pid_and_double, 1)
    pid = job._pid
    job.cancel()
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)


def test_serial_fallback(monkeypatch):
    monkeypatch.setenv("ROTORNOISE_SERIAL_WRITERS", "1")
    pid, value = start(_pid_and_double, 2).result()
    assert value == 4 and pid == os.getpid()


PREPARED = []  # set by prepare() in the process that prepared this module


def prepare():
    PREPARED.append(os.getpid())


def _prepared_pid():
    return os.getpid(), list(PREPARED)


def _prepare_fails():
    raise InputError("no matplotlib", source="[output] plots")


def test_a_standby_child_prepares_the_module_and_takes_its_first_call():
    """Within standing_by, the first start() of a function of the module runs in the child forked at the block's
    start, after that child ran the module's prepare(); the next one forks afresh; this process never prepares."""
    with standing_by(__name__):
        pid, prepared = start(_prepared_pid).result()
        assert pid != os.getpid() and prepared == [pid]
        pid2, prepared2 = start(_prepared_pid).result()
        assert pid2 not in (os.getpid(), pid) and prepared2 == []
    assert PREPARED == []


def test_an_unused_standby_child_is_stopped_and_reaped():
    with standing_by(__name__):
        pid = forked._STANDING[__name__].pid
    assert __name__ not in forked._STANDING
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)


def test_a_failed_prepare_is_raised_at_the_result(monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "prepare", _prepare_fails)
    with standing_by(__name__):
        job = start(_prepared_pid)
        with pytest.raises(InputError, match="no matplotlib"):
            job.result()


def test_standing_by_does_nothing_when_writers_are_serial(monkeypatch):
    monkeypatch.setenv("ROTORNOISE_SERIAL_WRITERS", "1")
    with standing_by(__name__):
        assert __name__ not in forked._STANDING
        pid, prepared = start(_prepared_pid).result()
    assert pid == os.getpid() and prepared == []


def test_rotornoise_run_draws_its_figures_in_the_standby_child(small_steady_case, tmp_path):
    """``rotornoise run`` of a steady case forks the figures' process before the run: the PNGs are written, and
    the command's own process never imports matplotlib (the standby child took the figures)."""
    import subprocess

    case = small_steady_case
    out = tmp_path / "out"
    code = ("import sys\nfrom rotornoise.cli.main import main\n"
            f"code = main(['--quiet', 'run', {str(case)!r}, '--out', {str(out)!r}])\n"
            "print(code, 'matplotlib' in sys.modules)")
    env = {k: v for k, v in os.environ.items() if k != "ROTORNOISE_SERIAL_WRITERS"}
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert run.stdout.strip().splitlines()[-1] == "0 False", run.stderr
    assert len(list((out / "plots").glob("*.png"))) == 6


def test_the_figures_process_imports_no_physics():
    """What the figures' process imports (run_plots.prepare, the atomic writers) pulls in neither scipy nor numba:
    their imports would cost it a second before its first figure."""
    import subprocess

    code = ("import sys\nimport rotornoise.outputs.run_plots as rp\nrp.prepare()\n"
            "from rotornoise.io.outputs import atomic_path\n"
            "print(sorted(m for m in ('scipy', 'numba', 'pandas', 'xarray') if m in sys.modules))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "MPLBACKEND": "Agg"})
    assert run.stdout.strip() == "[]", run.stderr
