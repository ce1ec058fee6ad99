"""The estimator conventions shared by ``segment`` and ``identify`` (scikit-learn's, as
ruptures states them: "all the parameters that can be set ... in their ``__init__`` as
explicit keyword arguments").

``ParamsMixin`` derives ``get_params``/``set_params`` from the ``__init__`` signature, so a
parameter is declared once (the signature) and stored once (``self.name = name``); nothing
retypes the list. ``ParameterError`` is how library code says which *parameter* (an
``__init__`` or ``fit`` argument, by its Python name) is wrong; the CLI maps the name to its
flag (``t_from`` -> ``--from``), so the library never speaks of flags.
"""

from __future__ import annotations

import inspect
from typing import Any, Self

from uuvgen.errors import UsageError


class ParamsMixin:
    """``get_params``/``set_params`` from the keyword parameters of ``__init__``."""

    @classmethod
    def _param_names(cls) -> list[str]:
        sig = inspect.signature(cls.__init__)
        return [p.name for p in sig.parameters.values()
                if p.name != "self" and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)]

    def get_params(self) -> dict[str, Any]:
        """parameter -> value, as given to (or defaulted by) ``__init__``."""
        return {name: getattr(self, name) for name in self._param_names()}

    def set_params(self, **params: Any) -> Self:
        """Set parameters by name; returns self. Unknown names are a ``ParameterError``."""
        names = set(self._param_names())
        for name, value in params.items():
            if name not in names:
                raise ParameterError(name, f"not a parameter of {type(self).__name__} "
                                     f"(expected one of {', '.join(sorted(names))})")
            setattr(self, name, value)
        return self


class ParameterError(UsageError):
    """A bad value of the named parameter(s): ``str()`` is ``"t_from: <detail>"``."""

    def __init__(self, parameter: str | tuple[str, ...], detail: str):
        self.parameters = (parameter,) if isinstance(parameter, str) else tuple(parameter)
        self.detail = detail
        super().__init__(f"{'/'.join(self.parameters)}: {detail}")

    def renamed(self, names: dict[str, str]) -> UsageError:
        """The same error with the parameters renamed (e.g. to CLI flags)."""
        return UsageError(f"{'/'.join(names.get(p, p) for p in self.parameters)}: {self.detail}")
