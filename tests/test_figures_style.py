"""Every report figure is fit for a paper (vsaopt.reports): drawn on cheap real inputs, no
two texts overlap and each lies inside the figure, every axis is labelled with its unit,
no code name is shown, the PDFs embed TrueType (not Type 3) fonts, and no title says
"analogue" or shows a path of the machine."""

import dataclasses
import re
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.legend import Legend
from matplotlib.text import Text

from vsaopt.closed_form.realizability import realizability
from vsaopt.closed_form.validity import paper_spring
from vsaopt.core.params import SpringParams
from vsaopt.physics.model import Model
from vsaopt.reports import figures, free_throw, optimal, realizable, spring, sweep, validity
from vsaopt.reports.common import ONE_COLUMN, TWO_COLUMNS, new_figure, save_figure
from vsaopt.reports.labels import label, strip_paths, title

#: one worker (tests/conftest.py): the inputs are solved and each figure drawn once
pytestmark = pytest.mark.xdist_group("test_figures_style")

TOL = 0.5  # px: boxes closer than this do not count as overlapping or sticking out
UNIT = re.compile(r"\[[^\[\]]+\]")
#: What a code name looks like: a unit suffix, a dotted column key, a history key.
CODE = re.compile(r"_(J|W|Nm|N|s|pct|Nm_per_rad)\b|\b[a-z]+\.[a-z]+_\w+|\bk_tors\b|\btheta_d\b")


# --- inputs: small, solved once per module ---------------------------------------------


@pytest.fixture(scope="module")
def baseline():
    from vsaopt.studies.baseline import BaselineSpec, run_baseline
    from vsaopt.tasks.throw import ThrowParams

    thr = ThrowParams(release_speed=31.0)
    return run_baseline(BaselineSpec(throw=thr, calibrate=None, grid_points=1001))


@pytest.fixture(scope="module")
def optimum(throw, profile):
    from vsaopt.studies.optimal import run_optimal_stiffness

    designs, objectives = ("antagonistic", "serial"), ("net", "positive")
    return run_optimal_stiffness(
        throw, profile, Model(), designs=designs, objectives=objectives, n=20
    )


@pytest.fixture(scope="module")
def free(throw, profile):
    from vsaopt.ocp import StiffnessSpec
    from vsaopt.studies.free_throw import run_free_throw

    k0 = float(profile.value(profile.times[:1], "right")[0])
    spec = StiffnessSpec("free", k_start=k0)
    return run_free_throw(throw, profile, Model(), n=20, stiffness=spec)


@pytest.fixture(scope="module")
def sized_run(baseline):
    """A realizable-designs run without its spring search: both designs on the paper's
    springs, the Table I closed form as baseline and (a second curve) as 'optimum'."""
    from vsaopt.studies.realizable import force_allowed

    sp, model = paper_spring(), baseline.spec.model
    x_max = sp.max_compression
    sized, results = {}, []
    for design in ("antagonistic", "serial"):
        ev = baseline.evaluations[design]
        chk = realizability(ev, sp, law=model.law, pulley_radius=model.actuator.pulley_radius)
        sized[design] = SimpleNamespace(
            spring=sp, limits=(0.05 * x_max, 0.95 * x_max), force_allowed_N=force_allowed(sp)
        )
        for objective, drive in (("net", None), ("positive", None)):
            drive = "output" if design == "serial" else drive
            results.append(
                SimpleNamespace(
                    design=design,
                    objective=objective,
                    serial_drive=drive,
                    baseline_eval=ev,
                    baseline_check=chk,
                    optimal_eval=ev,
                    optimal_check=chk,
                )
            )
    return SimpleNamespace(sized=sized, results=results)


SWEEP_SPEC = {
    "title": "Baseline energy vs ball mass (Table I stiffness, release speed held), "
    "from /home/someone/work/problems/sweep-ball-mass.toml",
    "x": "body.m_ball",
    "y": ["antagonistic.energy_J", "serial.energy_J", "serial.link_work_J"],
    "ratio": ["antagonistic.energy_J", "serial.energy_J"],
}
SWEEP_OPT_SPEC = {
    "title": "Positive work vs release speed: Table I baseline and optimal stiffness",
    "x": "throw.release_speed",
    "yscale": "log",
    "y": [
        "antagonistic.positive.baseline_energy_J",
        "antagonistic.positive.optimal_energy_J",
        "serial.positive.baseline_energy_J",
        "serial.positive.optimal_energy_J",
    ],
}


def _sweep_rows(spec):
    x = np.linspace(0.0, 0.5, 6) if spec["x"] == "body.m_ball" else np.linspace(20, 40, 5)
    return [
        {"status": "ok", spec["x"]: float(v)}
        | {k: 10.0 + (j + 1) * 40.0 * float(v) + 5.0 * j for j, k in enumerate(spec["y"])}
        for v in x
    ]


def _spring_inputs():
    from vsaopt.reports.spring_study import spring_study

    _res, base, law = spring_study()
    return base, SpringParams(), law


#: Every figure function of vsaopt.reports: name -> (fixtures it needs, draw(*fixtures)).
FIGURES = {
    "fig7_trajectory": (("baseline",), figures.fig7_trajectory),
    "fig8_torque_angle": (("baseline",), figures.fig8_torque_angle),
    **{
        stem: (("baseline",), lambda b, k=key, y=ylab, t=tit: figures.design_plot(b, k, y, t))
        for stem, key, ylab, tit in figures.DESIGN_PLOTS
    },
    "fig12_power_into_an_axes": (
        ("baseline",),
        lambda b: figures.design_plot(
            b, "power", label("power"), "Input power", ax=new_figure(figsize=(ONE_COLUMN, 3.2))[1]
        ),
    ),
    "spring_compressions": (("baseline",), figures.spring_range),
    "optimal_antagonistic": (
        ("optimum", "profile"),
        lambda rs, p: optimal.optimal_figure([r for r in rs if r.design == "antagonistic"], p),
    ),
    "optimal_serial": (
        ("optimum", "profile"),
        lambda rs, p: optimal.optimal_figure(
            [r for r in rs if r.design == "serial"], p, Model().law.max_compression
        ),
    ),
    "margins_optimal": (
        ("optimum",),
        lambda rs: validity.margins_figure(optimal.margins_panels(rs)),
    ),
    "free_throw": (("free",), free_throw.free_throw_figure),
    "margins_free_throw": (
        ("free",),
        lambda rs: validity.margins_figure(free_throw.margins_panels(rs)),
    ),
    "realizable_antagonistic": (
        ("sized_run",),
        lambda run: realizable.realizable_figure(run, "antagonistic"),
    ),
    "realizable_serial": (("sized_run",), lambda run: realizable.realizable_figure(run, "serial")),
    "sweep_ratio": ((), lambda: sweep.plot(_sweep_rows(SWEEP_SPEC), SWEEP_SPEC)),
    "sweep_log": ((), lambda: sweep.plot(_sweep_rows(SWEEP_OPT_SPEC), SWEEP_OPT_SPEC)),
    "fig09_force": ((), lambda: spring.force_figure(*_spring_inputs())),
    "fig10_stiffness": ((), lambda: spring.stiffness_figure(*_spring_inputs()[:2])),
}


@pytest.fixture(scope="module")
def drawn(request):
    """name -> the drawn figure (each drawn once, on the Agg canvas)."""
    cache = {}

    def get(name):
        if name not in cache:
            needs, draw = FIGURES[name]
            fig = draw(*(request.getfixturevalue(n) for n in needs))
            FigureCanvasAgg(fig)
            fig.canvas.draw()
            cache[name] = fig
        return cache[name]

    return get


# --- what is on a drawn figure --------------------------------------------------------------


def _shown(t: Text) -> bool:
    return t.get_visible() and bool(t.get_text().strip())


def _tick_labels(axis) -> list[Text]:
    """The tick labels an axis draws: of its ticks in view (get_ticklabels also gives
    those the locator places beyond the limits, which are not drawn)."""
    ticks = axis._update_ticks()  # the ticks drawn
    return [t for tick in ticks for t in (tick.label1, tick.label2) if _shown(t)]


def _axes_texts(ax) -> list[Text]:
    """The texts drawn on one axes: titles, axis labels, the ticks' labels in view, the
    offset texts, its texts and annotations, its legend's."""
    out = [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label]
    for axis in (ax.xaxis, ax.yaxis):
        out += _tick_labels(axis)
        out.append(axis.get_offset_text())
    out += ax.texts
    leg = ax.get_legend()
    if leg is not None:
        out += [*leg.get_texts(), leg.get_title()]
    return [t for t in out if _shown(t)] if ax.axison else [t for t in ax.texts if _shown(t)]


def _figure_texts(fig) -> list[Text]:
    out = list(fig.texts)
    for leg in fig.legends:
        out += [*leg.get_texts(), leg.get_title()]
    return [t for t in out if _shown(t)]


def _box(t: Text, renderer):
    return Text.get_window_extent(t, renderer)  # the text alone (an annotation's arrow not)


def _overlap(a, b) -> bool:
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return w > TOL and h > TOL


# --- the checks ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", FIGURES)
def test_no_text_overlaps_another_or_leaves_the_figure(drawn, name):
    fig = drawn(name)
    renderer = fig.canvas.get_renderer()
    groups = [_axes_texts(ax) for ax in fig.axes]
    everything = [t for g in groups for t in g] + _figure_texts(fig)
    boxes = [(t, _box(t, renderer)) for t in everything]
    page = fig.bbox
    for t, b in boxes:
        inside = min(b.x0 - page.x0, b.y0 - page.y0, page.x1 - b.x1, page.y1 - b.y1)
        assert inside >= -TOL, f"{name}: {t.get_text()!r} leaves the figure"
    # no two texts of the whole figure overlap (within one axes, across axes, titles, legends)
    for i, (t, a) in enumerate(boxes):
        for u, b in boxes[i + 1 :]:
            assert not _overlap(a, b), f"{name}: {t.get_text()!r} overlaps {u.get_text()!r}"


@pytest.mark.parametrize("name", FIGURES)
def test_every_axis_is_labelled_with_its_unit(drawn, name):
    fig = drawn(name)
    for ax in fig.axes:
        if not ax.axison:
            continue
        for axis in (ax.xaxis, ax.yaxis):
            if not _tick_labels(axis):
                continue  # a shared axis without tick labels: its neighbour is labelled
            text = axis.label.get_text()
            assert text.strip(), f"{name}: an axis without a label"
            assert UNIT.search(text), f"{name}: {text!r} has no unit in brackets"


@pytest.mark.parametrize("name", FIGURES)
def test_no_code_name_and_no_analogue_or_path_in_titles(drawn, name):
    fig = drawn(name)
    texts = [t.get_text() for ax in fig.axes for t in _axes_texts(ax)]
    texts += [t.get_text() for t in _figure_texts(fig)]
    for text in texts:
        assert not CODE.search(text), f"{name}: code name in {text!r}"
    titles = [ax.get_title(loc) for ax in fig.axes for loc in ("left", "center", "right")]
    titles += [fig.get_suptitle()]
    for text in filter(None, titles):
        assert "analogue" not in text.lower(), f"{name}: {text!r}"
        assert not re.search(r"(^|[\s(])[~]?/\w", text), f"{name}: a path in {text!r}"
    legends = [ax.get_legend() for ax in fig.axes] + list(fig.legends)
    assert all(isinstance(leg, Legend) for leg in legends if leg is not None)


@pytest.mark.parametrize("name", ["fig12_power", "margins_optimal", "sweep_ratio", "fig09_force"])
def test_pdf_embeds_truetype_fonts_and_png_has_a_fixed_dpi(drawn, name, tmp_path):
    assert save_figure(drawn(name), tmp_path, name) == [f"{name}.png", f"{name}.pdf"]
    pdf = (tmp_path / f"{name}.pdf").read_bytes()
    assert b"/Subtype /Type3" not in pdf
    assert b"/FontFile2" in pdf
    assert b"/CIDFontType2" in pdf or b"/TrueType" in pdf  # Type 42: TrueType outlines
    from matplotlib.image import imread

    w = imread(tmp_path / f"{name}.png").shape[1]
    assert w / drawn(name).get_figwidth() == pytest.approx(200, abs=1)


@pytest.mark.parametrize("name", FIGURES)
def test_width_is_one_or_two_columns(drawn, name):
    assert drawn(name).get_figwidth() in (ONE_COLUMN, TWO_COLUMNS)


def test_labels_have_display_names_with_units():
    assert label("body.m_ball") == "ball mass [kg]"
    assert label("antagonistic.energy_J") == "antagonistic: input work [J]"
    assert label("k_tors") == "joint stiffness k [Nm/rad]"
    assert label("stored") == "stored energy W_in − W_out [J]"
    assert label("serial.positive.optimal_energy_J") == "serial, positive work: optimum [J]"
    assert label("power_total", "kW") == "total drive power [kW]"
    assert label("losses.coulomb_linear") == "Coulomb friction of the linear drives [N]"
    assert label("stiffness.k_min") == "lower bound of the free stiffness [Nm/rad]"  # schema
    # the fallback: the unit suffix in brackets, underscores as spaces
    assert label("rigid.peak_drive_torque_Nm") == "rigid: peak drive torque [Nm]"
    assert label("some_rate_Nm_per_rad") == "some rate [Nm/rad]"
    assert label("wall_time_s") == "wall time [s]"
    assert label("count") == "count"


def test_event_labels_are_spread_apart_inside_their_range():
    xs = np.array([0.0, 1.0, 1.5, 2.0, 10.0, 19.5])
    out = figures.spread(xs, 2.0, 0.5, 19.0)
    assert np.all(np.diff(out) >= 2.0 - 1e-12)  # no two closer than the gap
    assert out[0] >= 0.5
    assert out[-1] <= 19.0
    assert out[4] == 10.0  # a label with room stays over its event
    assert figures.spread([5.0, 5.0], 2.0, 0.0, 20.0).tolist() == [4.0, 6.0]  # centred


def test_titles_lose_paths_and_wrap():
    assert strip_paths("Elbow motion (/home/u/data/flexion.csv)") == "Elbow motion (flexion.csv)"
    assert strip_paths("stiffness dF/dx [kN/m], x / x_max") == "stiffness dF/dx [kN/m], x / x_max"
    assert strip_paths(r"from C:\\Users\\u\\a.toml and data/b.csv") == "from a.toml and b.csv"
    wrapped = title("word " * 40, ONE_COLUMN)
    assert "\n" in wrapped
    assert max(map(len, wrapped.splitlines())) <= 51


def test_a_csv_trajectory_names_its_file_not_its_path(baseline):
    traj = dataclasses.replace(baseline.trajectory, source="/home/someone/data/flexion.csv")
    fig = figures.fig7_trajectory(dataclasses.replace(baseline, trajectory=traj))
    assert fig.get_suptitle() == "Elbow motion (flexion.csv)"
