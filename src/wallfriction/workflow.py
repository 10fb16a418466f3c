"""Pure-Python helpers shared by the Snakefile and the command line: case ids, config checks.

Nothing heavy is imported here (no numpy, numba or xarray), so that parsing the Snakefile and
dry runs stay fast.
"""

from __future__ import annotations

import json
from importlib import resources


def fmt(x: float) -> str:
    """Shortest readable decimal for a config value: 0.1 -> '0.1', 10.0 -> '10' (never a float
    repr such as 0.30000000000000004)."""
    return f"{float(x):.6g}"


def case_id(V: float, M: float, mu_pw: float) -> str:
    """Readable case id, e.g. 'V1_M0.2_mu0.3'."""
    return f"V{fmt(V)}_M{fmt(M)}_mu{fmt(mu_pw)}"


def cases(config: dict) -> dict:
    """Case id -> {V, M, mu_pw} for every configured case, in config order."""
    out = {}
    for c in config["cases"]:
        cid = case_id(c["V"], c["M"], c["mu_pw"])
        if cid in out:
            raise ValueError(f"case {cid} is configured twice")
        out[cid] = {"V": float(c["V"]), "M": float(c["M"]), "mu_pw": float(c["mu_pw"])}
    return out


def config_schema() -> dict:
    import yaml

    text = resources.files("wallfriction").joinpath("schemas/config.schema.yaml").read_text()
    return yaml.safe_load(text)


def validate_config(config: dict) -> None:
    """Raise ValueError naming the key path of the first problem."""
    from wallfriction.validation import first_schema_error

    message = first_schema_error(config_schema(), config)
    if message:
        raise ValueError(f"config: {message}")
    cases(config)


def matching_cases(config: dict, **values) -> list[str]:
    """Ids of the configured cases whose V, M (and mu_pw) equal the given values."""
    out = []
    for cid, c in cases(config).items():
        if all(abs(c[k] - float(v)) < 1e-12 for k, v in values.items()):
            out.append(cid)
    return out


def figure_cases(config: dict, number: int) -> list[str]:
    """The cases a figure shows: 1 and 2 the velocity group (all its mu_pw), 3 the PDF cases,
    4 and 5 every case."""
    fig = config.get("figures", {})
    if number in (1, 2):
        return matching_cases(config, **fig.get("velocity_group", {"V": 10, "M": 0.2}))
    if number == 3:
        picked = []
        for c in fig.get("pdf_cases", [{"V": 1, "M": 0.2, "mu_pw": 0.1}, {"V": 1, "M": 0.2, "mu_pw": 0.3}]):
            picked += matching_cases(config, **c)
        return picked
    return list(cases(config))


def case_spec(config: dict, cid: str) -> dict:
    """Everything the simulate step of one case reads (the config slice passed to the rule)."""
    c = cases(config)[cid]
    sim = config["simulate"]
    return {"case": cid, **c, "mu": config["grain_friction"], **sim, **config["solver"]}


def packing_spec(config: dict) -> dict:
    return {"n": config["n_grains"], "seed": config["seed"], "mu": config["grain_friction"],
            **config["preparation"]}


def as_json(d: dict) -> str:
    return json.dumps(d, sort_keys=True)
