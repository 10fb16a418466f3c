"""The first JSON-schema violation of a document, as a message that names the key path."""

from __future__ import annotations


def first_schema_error(schema: dict, data) -> str | None:
    """``'path.to.key: message'`` for the first violation (in key order), or None."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    if not errors:
        return None
    # "not valid under any of the given schemas" (oneOf, anyOf) names no index: descend to the
    # alternative that fits best (for a list of radii, the item that is not > 0)
    err = jsonschema.exceptions.best_match([errors[0]])
    path = ".".join(str(p) for p in err.absolute_path) or "(top level)"
    message = f"{path}: {err.message}"
    if err.validator == "additionalProperties":
        from wallfriction.settings import RETIRED_NOTE, RETIRED_OPTIONS

        retired = [k for k in [*RETIRED_OPTIONS, "anderson_every"] if f"'{k}'" in err.message]
        if retired:
            message += f" ({', '.join(retired)}: {RETIRED_NOTE})"
    return message


def yaml_error(path, err) -> str:
    """``'PATH: not valid YAML at line L, column C: problem'`` for a yaml.YAMLError."""
    mark = getattr(err, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    problem = getattr(err, "problem", None) or str(err).splitlines()[0]
    return f"{path}: not valid YAML{where}: {problem}"


def first_nonfinite(data, path=()) -> str | None:
    """``'path.to.key: nan is not a finite number'`` for the first NaN or infinity in a nested
    document, or None. JSON Schema cannot say it: every comparison with NaN is false, so
    ``minimum`` and ``maximum`` let NaN through (and YAML reads .nan and .inf)."""
    import math

    if isinstance(data, float) and not math.isfinite(data):
        return f"{'.'.join(str(p) for p in path) or '(top level)'}: {data} is not a finite number"
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for k, v in items:
        message = first_nonfinite(v, path + (k,))
        if message:
            return message
    return None
