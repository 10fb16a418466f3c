"""The config reference (docs/config.md), generated from the config schemas.

The schemas (schemas/config.schema.yaml for config.yaml, the pipeline's, with the solver and
simulate options filled in from settings.py by workflow.config_schema; schemas/studies.schema.yaml
for studies.yaml, by studies/plan.studies_schema) are the one place where every key, its type,
default, range and meaning are declared; this page is printed from them, so it cannot drift:
``python -m wallfriction config-reference -o docs/config.md`` rewrites it, and a test compares.
"""

from __future__ import annotations

HEADER = """# config.yaml and studies.yaml, key by key

Generated from the config schemas (`python -m wallfriction config-reference -o docs/config.md`;
src/wallfriction/schemas/, with the solver and simulate options from settings.py); do not edit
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
        collapsed = bool(overrides) and set(child.get("properties", {})) == overrides
        out.append((key, _OVERRIDES if collapsed else _type(child), _default(child), _range(child),
                    _text(child.get("description", ""))))
        if not collapsed:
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


def setting_keys(config_schema: dict) -> frozenset:
    """The settings a case or a study may set for itself: the pipeline schema's cases[].settings."""
    return frozenset(config_schema["properties"]["cases"]["items"]["properties"]["settings"]["properties"])


def markdown(config_schema: dict, studies_schema: dict) -> str:
    """The page: config.yaml's keys (the pipeline's schema), then studies.yaml's."""
    overrides = setting_keys(config_schema)
    lines = [HEADER]
    for title, schema in (("config.yaml: the paper pipeline", config_schema),
                          ("studies.yaml: the numerical studies (`--config studies=true`)", studies_schema)):
        lines += [f"## {title}", "", _text(schema.get("description", "")), "",
                  "| key | type | default | range | meaning |", "|---|---|---|---|---|"]
        lines += [f"| `{key}` | {kind} | {default} | {bounds} | {text} |"
                  for key, kind, default, bounds, text in rows(schema, overrides=overrides)]
        lines.append("")
    return "\n".join(lines)
