"""Config values from strings and YAML scalars: `--set key=value` parsing, conversion to each key's type, and the
nesting of dotted keys into the config dataclasses (qdp.config `make_config` uses them).
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import fields

from qdp.errors import ConfigError


def parse_sets(pairs: list[str]) -> dict[str, str]:
    """Turn ``["advice.queue_prefill=10", ...]`` into a dict, naming a malformed item."""
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ConfigError(f"--set expects key=value, got '{pair}'")
        if key.strip() in out:
            raise ConfigError(f"--set gives '{key.strip()}' twice ({out[key.strip()]} and {value.strip()}); "
                              "give it once")
        out[key.strip()] = value.strip()
    return out


def field_types(cls) -> dict[str, object]:
    """Each field of a config dataclass and its resolved type."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in fields(cls)}


def coerce(key: str, value, tp):
    """Convert `value` (a string from the command line or a YAML scalar) to type `tp`."""
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)) and type(None) in args:
        if value is None or (isinstance(value, str) and value.lower() in ("none", "null")):
            return None
        (tp,) = [a for a in args if a is not type(None)]
    if origin is tuple:
        items = value.split(",") if isinstance(value, str) else list(value)
        return tuple(coerce(key, v, args[0]) for v in items)
    try:
        if tp is bool:
            if isinstance(value, bool):
                return value
            if str(value).lower() in ("true", "1", "yes"):
                return True
            if str(value).lower() in ("false", "0", "no"):
                return False
            raise ValueError
        if tp is int:
            if isinstance(value, bool) or (isinstance(value, float) and not value.is_integer()):
                raise ValueError
            if isinstance(value, str) and "e" in value.lower():  # 1e6, 4.7e1: exact integers in scientific notation
                number = float(value)
                if not number.is_integer():
                    raise ValueError
                return int(number)
            return int(value)
        if tp is float:
            if isinstance(value, bool):
                raise ValueError
            return float(value)
        if tp is str:
            if not isinstance(value, str):
                raise ValueError
            return value
    except (TypeError, ValueError, OverflowError):  # OverflowError: int('inf'), int(1e400)
        raise ConfigError(f"config key '{key}' expects {tp.__name__}, got {value!r}") from None
    raise ConfigError(f"config key '{key}' has an unsupported type {tp}")


def nest(flat: dict[str, object]) -> dict[str, object]:
    nested: dict[str, dict] = {}
    for key, value in flat.items():
        head, _, rest = key.partition(".")
        if rest:
            nested.setdefault(head, {})[rest] = value
        else:
            nested[head] = value
    return nested


def build(cls, values: dict[str, object]):
    kwargs = {}
    for name, tp in field_types(cls).items():
        if name in values:
            kwargs[name] = build(tp, values[name]) if dataclasses.is_dataclass(tp) else values[name]
    return cls(**kwargs)


def flat_values(config, prefix: str = "") -> dict[str, object]:
    """Every dotted key of a config (dataclass instance) with its value."""
    out: dict[str, object] = {}
    for f in fields(config):
        value = getattr(config, f.name)
        out |= flat_values(value, f"{prefix}{f.name}.") if dataclasses.is_dataclass(value) \
            else {prefix + f.name: value}
    return out
