"""The config reference (docs/config.md), generated from the config schema.

The schema (schemas/config.schema.yaml, with the solver and simulate options filled in from
settings.py by workflow.config_schema) is the one place where every key, its type, default,
range and meaning are declared; this page is printed from it, so it cannot drift:
``python -m wallfriction config-reference -o docs/config.md`` rewrites it, and a test compares.
"""

from __future__ import annotations

HEADER = """# config.yaml, key by key

Generated from the config schema (`python -m wallfriction config-reference -o docs/config.md`;
schemas/config.schema.yaml, with the solver and simulate options from settings.py); do not edit
by hand. Lengths in d, times in sqrt(d/g). A key without a default must be given. `cases[]` is
a list of such entries; `NAME` stands for any name.
"""

# the row of an object of settings over the simulate and solver sections
_OVERRIDES = "object: any setting of `simulate` and `solver`, no defaults (theirs apply)"
_BOUNDS = (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="), ("exclusiveMaximum", "<"))


def _type(node: dict) -> str:
    kind = node.get("type", "")
    kind = " or ".join(kind) if isinstance(kind, list) else kind
    if "enum" in node:
        kind = " / ".join(f"`{v}`" for v in node["enum"])
    return kind


def _range(node: dict) -> str:
    parts = [f"{sign} {node[key]:g}" for key, sign in _BOUNDS if key in node]
    if "minItems" in node:
        parts.append(f"at least {node['minItems']} item(s)")
    return ", ".join(parts)


def _text(value) -> str:
    return " ".join(str(value).split()).replace("|", "\\|")


def _default(node: dict) -> str:
    if "default" not in node:
        return ""
    value = node["default"]
    return "`null`" if value is None else f"`{str(value).lower() if isinstance(value, bool) else value}`"


def rows(node: dict, path: str = "", overrides: frozenset = frozenset()) -> list[tuple[str, ...]]:
    """(key path, type, default, range, description) for every key under ``node``, depth first
    in the schema's order; an object's own row comes before its keys'. An object whose keys are
    ``overrides`` (every simulate and solver key: a case's or a study's own settings) gets one
    row that says so, not a copy of those sections."""
    out = []
    for name, child in node.get("properties", {}).items():
        key = f"{path}.{name}" if path else name
        kind = _type(child)
        if overrides and set(child.get("properties", {})) == overrides:
            out.append((key, _OVERRIDES, _default(child), _range(child),
                        _text(child.get("description", ""))))
            continue
        out.append((key, kind, _default(child), _range(child), _text(child.get("description", ""))))
        out += _children(child, key, overrides)
    return out


def _children(child: dict, key: str, overrides: frozenset) -> list:
    if child.get("properties"):
        return rows(child, key, overrides)
    for sub, suffix in ((child.get("items"), "[]"), (child.get("additionalProperties"), ".NAME")):
        if isinstance(sub, dict) and sub.get("properties"):
            if overrides and set(sub["properties"]) == overrides:
                return [(f"{key}{suffix}", _OVERRIDES, "", "", "")]
            return rows(sub, f"{key}{suffix}", overrides)
    return []


def reference_rows(schema: dict) -> list[tuple[str, ...]]:
    """The page's rows: :func:`rows` with the settings a case or a study may set for itself
    (workflow.config_schema's overrides) given one row each time."""
    overrides = frozenset(schema["properties"]["cases"]["items"]["properties"]["settings"]["properties"])
    return rows(schema, overrides=overrides)


def markdown(schema: dict) -> str:
    lines = [HEADER, f"{_text(schema.get('description', ''))}", "",
             "| key | type | default | range | meaning |", "|---|---|---|---|---|"]
    for key, kind, default, bounds, text in reference_rows(schema):
        lines.append(f"| `{key}` | {kind} | {default} | {bounds} | {text} |")
    return "\n".join(lines) + "\n"
