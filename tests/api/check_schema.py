#!/usr/bin/env python3
"""Validates the bundled examples against the bundled JSON Schemas (python3-jsonschema).

usage: check_schema.py API_DIR      (API_DIR = the repository's api/ directory)

* every valid example (api/examples/*.json) must validate;
* every invalid example (api/examples/invalid/NAME.json) must fail the schema when one of its
  expected errors (NAME.expect.json) has "in_schema": true -- with a schema error at that
  error's pointer -- and must pass it otherwise (its errors are beyond what a JSON Schema
  can say: cross-references, relations between fields, the job's sweep limits). Text that is
  not strict JSON counts as failing.

Exits 77 (a skip for CTest) when the jsonschema module is missing.
"""
import json
import pathlib
import sys

try:
    import jsonschema
except ImportError:
    print("SKIP: the Python module jsonschema is missing "
          "(Debian: apt-get install -y python3-jsonschema)")
    sys.exit(77)


def strict_load(text):
    """json.loads without the NaN/Infinity extensions (1e999 still becomes inf, as in C)."""
    def reject(constant):
        raise ValueError(f"{constant} is not JSON")
    return json.loads(text, parse_constant=reject)


def pointer(path):
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in path)


def error_pointers(error):
    """Where a schema error is, as JSON Pointers: additionalProperties and required report at
    the object, so name the offending or missing property itself (as the C++ parser does)."""
    at = pointer(error.absolute_path)
    if error.validator == "additionalProperties" and isinstance(error.instance, dict):
        known = error.schema.get("properties", {})
        return [f"{at}/{key}" for key in error.instance if key not in known]
    if error.validator == "required" and isinstance(error.instance, dict):
        return [f"{at}/{key}" for key in error.validator_value if key not in error.instance]
    if error.validator == "uniqueItems" and isinstance(error.instance, list):
        seen, dups = [], []
        for i, item in enumerate(error.instance):
            if item in seen:
                dups.append(f"{at}/{i}")
            seen.append(item)
        return dups or [at]
    return [at]


def is_job(doc):
    return isinstance(doc, dict) and "scene" in doc


def main(api_dir):
    api_dir = pathlib.Path(api_dir)
    validators = {}
    for kind in ("scene", "job"):
        schema = json.loads((api_dir / "schema" / f"{kind}.schema.json").read_text())
        jsonschema.Draft202012Validator.check_schema(schema)
        validators[kind] = jsonschema.Draft202012Validator(schema)
    failures = []
    checked = 0

    for path in sorted((api_dir / "examples").glob("*.json")):
        doc = strict_load(path.read_text())
        validator = validators["job" if is_job(doc) else "scene"]
        for error in validator.iter_errors(doc):
            failures.append(f"{path.name}: {pointer(error.absolute_path)}: {error.message}")
        checked += 1

    for path in sorted((api_dir / "examples" / "invalid").glob("*.json")):
        if path.name.endswith(".expect.json"):
            continue
        expected = json.loads(path.with_name(path.stem + ".expect.json").read_text())
        if isinstance(expected, dict):
            expected = [expected]
        in_schema = [e["pointer"] for e in expected if e["in_schema"]]
        checked += 1
        try:
            doc = strict_load(path.read_text())
        except ValueError as e:
            if not in_schema:
                failures.append(f"invalid/{path.name}: not JSON ({e}) but no error is in_schema")
            continue
        validator = validators["job" if is_job(doc) else "scene"]
        paths = [p for error in validator.iter_errors(doc) for p in error_pointers(error)]
        if not in_schema:
            if paths:
                failures.append(f"invalid/{path.name}: no error is in_schema, yet the schema "
                                f"rejects it at {paths}")
            continue
        for p in in_schema:
            if p not in paths:
                failures.append(f"invalid/{path.name}: the schema does not reject {p} "
                                f"(schema errors at {paths})")

    for failure in failures:
        print("FAIL:", failure)
    print(f"{checked} examples checked, {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
