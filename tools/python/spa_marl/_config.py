"""The experiment document, the same one spa-cli reads: env_name (the registry's env, flocking by
default), that env's sections (flocking's env, apf, boids, olfati_saber) and eval, learner, train.

Keys are checked here so that an unknown one raises KeyError naming it; values are checked by
the C++ validate() of each section, which raises ValueError naming the field, the value and what
was expected.
"""

import json
import math
import os

from . import _core

_ENV_DEFAULTS = {}


def env_names():
    """The registry's environments, in order ("flocking", "mpe-spread", ...)."""
    return list(_core.env_names())


def _defaults_of(env):
    if env not in _ENV_DEFAULTS:
        if env not in _core.env_names():
            raise ValueError(f"invalid env = {env!r}: expected one of {', '.join(_core.env_names())}")
        doc = json.loads(_core.defaults_json(env))
        doc.pop("env_name")
        _ENV_DEFAULTS[env] = doc
    return _ENV_DEFAULTS[env]


_DEFAULTS = _defaults_of("flocking")
_SECTIONS = tuple(_DEFAULTS)  # apf, boids, env, eval, learner, olfati_saber, train


def defaults(env="flocking"):
    """Every section and field of `env`'s experiment with its default (what `spa-cli config
    --print-defaults --env ENV` prints), env_name included."""
    doc = json.loads(json.dumps(_defaults_of(env)))
    doc["env_name"] = env
    return doc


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


def _other_env_with(env, key, section=None):
    """The other env whose defaults have `key` (in `section` where given), as the C++ side names
    it: "a field of env flocking", not "not a field of any section"."""
    for other in _core.env_names():
        if other == env:
            continue
        d = _defaults_of(other)
        if any(key in d[s] for s in d if section in (None, s)):
            return other
    return None


def _another_envs_field(name, env, owner):
    return KeyError(f"unknown config key '{name}' of env {env}: a field of env {owner} "
                    f"(spa_marl.defaults({owner!r}); the env is chosen with env={owner!r} or "
                    f"spa_marl.make_env({owner!r}), and this config's is {env})")


def _check_keys(doc, env="flocking"):
    defaults_ = _defaults_of(env)
    sections = tuple(defaults_)
    hint = "" if env == "flocking" else f", env={env!r}"
    for section, fields in doc.items():
        if section == "env_name":
            continue  # checked against the registry by the C++ side
        if section not in defaults_:
            owner = next((o for o in _core.env_names() if o != env and section in _defaults_of(o)), None)
            raise KeyError(f"unknown config section '{section}'{' of env ' + env if hint else ''}: "
                           f"expected one of {', '.join(sections)}" +
                           (f" ({section} is a section of env {owner})" if owner else ""))
        if not isinstance(fields, dict):
            raise ValueError(f"invalid {section} = {json.dumps(fields)}: expected an object of fields")
        for key in fields:
            if key not in defaults_[section]:
                owner = _other_env_with(env, key, section)
                if owner:
                    raise _another_envs_field(f"{section}.{key}", env, owner)
                raise KeyError(f"unknown config key '{section}.{key}' of env {env} "
                               f"(see spa_marl.defaults({env!r})['{section}'])" if hint else
                               f"unknown config key '{section}.{key}' (see spa_marl.defaults()['{section}'])")


def _qualify(key, env="flocking"):
    """`num_obstacles` -> ('env', 'num_obstacles'); 'eval.episodes' stays as written."""
    if "." in key:
        section, _, field = key.partition(".")
        return section, field
    defaults_ = _defaults_of(env)
    sections = tuple(defaults_)
    owners = [s for s in sections if key in defaults_[s]]
    if not owners:
        owner = _other_env_with(env, key)
        if owner:
            raise _another_envs_field(key, env, owner)
        raise KeyError(f"unknown config key '{key}': not a field of any section ({', '.join(sections)})")
    if len(owners) > 1:
        spelled = " or ".join(f"'{s}.{key}'" for s in owners)
        raise KeyError(f"config key '{key}' is ambiguous: pass {spelled} as **{{'{owners[0]}.{key}': ...}}")
    return owners[0], key


def make_config(config=None, preset=None, base=None, env=None, **overrides):
    """A validated config: `base` (a Config; default: the defaults of `env`, else of the env
    `config` names, else flocking's), then the preset, then `config` (a dict, a JSON file path or
    a Config; only the keys it has), then each override. An override is a field name
    (`num_obstacles=5`, looked up in the section that has it) or a dotted key
    (`**{"eval.episodes": 100}`)."""
    doc = _read(config)
    named = doc.get("env_name")
    if base is not None:
        base_env = json.loads(base.json()).get("env_name", "flocking")
        if env is not None and env != base_env:
            raise ValueError(f"invalid env = {env!r}: the base config's env is {base_env}")
        env = base_env
    if env is not None and named is not None and named != env:
        raise ValueError(f"invalid env = {env!r}: the config names env_name = {named!r}")
    env = env or named or "flocking"
    _defaults_of(env)
    doc["env_name"] = env
    _check_keys(doc, env)
    for key, value in overrides.items():
        section, field = _qualify(key, env)
        _check_keys({section: {field: None}}, env)
        doc.setdefault(section, {})[field] = value
    for section, fields in doc.items():
        if section == "env_name":
            continue
        for key, value in fields.items():
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"invalid {section}.{key} = {value}: expected a finite number")
    if preset is not None and preset not in _core.preset_names(env):
        raise ValueError(f"invalid preset = {preset!r}: expected one of {', '.join(_core.preset_names(env)) or 'none'}")
    # NumPy scalars are welcome as values
    text = json.dumps(doc, default=lambda v: v.item() if hasattr(v, "item") else str(v))
    return _core.Config(text, preset or "", base)


def config_dict(config):
    """The whole document of a Config as a dict."""
    return json.loads(config.json())
