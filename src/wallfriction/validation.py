"""The first JSON-schema violation of a document, as a message that names the key path."""

from __future__ import annotations


def first_schema_error(schema: dict, data) -> str | None:
    """``'path.to.key: message'`` for the first violation (in key order), or None."""
    import jsonschema

    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    if not errors:
        return None
    err = errors[0]
    path = ".".join(str(p) for p in err.absolute_path) or "(top level)"
    return f"{path}: {err.message}"
