"""The workflow config as strictly as a scene: read without duplicate keys, checked against the schema, sized.

``epd plan`` and the Snakefile (``workflow/rules/common.smk``) share these checks, so a config is
refused by both with the same one line:

- :func:`read_config`: a config file through the scene's strict YAML loader (:func:`epd.scene.load_yaml`:
  a duplicate key, a nesting deeper than 64 levels or an alias bomb is refused, naming the file and line);
- :func:`check_config`: the JSON schema ``workflow/schemas/config.schema.yaml`` (the one Snakemake's
  ``validate`` applies), its first error as ``<key path>: <value> is not allowed; <what is>``;
- :func:`check_campaign_size`: the runs of a campaign (points x seeds) counted from its axes' lengths
  before anything is expanded, refused above ``max_runs`` (default :data:`MAX_RUNS`; a campaign sets its
  own ``max_runs:`` to go beyond on purpose), so a config of 10^6 points is refused within a second.
"""

from __future__ import annotations

import math
from functools import cache
from pathlib import Path

from ..errors import InputError, UserError

SCHEMA_FILE = Path(__file__).resolve().parents[2] / "schemas" / "config.schema.yaml"
#: runs (points x seeds) a campaign may expand to unless it states its own ``max_runs`` (the largest
#: shipped campaign has 150)
MAX_RUNS = 1000
MAX_CONFIG_BYTES = 1_000_000


def read_config(path) -> dict:
    """One workflow config file as a mapping (empty file: ``{}``); InputError naming the file otherwise."""
    from ..scene import load_yaml

    p = Path(path)
    if p.is_file() and p.stat().st_size > MAX_CONFIG_BYTES:
        raise InputError("configfile", str(p), f"a config file of at most {MAX_CONFIG_BYTES} bytes")
    text = p.read_text(encoding="utf-8")  # OSError / UnicodeDecodeError: the CLI names the file
    if "\0" in text:
        raise InputError("configfile", str(p), "a UTF-8 text YAML file (this one holds NUL bytes)")
    doc = load_yaml(text, str(p), field="configfile")
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise UserError(f"{p}: not a workflow config (a mapping with `campaigns: {{name: ...}}`)")
    return doc


@cache
def _schema() -> dict:
    import yaml

    return yaml.safe_load(SCHEMA_FILE.read_text())


def _path(parts) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "config"


# JSON-Schema keywords whose failure reads as a bound on the value ("{}" is the schema's number or pattern)
_BOUND_WORDS = {"minimum": ">= {}", "maximum": "<= {}", "minItems": "at least {} item(s)",
                "maxItems": "at most {} item(s)", "minProperties": "at least {} key(s)",
                "maxProperties": "at most {} key(s)", "pattern": "a string matching {}"}


def _allowed(err) -> str:
    """What the schema allows where ``err`` failed, in the words of epd's other errors."""
    v, arg, schema = err.validator, err.validator_value, err.schema
    if v in _BOUND_WORDS:
        text = _BOUND_WORDS[v].format(arg)
    elif v == "type":
        text = f"of type {arg if isinstance(arg, str) else ' or '.join(arg)}"
    elif v == "enum":
        text = "one of " + ", ".join(map(str, arg))
    elif v == "additionalProperties":
        known = sorted(schema.get("properties") or {})
        text = "known keys only" + (f" ({', '.join(known)})" if known else "")
    elif v == "required":
        text = err.message.replace("'", "")
    else:
        text = err.message
    desc = schema.get("description")
    return f"{text} ({desc})" if isinstance(desc, str) and len(desc) < 120 else text


def _error(errors):
    """The error to report: the deepest one, following the branch of a oneOf that fails deepest."""
    from jsonschema.exceptions import best_match, relevance

    err = best_match(errors, key=relevance)
    while err is not None and err.context:
        # `oneOf: [{type: null}, X]` (an optional key): the value was meant for X, not for null
        meant = [e for e in err.context if not (e.validator == "type" and e.validator_value == "null")]
        err = best_match(meant or err.context, key=relevance)
    return err


def check_config(config: dict, part: str | None = None) -> None:
    """Raise one InputError for the first schema error of ``config`` (``part="campaigns"``: only its
    campaigns, for a file that holds just those; the Snakefile checks the merged config)."""
    import jsonschema

    schema = _schema()
    if part == "campaigns":
        schema = {"$defs": schema["$defs"], **schema["properties"]["campaigns"]}
        config = config.get("campaigns") or {}
    validator = jsonschema.Draft202012Validator(schema)
    err = _error(validator.iter_errors(config))
    if err is None:
        return
    where = (["campaigns"] if part == "campaigns" else []) + list(err.absolute_path)
    value = err.instance
    if err.validator == "additionalProperties" and isinstance(value, dict):
        extra = [k for k in value if k not in (err.schema.get("properties") or {})]
        where, value = [*where, extra[0]] if extra else where, extra[0] if extra else value
    raise InputError(_path(where), value, _allowed(err))


def _axis_length(spec) -> int | None:
    if isinstance(spec, list):
        return len(spec)
    if isinstance(spec, dict) and isinstance(spec.get("values"), list):
        return len(spec["values"])
    if isinstance(spec, dict) and isinstance(spec.get("num"), int) and not isinstance(spec["num"], bool):
        return spec["num"]
    return None  # not an axis: load_campaign says why


def check_campaign_size(name: str, spec: dict) -> int:
    """The runs of a campaign (points x seeds) from its axes' lengths, nothing expanded; InputError
    above its ``max_runs`` (default :data:`MAX_RUNS`)."""
    limit = spec.get("max_runs", MAX_RUNS)
    if isinstance(limit, bool) or not isinstance(limit, int) or limit < 1:
        raise InputError("max_runs", limit, "an integer >= 1 (runs: points x seeds)")
    seeds = spec.get("seeds")
    n_seeds = len(seeds) if isinstance(seeds, list) else 1
    axes = spec.get("axes")
    if isinstance(axes, dict):
        lengths = [n for n in map(_axis_length, axes.values()) if n is not None]
        points = math.prod(lengths)
        sizes = " x ".join(map(str, lengths))
    elif isinstance(spec.get("points"), list):
        points, sizes = len(spec["points"]), f"{len(spec['points'])}"
    else:
        return 0
    runs = points * n_seeds
    if runs > limit:
        raise InputError("axes" if isinstance(axes, dict) else "points",
                         f"{sizes} points x {n_seeds} seeds = {runs} runs",
                         f"at most max_runs = {limit} runs (default {MAX_RUNS}; set max_runs in the campaign "
                         "to run more on purpose)")
    return runs
