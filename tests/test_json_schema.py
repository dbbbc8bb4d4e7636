"""`flexsat schema` (model/json_schema.py): the JSON Schema generated from the reader's keys is
a valid draft-07 schema, accepts every shipped example, and rejects every model of the
bad-input suite that the reader itself refuses (type, choice, sign, unknown or missing key,
mixed forms), but for what JSON cannot say; the checks' refusals (cross-references, geometry,
physics) are left to `flexsat check`."""

import json
import tomllib

import jsonschema
import pytest

from flexsat.cli import main
from flexsat.errors import ModelError
from flexsat.model.json_schema import json_schema
from flexsat.model.reader import _build

import test_bad_input
from helpers import EXAMPLES

VALIDATOR = jsonschema.Draft7Validator(json_schema())
# reader refusals that JSON cannot express: a JSON document has no NaN, and JSON Schema counts
# 4.0 as an integer (TOML's float 4.0 against `elements`)
UNSAYABLE = {"nan-stiffness", "nan-point", "nan-history-value", "nan-tolerance",
             "float-for-elements"}


def test_the_schema_is_a_valid_draft_07_schema(tmp_path, capsys):
    jsonschema.Draft7Validator.check_schema(json_schema())
    assert main(["schema", "-o", str(tmp_path / "s.json")]) == 0
    assert json.loads((tmp_path / "s.json").read_text()) == \
        json.loads(json.dumps(json_schema()))
    assert main(["schema", "-o", str(tmp_path / "s.json")]) == 2  # not overwritten
    assert "--force" in capsys.readouterr().err


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.stem)
def test_every_example_is_valid(path):
    errors = [e.message for e in VALIDATOR.iter_errors(tomllib.loads(path.read_text()))]
    assert not errors, errors


def cases():
    """The bad-input cases that are TOML, with whether the reader (not the checks) refuses."""
    for cid, transform, _, _ in test_bad_input.CASES:
        text = transform(test_bad_input.BASE)
        if not isinstance(text, str):  # the cases of bytes that are not UTF-8
            continue
        try:
            data = tomllib.loads(text)
        except (tomllib.TOMLDecodeError, ValueError, RecursionError):  # not TOML, or hostile
            continue
        try:
            _build(data)
            yield pytest.param(data, False, id=cid)
        except ModelError:
            yield pytest.param(data, cid not in UNSAYABLE, id=cid)


@pytest.mark.parametrize("data, refused", cases())
def test_the_schema_refuses_what_the_reader_refuses(data, refused):
    """Every reader refusal is a schema error (103 of the 221 cases that are TOML, and 5 that
    JSON cannot say); a model the reader takes is valid for the schema (its refusal, in the
    other 113, is the checks')."""
    assert VALIDATOR.is_valid(data) is not refused
