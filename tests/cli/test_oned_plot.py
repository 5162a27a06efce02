"""``venosus oned plot RESULT --vessel NAME [--at F ...] [--along] [--out FILE]`` and the probe figure
of ``oned run`` with many probes (a readable subset, named in a legend, counted in the title)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pytest
import yaml

from venosus.cli import main
from venosus.oned.plots import MAX_PROBE_LINES, probe_figure, shown_probes, vessel_waveforms
from venosus.oned.results_file import read
from venosus.oned.simulation import RunResult

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A finished run of two vessels (inlet -> outlet), 0.05 s, fields every 5 ms."""
    tmp = tmp_path_factory.mktemp("plot")
    law = {"laplace": {"beta": 3.0e5}}
    doc = {
        "blood": {"density": 1000.0},
        "solver": {"t_end": 0.05},
        "vessels": [{"name": "inlet_vein", "length": 0.02, "nodes": 11, "area": 1.0e-4, "wall": law},
                    {"name": "outlet_vein", "length": 0.03, "nodes": 16, "area": 1.0e-4, "wall": law}],
        "junctions": [["inlet_vein.outlet", "outlet_vein.inlet"]],
        "boundaries": {"inlet_vein.inlet": {"inflow": {"gaussian": {"peak": 1.0e-6, "t0": 0.01, "sigma": 0.003}}},
                       "outlet_vein.outlet": {"reflection": 0.0}},
        "probes": {"P1": "inlet_vein@0.5"},
    }
    net = tmp / "net.yaml"
    net.write_text(yaml.safe_dump(doc, sort_keys=False))
    out = tmp / "run"
    assert main(["oned", "run", str(net), "--out", str(out), "--no-progress", "--field-interval", "0.005"]) == 0
    return out


def plot(capsys, *argv):
    rc = main(["oned", "plot", *map(str, argv)])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def is_png(path):
    return path.read_bytes()[:8] == PNG and path.stat().st_size > 5000


def test_waveforms_default_at_the_middle(run_dir, capsys):
    rc, out, err = plot(capsys, run_dir, "--vessel", "inlet_vein")
    assert rc == 0, err
    png = run_dir / "inlet_vein_at_0.5.png"
    assert is_png(png) and str(png) in out and "11 field times" in out


def test_waveforms_at_several_points_from_the_file_itself(run_dir, capsys, tmp_path):
    target = tmp_path / "sub" / "w.png"
    rc, _, err = plot(capsys, run_dir / "results.h5", "--vessel", "outlet_vein", "--at", 0, "--at", 1,
                      "--out", target)
    assert rc == 0, err
    assert is_png(target)


def test_space_time(run_dir, capsys, tmp_path):
    rc, _, err = plot(capsys, run_dir, "--vessel", "outlet_vein", "--along")
    assert rc == 0, err
    assert is_png(run_dir / "outlet_vein_along.png")
    rc, _, err = plot(capsys, run_dir, "--vessel", "outlet_vein", "--along", "--out", tmp_path / "st.svg")
    assert rc == 0 and (tmp_path / "st.svg").read_text().lstrip().startswith("<?xml")


def test_waveform_figure_labels_units_and_legend(run_dir):
    v = read(run_dir / "results.h5").vessel("outlet_vein")
    saved = {}
    orig = plt.Figure.savefig

    def keep(fig, *a, **k):
        saved["fig"] = fig
        return orig(fig, *a, **k)

    plt.Figure.savefig = keep
    try:
        vessel_waveforms(v, [0.0, 0.5], run_dir / "check.png")
    finally:
        plt.Figure.savefig = orig
    ax_p, ax_q = saved["fig"].axes
    assert ax_p.get_ylabel() == "pressure (mmHg)" and ax_q.get_xlabel() == "time (s)"
    assert ax_q.get_ylabel() in ("flow (ml/s)", "flow (ml/min)")
    labels = [t.get_text() for t in saved["fig"].legends[0].get_texts()]
    assert labels == ["z = 0 cm (0 of 3 cm)", "z = 1.5 cm (0.5 of 3 cm)"]
    # the plotted pressure is the file's, in mmHg
    assert np.allclose(ax_p.lines[1].get_ydata(), 0.5 * (v.p[:, 7] + v.p[:, 8]) / 133.322387415)  # z = 1.5 cm
    assert np.ptp(ax_p.lines[1].get_ydata()) > 0.01


@pytest.mark.parametrize("argv, words", [
    (["--vessel", "inlet_vien"], "did you mean 'inlet_vein'?"),
    (["--vessel", "inlet_vein", "--at", "1.5"], "--at 1.5"),
    (["--vessel", "inlet_vein", "--at", "nan"], "--at nan"),
    (["--vessel", "inlet_vein", "--at", "0.2", "--along"], "not both"),
    (["--vessel", "inlet_vein", "--out", "x.jpeg2"], "--out x.jpeg2"),
])
def test_bad_input_is_one_line_and_writes_nothing(run_dir, capsys, argv, words):
    before = set(run_dir.iterdir())
    rc, _, err = plot(capsys, run_dir, *argv)
    assert rc == 2 and err.count("\n") == 1 and words in err, err
    assert set(run_dir.iterdir()) == before


def test_bad_result_paths(tmp_path, capsys, run_dir):
    (tmp_path / "empty").mkdir()
    (tmp_path / "text.h5").write_text("hello")
    for path, words in ((tmp_path / "missing", "no such file"), (tmp_path / "empty", "no results.h5 in this folder"),
                        (tmp_path / "text.h5", "not a readable HDF5 file"),
                        (run_dir / "probes.csv", "not a readable HDF5 file")):
        rc, _, err = plot(capsys, path, "--vessel", "v")
        assert rc == 2 and err.count("\n") == 1 and words in err, err
    with pytest.raises(SystemExit) as e:  # --vessel is required (argparse)
        main(["oned", "plot", str(run_dir)])
    assert e.value.code == 2 and "--vessel" in capsys.readouterr().err


def fake_result(n: int) -> RunResult:
    t = np.linspace(0, 1, 50)
    return RunResult(t, {f"v{i:02d}": {"p": 1e4 + 100 * i * np.sin(6 * t), "q": (i % 7 + 1) * 1e-6 * (1 + np.sin(6 * t)),
                                       "A": np.full_like(t, 1e-4)} for i in range(n)})


def test_many_probes_show_a_named_subset():
    res = fake_result(77)
    names = shown_probes(res)
    assert len(names) == MAX_PROBE_LINES == 8
    # the largest time-mean |q| (i % 7 == 6: mean 7e-6 m^3/s, 11 of them), the first 8 in file order
    assert names == ["v06", "v13", "v20", "v27", "v34", "v41", "v48", "v55"]
    fig = probe_figure(res, title="adan56.yaml")
    try:
        ax_p, ax_q = fig.axes
        assert len(ax_p.lines) == len(ax_q.lines) == 8
        assert [t.get_text() for t in fig.legends[0].get_texts()] == names
        assert ax_p.get_title() == "adan56.yaml: 8 of 77 probes shown (largest mean |flow|)"
    finally:
        plt.close(fig)


def test_few_probes_are_all_shown_and_named():
    res = fake_result(3)
    fig = probe_figure(res, title="net.yaml")
    try:
        assert [t.get_text() for t in fig.legends[0].get_texts()] == ["v00", "v01", "v02"]
        assert fig.axes[0].get_title() == "net.yaml"
    finally:
        plt.close(fig)
