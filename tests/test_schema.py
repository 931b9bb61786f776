"""The schema of the files the user writes (liggghts_sinter.schema) against its other copies: the
C++ headers' bounds, the readers' key tables and docs/materials.md."""
import re

from bad_inputs import input_bounds, pair_constants
from harness import REPO
from liggghts_sinter import bounds, materials, schema
from liggghts_sinter.loop import dataset


def test_bounds_are_those_of_the_cpp_headers():
    header = input_bounds()
    assert {k: getattr(bounds, k) for k in header} == header
    assert list(bounds.PAIR_CONSTANTS) == [c.name for c in pair_constants()]
    for c in pair_constants():
        assert bounds.PAIR_CONSTANTS[c.name] == (c.lo, c.hi, c.lo_open, c.is_switch), c.name


def test_material_keys_take_the_plugin_ranges():
    """each sintering key of a material table is checked with the range its LIGGGHTS property has"""
    by_prop = {c.name: c for c in pair_constants()}
    for key, (prop, *_rest) in materials.SINTER_KEYS.items():
        c, spec = by_prop[prop], schema.SINTER_SPECS[key]
        if c.is_switch:
            assert spec.choices == (0, 1)
            continue
        assert (spec.lo, spec.hi, spec.lo_open, spec.hi_open) == (c.lo, c.hi, c.lo_open, False), key
        assert spec.ok(c.hi) and not spec.ok(c.hi * 1.0001) and spec.ok(c.lo) != c.lo_open, key
    assert set(materials.SINTER_KEYS) | set(materials.TYPE_KEYS) | {"id", "kind"} == set(schema.ParticleType.model_fields)
    floor, c = _spec(schema.MaterialSintering, "neck_floor"), by_prop["sinterNeckFloor"]
    assert (floor.lo, floor.hi, floor.lo_open) == (c.lo, c.hi, c.lo_open)


def test_dataset_keys_are_the_schema_fields():
    assert set(dataset.DATASET_KEYS) == set(schema.DatasetTable.model_fields)
    assert set(dataset.CURVE_KEYS) == set(schema.CurveTable.model_fields)
    assert set(dataset.DILATOMETER_KEYS) == set(schema.DilatometerTable.model_fields)


def _spec(model, key):
    return next(m for m in model.model_fields[key].metadata if isinstance(m, schema.Num))


def test_docs_materials_ranges_are_the_schema():
    rows = {}
    for line in (REPO / "docs" / "materials.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[0].startswith("`"):
            rows[cells[0].strip("`")] = cells[3]
    specs = {"[sintering] neck_floor": _spec(schema.MaterialSintering, "neck_floor"),
             **{f"[contact] {k}": _spec(schema.MaterialContact, k) for k in materials.CONTACT_KEYS},
             **{k: _spec(schema.ParticleType, k) for k in (*materials.TYPE_KEYS, *materials.SINTER_KEYS)}}
    for key, spec in specs.items():
        want = " or ".join(map(str, spec.choices)) if spec.choices else \
            f"{'(' if spec.lo_open else '['}{spec.lo:g}, {spec.hi:g}{')' if spec.hi_open else ']'}"
        assert rows[key] == want, (key, rows[key], want)


def test_messages_name_value_range_and_unit_slip():
    spec = _spec(schema.ParticleType, "E")
    assert spec.problem(183.0) == "is outside [1e+08, 1e+13] Pa (Young's modulus): a value in GPa?"
    assert schema.RELATIVE_DENSITY.problem(97.55).endswith("a value in percent?")
    assert re.search(r"not a finite number", schema.TEMPERATURE_C.problem(float("nan")))
    assert schema.SINTER_SPECS["drive"].problem(0.5).startswith("must be 0 or 1")
