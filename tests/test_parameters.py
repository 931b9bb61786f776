"""Bad material parameters of the sinter contact model stop the run with one clear ERROR line
naming the constant (and the type pair)."""
import pytest

from harness import header, material_include, material_table, patch, run_liggghts

BODY = """pair_style gran model sinter tangential history
pair_coeff * *
create_atoms 1 single 0 0 -1.99e-6 units box
create_atoms 2 single 0 0 1.99e-6 units box
set atom * diameter 4e-6 density {density}
fix temp all sinter/temperature start 1673.15 hold 1
fix integr all nve/sphere
timestep 1e-10
run 1
"""


def script(materials_text=None, body=BODY):
    text = materials_text if materials_text is not None else material_include().read_text()
    return header() + text + "\n" + body.format(density=material_table().type("NiAl").values["density"])


def first_error(run):
    lines = run.error_lines()
    assert lines, f"no ERROR line; output ends:\n{run.tail()}"
    return lines[0]


def test_valid_parameters_run(tmp_path):
    run_liggghts(script(), tmp_path)          # the baseline the error cases deviate from


@pytest.mark.parametrize("var,value,words", [
    ("D0_11", "-1.5e-5", ["sinterDiffusionPrefactor", "type pair 1-1", "-1.5e-05"]),
    ("D0_12", "0", ["sinterDiffusionPrefactor", "type pair 1-2"]),
    ("psi_22", "190", ["sinterDihedralAngle", "type pair 2-2", "190"]),
    ("psi_11", "0", ["sinterDihedralAngle", "type pair 1-1"]),
    ("Tact_11", "0", ["sinterActivationTemperature", "type pair 1-1"]),
    ("Tact_12", "-10", ["sinterActivationTemperature", "type pair 1-2"]),
    ("drive_22", "0.5", ["sinterDrivingForce", "type pair 2-2", "0 or 1"]),
    ("Omega_11", "-1e-29", ["sinterAtomicVolume", "type pair 1-1"]),
    ("delta_22", "0", ["sinterBoundaryWidth", "type pair 2-2"]),
    ("gamma_11", "-1", ["sinterSurfaceEnergy", "type pair 1-1"]),
    ("dH_22", "-1e3", ["sinterActivationEnthalpy", "type pair 2-2"]),
    ("neck_floor", "0", ["sinterNeckFloor"]),
])
def test_out_of_range(tmp_path, var, value, words):
    run = run_liggghts(script(), tmp_path, variables={var: value}, expect_fail=True)
    line = first_error(run)
    for w in words:
        assert w in line, f"{w!r} not in {line!r}"


def test_missing_parameter(tmp_path):
    text = material_include().read_text()
    start = text.index("fix s_D0 ")
    end = text.index("fix s_dH ")
    run = run_liggghts(script(text[:start] + text[end:]), tmp_path, expect_fail=True)
    assert "sinterDiffusionPrefactor" in first_error(run)


def test_asymmetric_parameter(tmp_path):
    text = material_include().read_text()
    text = patch(text, "${D0_11} ${D0_12} ${D0_11}  ${D0_12} ${D0_22}", "${D0_11} 1e-2 ${D0_11}  ${D0_12} ${D0_22}")
    run = run_liggghts(script(text), tmp_path, expect_fail=True)
    line = first_error(run)
    assert "symmetric" in line and "sinterDiffusionPrefactor" in line, line


def test_missing_temperature_fix(tmp_path):
    body = patch(BODY, "fix temp all sinter/temperature start 1673.15 hold 1\n", "")
    run = run_liggghts(script(body=body), tmp_path, expect_fail=True)
    assert "fix sinter/temperature" in first_error(run)
