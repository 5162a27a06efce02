"""``venosus fsi tube1d``: the 1D flexible tube from the command line, through venosus.cli.main."""

import csv
import json
import math

import pytest

from venosus.cli import main

#: the default tube (docs/coupling.md: CoCoNuT's tube examples), SI
E, H, RHO, R0, LENGTH, CELLS = 3.0e5, 1.0e-3, 1000.0, 5.0e-3, 0.05, 100


def _run(tmp_path, *flags, name="out"):
    """The exit status (argparse's refusals included) and the output folder."""
    out = tmp_path / name
    try:
        return main(["fsi", "tube1d", *flags, "--out", str(out)]), out
    except SystemExit as exc:
        return exc.code, out


def _summary(out):
    return json.loads((out / "summary.json").read_text())


def _history(out):
    with open(out / "history.csv") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def test_the_measured_wave_speed_is_moens_korteweg(tmp_path, capsys):
    """A linear pulse (0.1 mmHg): the peak's speed between z = L/4 and 3L/4 is the Moens-Korteweg speed
    within 1 % (measured +0.31 % at dt = 0.1 ms: backward Euler's damping delays the peak a little)."""
    rc, out = _run(tmp_path, "--coupling", "iqn-ils", "--steps", "100", "--amplitude-mmhg", "0.1")
    assert rc == 0
    s = _summary(out)
    assert (s["E_Pa"], s["h_m"], s["rho_kg_m3"], s["r0_m"], s["length_m"], s["cells"]) == (E, H, RHO, R0, LENGTH, CELLS)
    c_mk = math.sqrt(E * H / (2.0 * RHO * R0))  # = sqrt(30) m/s
    assert s["wave_speed_m_s"] == pytest.approx(c_mk, rel=0.01)
    assert s["moens_korteweg_m_s"] == pytest.approx(c_mk, rel=1e-12)
    assert s["converged"] is True and s["status"] == "ok" and s["steps"] == 100 and s["dt_s"] == 1e-4
    assert s["coupling"] == "iqn-ils" and s["reuse"] == 10 and s["wall_time_s"] > 0
    assert 1 <= s["mean_coupling_iterations"] <= s["max_coupling_iterations"]
    head, rows = _history(out)
    assert head[:4] == ["t_s", "step", "coupling_iterations", "residual_m"]
    assert {"p_mid_mmHg", "dr_mid_mm", "p_quarter_mmHg", "p_three_quarters_mmHg"} <= set(head)
    assert len(rows) == 100 and float(rows[-1][0]) == pytest.approx(0.01)
    assert sum(int(r[2]) for r in rows) / 100 == pytest.approx(s["mean_coupling_iterations"])
    assert (out / "tube1d.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = capsys.readouterr().out.splitlines()
    assert sum(line.startswith("step ") for line in lines) == 10  # a progress line every 10 %


def test_iqn_ils_takes_fewer_iterations_than_aitken(tmp_path):
    rc, iqn = _run(tmp_path, "--coupling", "iqn-ils", "--steps", "10", name="iqn")
    assert rc == 0
    rc, aitken = _run(tmp_path, "--coupling", "aitken", "--steps", "10", name="aitken")
    assert rc == 0
    a, b = _summary(iqn), _summary(aitken)
    assert a["mean_coupling_iterations"] < b["mean_coupling_iterations"]
    assert b["reuse"] is None and b["converged"] is True
    assert a["wave_speed_m_s"] is None  # 1 ms: the peak has reached no probe yet


@pytest.mark.parametrize("flags, named", [
    (["--steps", "0"], "--steps 0"),
    (["--dt", "0.5"], "--dt: 0.5"),
    (["--amplitude-mmhg", "-1"], "--amplitude-mmhg: -1"),
    (["--cells", "2"], "--cells 2"),
    (["--tolerance", "1"], "--tolerance: 1"),
    (["--omega", "0"], "--omega (--coupling iqn-ils): 0"),
    (["--coupling", "aitken", "--omega", "1.5"], "--omega (--coupling aitken): 1.5"),
    (["--coupling", "aitken", "--reuse", "5"], "--reuse 5"),
    (["--reuse", "-1"], "--reuse -1"),
    (["--max-iterations", "0"], "--max-iterations 0"),
    (["--coupling", "newton"], "--coupling: invalid choice: 'newton'"),
    (["--steps", "ten"], "--steps: invalid int value: 'ten'"),
])
def test_bad_flags_exit_2_naming_the_flag(tmp_path, capsys, flags, named):
    assert _run(tmp_path, *flags)[0] == 2
    err = capsys.readouterr().err.strip()
    assert named in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out").exists()  # refused before the output folder


def test_an_out_that_is_a_file_exits_2(tmp_path, capsys):
    (tmp_path / "out").write_text("")
    assert _run(tmp_path, "--steps", "1")[0] == 2
    assert "--out" in capsys.readouterr().err


def test_gauss_seidel_without_relaxation_fails_with_3(tmp_path, capsys):
    """omega = 1 diverges on this tube (docs/coupling.md): status 3 at the first step, history.csv with its
    header and no step, summary.json says failed."""
    rc, out = _run(tmp_path, "--coupling", "gauss-seidel", "--omega", "1", "--steps", "5")
    assert rc == 3
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "failed at step 1" in err and "history.csv" in err
    head, rows = _history(out)
    assert head[0] == "t_s" and rows == []
    s = _summary(out)
    assert s["status"] == "failed" and s["converged"] is False and s["steps"] == 0 and s["error"]


def test_a_failure_after_some_steps_keeps_them(tmp_path, capsys):
    """IQN-ILS without reuse needs 25-30 iterations per step: a cap of 27 stops it after a few steps; those
    are in history.csv and the message says how many."""
    rc, out = _run(tmp_path, "--coupling", "iqn-ils", "--reuse", "0", "--max-iterations", "27", "--steps", "20")
    assert rc == 3
    s = _summary(out)
    head, rows = _history(out)
    assert 1 <= s["steps"] < 20 and len(rows) == s["steps"] and s["converged"] is False
    assert [int(r[1]) for r in rows] == list(range(1, s["steps"] + 1))
    err = capsys.readouterr().err
    assert f"the {s['steps']} steps done" in err and "did not converge in 27 iterations" in err
    assert (out / "tube1d.png").exists()
