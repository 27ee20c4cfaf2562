#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Validates the bundled and untuned scenarios and the LQ test files against scenarios/schema.json, and
checks that the schema rejects files the loader rejects (so that a schema accepting anything
fails this test). Usage: validate_schema.py REPO_ROOT [FILE ...]; extra files must be valid."""
import copy
import json
import pathlib
import sys

import jsonschema


def main() -> int:
    root = pathlib.Path(sys.argv[1])
    schema = json.loads((root / "scenarios/schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)

    files = [path for folder in ["scenarios", "scenarios/untuned", "tests/scenarios/data"]
             for path in sorted((root / folder).glob("*.json"))] + [
                 pathlib.Path(f) for f in sys.argv[2:]]
    files = [f for f in files if f.name != "schema.json"]
    failures = 0
    for path in files:
        errors = list(validator.iter_errors(json.loads(path.read_text())))
        for error in errors:
            where = "/".join(str(p) for p in error.absolute_path) or "top level"
            print(f"{path.relative_to(root) if path.is_relative_to(root) else path}: {where}: "
                  f"{error.message[:200]}")
        failures += bool(errors)
    valid = len(files) - failures

    # Each mutation of a valid file is an error the loader reports; the schema must too.
    base = json.loads((root / "scenarios/two_unicycles.json").read_text())
    mutations = {
        "unknown top-level key": lambda g: g.update(horizn=20),
        "misspelt term key": lambda g: g["players"][0]["costs"][0].update(wieght=1),
        "unknown model": lambda g: g["players"][0].update(model="Bicycle"),
        "key of another model": lambda g: g["players"][0].update(inter_axle_length=4),
        "Linear without B": lambda g: g["players"][0].update(model="Linear", A=[[0]]),
        "key of another kind": lambda g: g["players"][0]["costs"][0].update(polyline="lane"),
        "negative weight": lambda g: g["players"][0]["costs"][0].update(weight=-1),
        "eta0 above 1": lambda g: g.setdefault("solver", {}).update(eta0=2),
    }
    caught = 0
    for what, mutate in mutations.items():
        game = copy.deepcopy(base)
        mutate(game)
        if validator.is_valid(game):
            print(f"schema accepts an invalid scenario: {what}")
        else:
            caught += 1
    failures += len(mutations) - caught
    print(f"{valid + caught} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
