"""Plugins (``package.module:attr``): arbitrary Python code, loaded and called behind one error line.

A plugin runs with the user's rights inside lts2smv. Whatever it does wrong (an import error, a
syntax error, an exception, ``sys.exit``, a bad return value) becomes one InputError naming the
plugin; only SIGINT / SIGTERM pass through.
"""
from __future__ import annotations

import importlib
import re
from typing import Any, Callable

from lts2smv.errors import InputError, Lts2SmvError

_SPEC = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def _describe(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return f"{type(err).__name__}: {text[:160]}" if text else type(err).__name__


def load_plugin(spec: str, option: str = "--policy") -> Callable:
    """The callable named by ``package.module:attr`` (attr may be dotted: ``Class.method``)."""
    where = f"{option} {spec!r}"
    if not _SPEC.fullmatch(spec):
        raise InputError(f"{where}: not of the form package.module:function; give a module path and a name")
    module_name, _, attr = spec.partition(":")
    try:
        obj: Any = importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        raise InputError(f"{where}: cannot import module {module_name!r} ({_describe(err)}); check PYTHONPATH") from None
    except SystemExit as err:
        raise InputError(f"{where}: importing module {module_name!r} called sys.exit({err.code!r}); remove it from the module's top level") from None
    except Exception as err:  # noqa: BLE001 - plugin code may raise anything
        raise InputError(f"{where}: importing module {module_name!r} failed ({_describe(err)}); fix the plugin module") from None
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise InputError(f"{where}: module {module_name!r} has no attribute {attr!r}; check the name after ':'") from None
        except Exception as err:  # noqa: BLE001 - a property or __getattr__ of the plugin
            raise InputError(f"{where}: reading {attr!r} failed ({_describe(err)}); fix the plugin module") from None
    if not callable(obj):
        raise InputError(f"{where}: {attr!r} is a {type(obj).__name__}, not a function; name a function")
    return obj


def call_plugin(func: Callable, spec: str, *args: Any, option: str = "--policy", check: Callable[[Any], Any] | None = None, **kwargs: Any) -> Any:
    """``func(*args, **kwargs)``, then ``check(result)`` (a ValueError there means a bad return value)."""
    where = f"{option} {spec!r}"
    try:
        result = func(*args, **kwargs)
    except Lts2SmvError as err:
        raise InputError(f"{where}: the plugin raised {_describe(err)}; fix the plugin") from None
    except SystemExit as err:
        raise InputError(f"{where}: the plugin called sys.exit({err.code!r}); a plugin must return, not exit") from None
    except Exception as err:  # noqa: BLE001 - plugin code may raise anything
        raise InputError(f"{where}: the plugin raised {_describe(err)}; fix the plugin") from None
    if check is None:
        return result
    try:
        return check(result)
    except (ValueError, TypeError) as err:
        raise InputError(f"{where}: the plugin returned {_preview(result)}: {err}") from None


def _preview(value: Any) -> str:
    try:
        text = repr(value)
    except Exception:  # noqa: BLE001 - a plugin's object with a broken __repr__
        text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= 60 else text[:57] + "..."
