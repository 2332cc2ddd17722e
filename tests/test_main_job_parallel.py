"""The main job's faster paths give the same numbers and the same files.

- the energy curves' shared evaluation (closed_form.evaluate.net_energies) equals
  evaluate(...).totals["energy_J"] bit for bit, for every design, step convention and drive;
- the reading map's rows and the baseline figures' bytes do not depend on the number of
  processes (vsaopt.core.parallel), nor on whether the figures were rendered ahead on a
  forked helper process (vsaopt.core.parallel.SharedMap);
- the throw's sampler gives the same bits whether its pieces are selected by slices (a
  sorted time grid) or masks (any other);
- the PDFs' fonts lose only their layout tables (reports.common.LAYOUT_TABLES): TrueType
  outlines for every glyph drawn.
"""

from __future__ import annotations

import dataclasses
import io
import math
import re
import zlib

import numpy as np
import pytest

from vsaopt.closed_form.evaluate import evaluate, net_energies
from vsaopt.core.energy import STEP_CONVENTIONS
from vsaopt.core.errors import InputError
from vsaopt.core.parallel import SharedMap, can_fork, ordered_map
from vsaopt.physics.model import SERIAL_DRIVES, Model
from vsaopt.physics.stiffness import identify_stiffness
from vsaopt.specs.baseline import identification_body
from vsaopt.tasks.throw import ThrowParams, reconstruct_throw

N = 801  # a coarse grid: equality of two computations holds on any grid

needs_fork = pytest.mark.skipif(not can_fork(), reason="no fork here: the jobs run in-process")


@pytest.mark.parametrize("window", ["rest", "stop"])
def test_net_energies_equal_evaluate_bit_for_bit(window):
    thr = ThrowParams(release_speed=22.3, window_end=window)
    model = Model()
    traj = reconstruct_throw(thr, model.body)
    prof = identify_stiffness(traj, identification_body(thr, model)).profile(
        traj.t_start, traj.t_end
    )
    cases = [("rigid", model), ("sea", model)]
    cases += [
        ("antagonistic", dataclasses.replace(model, tuning_work_convention=c))
        for c in STEP_CONVENTIONS
    ]
    cases += [
        ("serial", dataclasses.replace(model, tuning_work_convention=c, serial_drive=d))
        for c in STEP_CONVENTIONS
        for d in SERIAL_DRIVES
    ]
    shared = net_energies(traj, prof, cases, n=N)
    alone = [evaluate(d, traj, prof, m, n=N).totals["energy_J"] for d, m in cases]
    assert shared == alone  # exact: the same operations on the same numbers
    # and the conventions really differ (the test would not notice a convention ignored)
    assert len({round(e, 9) for e in shared[2:7]}) > 1


def test_net_energies_refuse_models_of_two_bodies():
    m = Model()
    other = dataclasses.replace(m, body=dataclasses.replace(m.body, m_ball=0.3))
    traj = reconstruct_throw(ThrowParams(release_speed=22.3), m.body)
    prof = identify_stiffness(traj, identification_body(ThrowParams(), m)).profile(
        traj.t_start, traj.t_end
    )
    with pytest.raises(ValueError, match="one body"):
        net_energies(traj, prof, [("serial", m), ("serial", other)], n=N)


def _square(i: int) -> int:
    return i * i


def _fails(i: int) -> int:
    if i == 2:
        raise InputError("job 2: refused")
    return i


@pytest.mark.parametrize("workers", [1, 2, 5])
def test_ordered_map_keeps_the_order(workers):
    assert ordered_map(_square, 7, workers) == [i * i for i in range(7)]
    assert ordered_map(_square, 0, workers) == []


def _pid(i: int) -> int:
    import os
    import time

    time.sleep(0.05)  # long enough that both processes take jobs
    return os.getpid()


def test_ordered_map_forks_where_it_can():
    import os

    if not can_fork():
        pytest.skip("fork not available here: ordered_map runs the jobs in this process")
    pids = ordered_map(_pid, 8, 2)
    assert os.getpid() not in pids
    assert len(set(pids)) == 2
    assert ordered_map(_pid, 3, 1) == [os.getpid()] * 3


@pytest.mark.parametrize("workers", [1, 2])
def test_ordered_map_raises_the_jobs_error(workers):
    with pytest.raises(InputError, match="job 2: refused"):
        ordered_map(_fails, 4, workers)


def _getpid_and(x: int):
    import os

    return os.getpid(), x


def _slow_pid(i: int):
    import os
    import time

    time.sleep(0.05)
    return os.getpid(), i


def test_shared_map_runs_every_job_once_in_order():
    import os

    m = SharedMap(_slow_pid, 8)
    out = m.results()
    assert [i for _pid, i in out] == list(range(8))
    pids = {pid for pid, _i in out}
    assert m.started is False  # closed after its results
    if not can_fork():
        assert pids == {os.getpid()}
    off = SharedMap(_slow_pid, 3, enabled=False)
    assert not off.started
    assert off.results() == [(os.getpid(), i) for i in range(3)]
    assert SharedMap(_slow_pid, 0).results() == []


@needs_fork
def test_shared_map_shares_the_jobs_when_this_process_joins_in():
    """Both processes take jobs: the helper from the front, this one from the back, each
    job once (the results in order, whoever ran them)."""
    import os
    import time

    m = SharedMap(_slow_pid, 40)
    time.sleep(0.3)  # the helper has begun
    out = m.results()
    assert [i for _pid, i in out] == list(range(40))
    pids = [pid for pid, _i in out]
    assert pids[0] != os.getpid()  # the first by the helper
    assert pids[-1] == os.getpid()  # the last by this process
    # one run of each: a contiguous block of the helper's, then this process's
    switches = sum(a != b for a, b in zip(pids, pids[1:], strict=False))
    assert switches == 1


def test_queue_takes_from_both_ends_and_leaves_what_it_is_told():
    import multiprocessing as mp

    from vsaopt.core.parallel import _Queue

    q = _Queue(5, mp.get_context())
    assert [q.take(), q.take(back=True)] == [0, 4]
    assert q.take(back=True, leave=2) == 3  # 1, 2, 3 queued: more than 2
    assert q.take(back=True, leave=2) is None  # 1, 2: left
    assert [q.take(), q.take(), q.take()] == [1, 2, None]


@needs_fork
def test_shared_map_leaves_the_last_jobs_to_the_helper_and_prepares_only_to_join_in():
    """With ``leave``, this process takes no job while no more than that many are queued,
    and makes ``prepare`` only before a job of its own."""
    import os
    import time

    prepared = []
    m = SharedMap(_slow_pid, 3)
    time.sleep(0.3)  # the helper has begun: no more than 2 are queued
    out = m.results(lambda: prepared.append(1), leave=2)
    assert [i for _pid, i in out] == [0, 1, 2]
    assert os.getpid() not in {pid for pid, _i in out}
    assert prepared == []
    m = SharedMap(_slow_pid, 40)
    time.sleep(0.3)
    out = m.results(lambda: prepared.append(1), leave=2)
    pids = [pid for pid, _i in out]
    assert pids[-1] == os.getpid()
    assert prepared == [1]
    off = SharedMap(_slow_pid, 2, enabled=False)  # no helper: every job here, prepared once
    assert [i for _pid, i in off.results(lambda: prepared.append(2), leave=2)] == [0, 1]
    assert prepared == [1, 2]


_PREPARED: int | None = None


def _prepare_here() -> None:
    global _PREPARED
    _PREPARED = __import__("os").getpid()


def _slow_pid_prepared(i: int):
    import os
    import time

    time.sleep(0.05)
    return os.getpid(), _PREPARED, i


@needs_fork
def test_shared_map_twins_share_the_jobs_and_what_the_helper_prepared():
    """With twins, the helper prepares once and forks a twin: two processes other than
    this one run the jobs, both with the helper's preparation; each job once, in order."""
    import os

    m = SharedMap(_slow_pid_prepared, 24, prepare=_prepare_here, twins=True)
    out = m.results(leave=24)  # this process joins in only with more than 24 queued
    assert [i for *_, i in out] == list(range(24))
    pids = {pid for pid, _p, _i in out}
    assert len(pids) == 2
    assert os.getpid() not in pids
    assert len({prepared for _pid, prepared, _i in out}) == 1  # prepared once, inherited
    assert _PREPARED is None  # not here


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _pid_to_file(i: int):
    import os
    import time

    with open(os.environ["VSAOPT_TEST_PIDS"], "a") as f:
        f.write(f"{os.getpid()}\n")
    time.sleep(0.5)
    return i


@needs_fork
def test_shared_map_cancel_stops_the_helper_and_its_twin(tmp_path, monkeypatch):
    import time

    monkeypatch.setenv("VSAOPT_TEST_PIDS", str(tmp_path / "pids"))
    m = SharedMap(_pid_to_file, 40, twins=True)
    time.sleep(0.3)  # both have begun a job
    m.cancel()
    time.sleep(1.0)  # the twin's current job ends, or it ends with the helper
    pids = {int(x) for x in (tmp_path / "pids").read_text().split()}
    assert len(pids) == 2
    assert not any(_alive(pid) for pid in pids)


def _big(i: int):
    import os

    return os.getpid(), b"x" * 500_000  # larger than a pipe's buffer


@needs_fork
def test_shared_map_helper_does_not_wait_on_the_pipe():
    """Results larger than a pipe's buffer: the helper keeps taking jobs while this process
    is busy (it sends its results once, at the end), so it does all of them here."""
    import os
    import time

    m = SharedMap(_big, 8)
    time.sleep(2.0)  # busy elsewhere; the jobs take microseconds
    pids = [pid for pid, _data in m.results()]
    assert os.getpid() not in pids


def _fails_on_three(i: int) -> int:
    if i == 3:
        raise InputError("job 3: refused")
    return i


@needs_fork
def test_shared_map_raises_a_jobs_error_here_and_survives_a_dead_helper():
    with pytest.raises(InputError, match="job 3: refused"):
        SharedMap(_fails_on_three, 6).results()  # the helper's failure is redone here
    dead = SharedMap(_slow_pid, 20)
    dead.cancel()  # the helper stopped before it could finish: the rest is done here
    assert [i for _pid, i in dead.results()] == list(range(20))


@pytest.mark.parametrize("window", ["rest", "stop", "cut"])
@pytest.mark.parametrize("side", ["left", "right"])
def test_sampler_slices_and_masks_give_the_same_bits(window, side):
    kw = {"t_window_end": 0.23} if window == "cut" else {}
    traj = reconstruct_throw(ThrowParams(release_speed=22.3, window_end=window, **kw))
    rng = np.random.default_rng(3)
    t = np.sort(np.concatenate([traj.grid(1001), rng.uniform(traj.t_start, traj.t_end, 500)]))
    t = np.insert(t, np.searchsorted(t, traj.release_time), [traj.release_time] * 2)
    shuffled = rng.permutation(t.size)
    # sorted: slices; shuffled (not sorted): masks. The same samples, bit for bit
    a = traj.sample(t, side)
    b = traj.sample(t[shuffled], side)
    for x, y in zip(a, b, strict=True):
        assert x[shuffled].tobytes() == y.tobytes()


@pytest.mark.parametrize("window", ["rest", "stop", "cut"])
def test_throw_samples_are_the_same_bits_whether_their_shape_was_kept_or_not(window):
    """The shape arrays kept from other amplitudes (vsaopt.tasks.throw_shape) give the same
    samples as computed afresh, and the amplitude scales them (theta - theta at the push
    start is linear in the release speed, to rounding)."""
    from vsaopt.tasks import throw_shape

    kw = {"t_window_end": 0.23} if window == "cut" else {}
    trajs = [
        reconstruct_throw(ThrowParams(release_speed=w, window_end=window, **kw))
        for w in (10.0, 22.3, 50.0)
    ]
    t = trajs[0].grid(1001)
    for side in ("left", "right"):
        throw_shape._SHAPES.clear()
        cold = [tuple(a.tobytes() for a in tr.sample(t, side)) for tr in trajs]
        warm = [tuple(a.tobytes() for a in tr.sample(t, side)) for tr in reversed(trajs)]
        assert cold == warm[::-1]
        assert len(throw_shape._SHAPES) == 1  # one shape, three amplitudes
    lo, hi = (tr.sample(t)[1] for tr in (trajs[0], trajs[2]))
    assert np.allclose(hi, 5.0 * lo, rtol=1e-12, atol=1e-12 * np.abs(hi).max())


def _same_rows(a: list[dict], b: list[dict]) -> bool:
    def same(x, y) -> bool:
        if isinstance(x, float) and isinstance(y, float) and math.isnan(x):
            return math.isnan(y)
        return x == y

    return len(a) == len(b) and all(
        r.keys() == s.keys() and all(same(r[k], s[k]) for k in r) for r, s in zip(a, b, strict=True)
    )


@needs_fork
def test_reading_map_rows_do_not_depend_on_workers():
    from vsaopt.studies.reading_map import reading_map

    one = reading_map(ThrowParams(), Model(), n=N, workers=1)
    two = reading_map(ThrowParams(), Model(), n=N, workers=2)
    assert any(r["window_end"] == "cut" for r in one)  # the parallel part is exercised
    assert _same_rows(one, two)


@pytest.fixture(scope="module")
def baseline():
    from vsaopt.studies.baseline import BaselineSpec, run_baseline

    thr = ThrowParams(release_speed=22.3)
    return run_baseline(BaselineSpec(throw=thr, calibrate=None, grid_points=N))


@needs_fork
def test_baseline_figures_same_bytes_on_one_and_two_workers(baseline, tmp_path):
    from vsaopt.reports.figures import write_baseline_figures

    a, b = tmp_path / "one", tmp_path / "two"
    a.mkdir()
    b.mkdir()
    names = write_baseline_figures(baseline, a, workers=1)
    assert write_baseline_figures(baseline, b, workers=2) == names
    assert len(names) == 12
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


@needs_fork
def test_main_job_writes_the_same_files_with_figures_rendered_ahead(tmp_path, monkeypatch):
    """vsaopt solve with figures: rendered ahead on a forked process (2 workers) or
    in turn (1 worker), the same files, byte for byte."""
    from vsaopt.config.problem import load_problem
    from vsaopt.core import parallel, progress
    from vsaopt.run.runner import solve_problem

    taken = []
    results = parallel.SharedMap.results
    monkeypatch.setattr(
        parallel.SharedMap,
        "results",
        lambda self, *a, **kw: (
            taken.append((self.started, results(self, *a, **kw))) or taken[-1][1]
        ),
    )
    prob = load_problem("paper-baseline", {"evaluation": {"grid_points": N}})
    for workers in (1, 2):
        token = progress.WORKERS.set(workers)
        try:
            solve_problem(prob, tmp_path / str(workers))
        finally:
            progress.WORKERS.reset(token)
    one = sorted(p.name for p in (tmp_path / "1").iterdir())
    assert one == sorted(p.name for p in (tmp_path / "2").iterdir())
    assert sum(n.endswith(".pdf") for n in one) == 6
    # 1 worker: nothing ahead (drawn in turn); 2 workers: a helper rendered them
    assert len(taken) == 1
    assert taken[0][0] is True
    assert len(taken[0][1]) == 6
    for name in one:
        assert (tmp_path / "1" / name).read_bytes() == (tmp_path / "2" / name).read_bytes(), name


def _font_streams(pdf: bytes) -> list[bytes]:
    """The embedded TrueType programs (FontFile2 streams, Flate-decoded) of a PDF."""
    out = []
    for ref in re.findall(rb"/FontFile2 (\d+) 0 R", pdf):
        obj = re.search(rb"\n" + ref + rb" 0 obj\n(.*?)stream\n", pdf, re.S)
        assert obj is not None
        head = obj.group(1)
        length = int(re.search(rb"/Length (\d+)", head).group(1))
        start = obj.end()
        data = pdf[start : start + length]
        out.append(zlib.decompress(data) if b"FlateDecode" in head else data)
    return out


def test_pdf_fonts_keep_outlines_and_lose_only_layout_tables(baseline, tmp_path):
    from fontTools.ttLib import TTFont

    from vsaopt.reports.common import LAYOUT_TABLES, save_figure
    from vsaopt.reports.figures import design_plot

    fig = design_plot(baseline, "power", "input power [W]", "Input power")
    save_figure(fig, tmp_path, "power")
    streams = _font_streams((tmp_path / "power.pdf").read_bytes())
    assert streams
    for data in streams:
        font = TTFont(io.BytesIO(data))
        tables = set(font.keys())
        assert {"glyf", "loca", "hmtx", "head", "maxp"} <= tables
        assert not tables & set(LAYOUT_TABLES)
        glyf = font["glyf"]
        blank = (".notdef", ".null", "space", "nonmarkingreturn")  # no outline by design
        drawn = [g for g in font.getGlyphOrder() if g not in blank]
        assert drawn
        assert all(glyf[g].numberOfContours != 0 for g in drawn), "a glyph without outline"


def test_lean_font_subsets_restores_the_defaults():
    from fontTools import subset

    from vsaopt.reports.common import lean_font_subsets

    before = list(subset.Options._drop_tables_default)
    with lean_font_subsets():
        assert "GSUB" in subset.Options().drop_tables
    assert subset.Options._drop_tables_default == before
    assert np.all([t not in before for t in ("GSUB", "GPOS")])


def test_figures_do_not_move_with_round_off(baseline, tmp_path):
    """Histories perturbed at the level of another machine's round-off (a few ulps, and
    1e-12 W around the zeros of the power) give the same PNG and PDF bytes."""
    from vsaopt.reports.common import save_figure
    from vsaopt.reports.figures import DESIGN_PLOTS, design_plot

    rng = np.random.default_rng(7)
    evals = {}
    for name, ev in baseline.evaluations.items():
        hist = {}
        for k, v in ev.history.items():
            v = np.asarray(v, dtype=float)
            noise = v * 4e-16 * rng.standard_normal(v.shape)
            hist[k] = v + noise + (1e-12 * rng.standard_normal(v.shape) if k == "power" else 0)
        evals[name] = dataclasses.replace(ev, history=hist)
    moved = dataclasses.replace(baseline, evaluations=evals)
    for stem, key, ylabel, title in DESIGN_PLOTS:
        for tag, res in (("a", baseline), ("b", moved)):
            save_figure(design_plot(res, key, ylabel, title), tmp_path, f"{stem}_{tag}")
        for ext in ("png", "pdf"):
            a = (tmp_path / f"{stem}_a.{ext}").read_bytes()
            assert a == (tmp_path / f"{stem}_b.{ext}").read_bytes(), f"{stem}.{ext}"
