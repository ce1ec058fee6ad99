"""The estimator conventions shared by ``segment`` and ``identify`` (scikit-learn's, as
ruptures states them: "all the parameters that can be set ... in their ``__init__`` as
explicit keyword arguments").

``ParamsMixin`` derives ``get_params``/``set_params`` from the ``__init__`` signature, so a
parameter is declared once (the signature) and stored once (``self.name = name``); nothing
retypes the list. A bad parameter value is a :class:`uuvgen.errors.ParameterError` naming
the parameter (re-exported here).
"""

from __future__ import annotations

import inspect
from typing import Any, Self

from uuvgen.errors import ParameterError

__all__ = ["ParamsMixin", "ParameterError"]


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
