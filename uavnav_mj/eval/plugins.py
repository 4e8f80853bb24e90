"""Your own filter as a benchmark method: ``--filter module:factory`` on the command line,
``benchmark(filter=factory)`` from Python.

A factory is any callable ``factory() -> VelocityFilter`` (:class:`uavnav_mj.task.filters.VelocityFilter`),
or its import spec ``"module:factory"``, which each worker process imports again (so a spec needs
nothing picklable).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from typing import Any

from uavnav_mj.policies.methods import Method, method_names
from uavnav_mj.task.filters import VelocityFilter


def resolve_factory(spec: str) -> Callable[[], Any]:
    """The callable named by ``"module:attribute"`` (the attribute may be dotted, ``mod:Class.make``).
    Raises ``ValueError`` in one line: a malformed spec, a module that is not found or fails to
    import, a missing attribute, or one that is not callable."""
    if not isinstance(spec, str) or spec.count(":") != 1 or not all(spec.split(":")):
        raise ValueError(f"{spec!r} is not MODULE:FACTORY (e.g. mypkg.filters:make_filter)")
    module_name, attr = spec.split(":")
    try:
        obj: Any = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and (module_name == exc.name or module_name.startswith(exc.name + ".")):
            raise ValueError(f"module {module_name!r} not found (not installed, not in the working directory "
                             "and not on PYTHONPATH)") from None
        raise ValueError(f"importing {module_name!r} failed: {type(exc).__name__}: {exc}") from None
    except Exception as exc:
        raise ValueError(f"importing {module_name!r} failed: {type(exc).__name__}: {exc}") from None
    path = module_name
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ValueError(f"{path!r} has no attribute {part!r}")
        obj, path = getattr(obj, part), f"{path}.{part}"
    if not callable(obj):
        raise ValueError(f"{path} is a {type(obj).__name__}, not callable; expected a factory: "
                         "factory() -> VelocityFilter")
    return obj


class UserFilterFactory:
    """A method's ``factory(solver)`` made of a user's ``factory() -> VelocityFilter``: the callable
    itself or its import spec ``"module:factory"`` (imported again in each worker process, so a
    spec needs nothing picklable). The solver is ignored. A factory that raises, or returns
    something without ``reset()`` and ``__call__``, raises ``ValueError`` in one line."""

    def __init__(self, factory: str | Callable[[], Any]) -> None:
        if isinstance(factory, str):
            self.spec: str | None = factory
            self._factory: Callable[[], Any] | None = resolve_factory(factory)
        elif callable(factory):
            self.spec, self._factory = None, factory
        else:
            raise ValueError(f"filter factory {factory!r} is neither callable nor a MODULE:FACTORY string")

    @property
    def label(self) -> str:
        if self.spec is not None:
            return self.spec
        f = self._factory
        return f"{getattr(f, '__module__', '?')}:{getattr(f, '__qualname__', type(f).__name__)}"

    def __getstate__(self) -> dict[str, Any]:
        return {"spec": self.spec, "_factory": None if self.spec is not None else self._factory}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.spec, self._factory = state["spec"], state["_factory"]

    def __call__(self, solver: str = "daqp") -> VelocityFilter:
        if self._factory is None:
            self._factory = resolve_factory(self.spec)
        try:
            filt = self._factory()
        except Exception as exc:
            raise ValueError(f"factory() raised {type(exc).__name__}: {exc}") from None
        if not isinstance(filt, VelocityFilter):
            raise ValueError(f"factory() returned {type(filt).__name__}; expected a VelocityFilter: an object "
                             "with reset() and __call__(FilterInput) -> v* of shape (2,)")
        return filt


def filter_method(factory: str | Callable[[], Any], name: str | None = None, decision_hz: float = 10.0) -> Method:
    """The benchmark method of a user's filter: ``factory()`` (or the ``"module:factory"`` it names)
    filters the policy's v_des at ``decision_hz``. Its name is ``name`` or ``user:<module>:<factory>``.
    Not registered: pass it to :func:`evaluate` in ``methods`` (:func:`benchmark` does)."""
    fac = UserFilterFactory(factory)
    name = name or f"user:{fac.label}"
    if not name or any(c.isspace() for c in name):
        raise ValueError(f"filter name {name!r}: expected a non-empty name without whitespace")
    if name in method_names():
        raise ValueError(f"filter name {name!r} is a registered method's; choose another")
    if not (isinstance(decision_hz, (int, float)) and math.isfinite(decision_hz) and decision_hz > 0):
        raise ValueError(f"decision_hz={decision_hz!r} must be a finite number > 0")
    return Method(name, float(decision_hz), True, fac, f"user filter {fac.label}")


__all__ = ["UserFilterFactory", "filter_method", "resolve_factory"]
