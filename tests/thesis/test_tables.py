"""venosus.thesis against the specification's tables (shared/spec/tables), parsed here independently."""

from __future__ import annotations

import pytest

from tests.conftest import TABLES, read_table
from venosus import thesis
from venosus.thesis import tables


@pytest.mark.parametrize("key", sorted(tables.FILES))
def test_packaged_tables_are_verbatim_copies_of_the_spec(key):
    spec = TABLES / tables.FILES[key]
    if not spec.exists():
        pytest.skip(f"spec table {spec.name} not found at {TABLES}")
    assert tables.path(key).read_text() == spec.read_text()


def test_inputs_record_holds_every_row_of_tables_8_1_to_8_3():
    rows = read_table("table_8_1_to_8_3_dv_model_inputs.csv")
    by_value = {r["name"]: float(r["value"]) for r in rows}
    i = thesis.INPUTS
    # a hand-written map, not the module's: a renamed field or a wrong row breaks it
    pairs = {"L0_LPV": i.L0_LPV_mm, "L0_DV": i.L0_DV_mm, "L0_IUV": i.L0_IUV_mm, "R0_IUV_curvature": i.R0_IUV_mm,
             "beta0_IUV_tract_angle": i.beta0_IUV_deg, "D_over_H_LPV": i.DH_LPV, "D_over_H_DV_isthmus": i.DH_DVin,
             "D_over_H_DV_outlet": i.DH_DVout, "D_over_H_IUV": i.DH_IUV, "sample_volume_length": i.sample_volume_mm,
             "c1_LPV_IUV": i.c1_LPV_IUV_Pa, "k1_LPV_IUV": i.k1_LPV_IUV_Pa, "k2_LPV_IUV": i.k2_LPV_IUV,
             "c1_DV": i.c1_DV_Pa, "k1_DV": i.k1_DV_Pa, "k2_DV": i.k2_DV, "wall_density": i.wall_density_kg_m3,
             "density": i.density_kg_m3, "viscosity": i.viscosity_cP, "C_UV": i.C_UV_ml_mmHg,
             "Rc_IVC": i.Rc_IVC_mmHg_s_ml, "C_IVC": i.C_IVC_ml_mmHg, "Rc_HeR": i.Rc_HeR_mmHg_s_ml,
             "C_HeR": i.C_HeR_ml_mmHg, "Q_UV_placenta": i.Q_UV_ml_min, "Q_DV_measured": i.Q_DV_measured_ml_min,
             "Q_LPV_measured": i.Q_LPV_measured_ml_min, "Q0_UV_star": i.Q0_ml_min, "P0_HeR": i.P0_HeR_mmHg,
             "P0_IVC": i.P0_IVC_mmHg, "cardiac_period": i.period_s, "dL_IUV": i.dL_IUV_mm, "dL_DV": i.dL_DV_mm,
             "dL_LPV": i.dL_LPV_mm, "time_step": i.time_step_ms, "cycles": i.cycles}
    assert set(pairs) == set(by_value)
    for name, value in pairs.items():
        assert value == by_value[name], name
    # Eq. 8.21 by hand: 205.2 - 96.7 = 108.5 ml/min to the left lobe
    assert i.Q_HeL_ml_min == pytest.approx(108.5, abs=1e-9)
    assert i.material("DV") == thesis.Material(374.4, 1128.9, 6.2)


def test_table_8_4_rows_are_the_spec_rows():
    spec = read_table("table_8_4_parametric_study.csv")
    rows = thesis.table_8_4()
    assert len(rows) == len(spec) == 12
    for r, row in zip(spec, rows):
        assert (row.case, row.model) == (int(r["case"]), r["model"])
        for col in (*thesis.INPUT_COLUMNS, *thesis.OUTPUT_COLUMNS):
            assert row[col] == (float(r[col]) if r[col] else None), (r["case"], r["model"], col)
    assert [r.case for r in thesis.table_8_4("CFD")] == [1, 6, 9]
    assert thesis.table_8_4_row(6, "CFD")["DPI_DVin"] is None
    assert thesis.case_inputs(9)["D_IUV_mm"] == 4.1
    # Haugen's measured DV shunt (Sec. 8.2.2): 54.2 / 205.2
    assert thesis.measured_dv_shunt() == pytest.approx(54.2 / 205.2)


def test_table_6_1_rows_are_the_spec_rows():
    spec = read_table("table_6_1_iuv_dv_parameters.csv")
    rows = thesis.table_6_1()
    assert len(rows) == len(spec)
    for r, row in zip(spec, rows):
        assert (row.vessel, row.sample) == (r["vessel"], r["sample"])
        assert (row.Ri_mm, row.a1_Pa, row.a2_Pa, row.a3) == tuple(float(r[k]) for k in ("Ri_mm", "a1_Pa", "a2_Pa", "a3"))
    from venosus.thesis.chapter6 import statistics

    mean = [r for r in spec if r["vessel"] == "DV" and r["sample"] == "mean"][0]
    assert statistics("DV")["a1"][0] == float(mean["a1_Pa"])


@pytest.mark.parametrize("bad", [0, 10, 2.5, "x", None])
def test_unknown_case_is_a_one_line_error(bad):
    from venosus.errors import InputError

    with pytest.raises(InputError, match="Table 8.4"):
        thesis.case_inputs(bad)


def test_records_are_frozen():
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        thesis.INPUTS.Q0_ml_min = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        thesis.table_8_4_row(2).outputs["h_DVin"] = 0.5  # type: ignore[index]


def test_table_7_1_rows_are_the_spec_rows():
    spec = read_table("table_7_1_uvwj_parameters.csv")
    rows = thesis.table_7_1()
    assert [r.specimen for r in rows] == [r["specimen"] for r in spec]
    mean = [r for r in spec if r["specimen"] == "mean"][0]
    got = thesis.table_7_1_row("mean")
    assert (got.c1_kPa, got.k1_kPa, got.k2, got.alpha_deg, got.Ri_mm, got.A0_mm2) == tuple(
        float(mean[k]) for k in ("c1_kPa", "k1_kPa", "k2", "alpha_deg", "Ri_mm", "A0_mm2"))


def test_the_cord_wall_is_the_table_7_1_mean():
    from venosus.fetal.tube_laws import CORD_A0, CORD_RI, CORD_WALL

    # by hand from the printed mean row: 0.420 kPa, 2.435 kPa, 6.8, 4.3 deg, Ri 1.48 mm, A0 37.0 mm^2
    assert CORD_WALL["c1"] == pytest.approx(420.0) and CORD_WALL["k1"] == pytest.approx(2435.0)
    assert (CORD_WALL["k2"], CORD_WALL["alpha_deg"], CORD_WALL["beta_deg"]) == (6.8, 4.3, 10.0)
    assert CORD_RI == pytest.approx(1.48e-3) and CORD_A0 == pytest.approx(37.0e-6)
