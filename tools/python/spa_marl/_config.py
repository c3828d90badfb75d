"""The experiment document, the same one spa-cli reads (sections env, apf, boids, olfati_saber,
eval, learner, train).

Keys are checked here so that an unknown one raises KeyError naming it; values are checked by
the C++ validate() of each section, which raises ValueError naming the field, the value and what
was expected.
"""

import json
import math
import os

from . import _core

_DEFAULTS = json.loads(_core.defaults_json())
_SECTIONS = tuple(_DEFAULTS)  # apf, boids, env, eval, learner, olfati_saber, train


def defaults():
    """Every section and field with its default (what `spa-cli config --print-defaults` prints)."""
    return json.loads(json.dumps(_DEFAULTS))


def _read(config):
    if config is None:
        return {}
    if isinstance(config, _core.Config):
        return json.loads(config.json())
    if isinstance(config, (str, os.PathLike)):
        path = os.fspath(config)
        try:
            with open(path, encoding="utf-8") as f:
                doc = json.load(f)
        except OSError as e:
            raise ValueError(f"config file '{path}': {e.strerror}") from None
        except json.JSONDecodeError as e:
            raise ValueError(f"config file '{path}' is not valid JSON: {e}") from None
        if not isinstance(doc, dict):
            raise ValueError(f"config file '{path}': expected a JSON object with sections {', '.join(_SECTIONS)}")
        return doc
    if isinstance(config, dict):
        return json.loads(json.dumps(config))
    raise TypeError(f"config: expected None, a dict, a JSON file path or a Config, got {type(config).__name__}")


def _check_keys(doc):
    for section, fields in doc.items():
        if section not in _DEFAULTS:
            raise KeyError(f"unknown config section '{section}': expected one of {', '.join(_SECTIONS)}")
        if not isinstance(fields, dict):
            raise ValueError(f"invalid {section} = {json.dumps(fields)}: expected an object of fields")
        for key in fields:
            if key not in _DEFAULTS[section]:
                raise KeyError(f"unknown config key '{section}.{key}' (see spa_marl.defaults()['{section}'])")


def _qualify(key):
    """`num_obstacles` -> ('env', 'num_obstacles'); 'eval.episodes' stays as written."""
    if "." in key:
        section, _, field = key.partition(".")
        return section, field
    owners = [s for s in _SECTIONS if key in _DEFAULTS[s]]
    if not owners:
        raise KeyError(f"unknown config key '{key}': not a field of any section ({', '.join(_SECTIONS)})")
    if len(owners) > 1:
        spelled = " or ".join(f"'{s}.{key}'" for s in owners)
        raise KeyError(f"config key '{key}' is ambiguous: pass {spelled} as **{{'{owners[0]}.{key}': ...}}")
    return owners[0], key


def make_config(config=None, preset=None, base=None, **overrides):
    """A validated config: `base` (a Config; default: the defaults), then the preset, then
    `config` (a dict, a JSON file path or a Config; only the keys it has), then each override.
    An override is a field name (`num_obstacles=5`, looked up in the section that has it) or a
    dotted key (`**{"eval.episodes": 100}`)."""
    doc = _read(config)
    _check_keys(doc)
    for key, value in overrides.items():
        section, field = _qualify(key)
        _check_keys({section: {field: None}})
        doc.setdefault(section, {})[field] = value
    for section, fields in doc.items():
        for key, value in fields.items():
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"invalid {section}.{key} = {value}: expected a finite number")
    if preset is not None and preset not in _core.preset_names():
        raise ValueError(f"invalid preset = {preset!r}: expected one of {', '.join(_core.preset_names())}")
    # NumPy scalars are welcome as values
    text = json.dumps(doc, default=lambda v: v.item() if hasattr(v, "item") else str(v))
    return _core.Config(text, preset or "", base)


def config_dict(config):
    """The whole document of a Config as a dict."""
    return json.loads(config.json())
