"""Declared hyperparameters: one place per learner says name, type, range and default.

In the spirit of scikit-learn's ``_parameter_constraints``: every learner class has a
``parameters`` mapping ``name -> Param``. The same declaration is used

- by the learner, which stores its arguments unchanged and checks them (and derives what
  it computes from them) when it is built or reconfigured (:meth:`vip.base.Learner.set_params`);
- by the sweep configs (``sweep.schema``), which check a YAML value's type and range with
  :meth:`Param.coerce` and :meth:`Param.validate` before anything runs;
- by the resume key of a sweep point, which fills in the defaults (:func:`resolve`).

A ``Param`` only checks one value; constraints between values (VIP's ``N >= n_act``) are the
learner's ``check_params`` classmethod, raising :class:`ParamError` naming the value at fault.
"""

from __future__ import annotations

import numpy as np

from vip.checks import (
    check_bool,
    check_choice,
    check_positive,
    check_positive_int,
    check_positive_vector,
)


class ParamError(ValueError):
    """A bad hyperparameter value; ``name`` is the hyperparameter at fault."""

    def __init__(self, name: str, value, message: str):
        self.name, self.value = name, value
        super().__init__(message)


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
        value, (bool, np.bool_)
    )


def _numbers(name: str, value):
    """``value`` if it is a number or a non-empty list of numbers (Vector, Box, Start)."""
    values = value if isinstance(value, list) else [value]
    if not values or not all(_is_number(v) for v in values):
        raise ParamError(name, value, f"{name} must be a number or a list of numbers")
    return value


class Param:
    """One hyperparameter: its default, a one-line meaning and whether ``None`` is allowed.

    ``only_if=(name, value)``: the parameter has no effect unless hyperparameter ``name`` has
    that value (VIP's ``P_z`` is an I-projection option). ``window=True``: it is a number of
    stored samples, so all values at or above the number of episodes run alike.
    """

    kind = "any"

    def __init__(
        self, default, doc: str = "", *, none=False, only_if=None, window=False, added_later=False
    ):
        self.default, self.doc, self.none = default, doc, none or default is None
        self.only_if, self.window = only_if, window
        # declared after results were stored, with a None default that means the behaviour
        # before it: a sweep's resume key holds it only where it is set
        # (sweep.schema.full_hyper), so the stored points keep their keys
        self.added_later = added_later

    def coerce(self, name: str, value):
        """A value read from YAML, type-checked (and normalised: ``1`` -> ``1.0`` for a float)."""
        return value

    def validate(self, name: str, value, dims: dict | None = None):
        """The checked (derived) value; ``dims`` = ``context_dim``/``param_dim`` when known."""
        if value is None and self.none:
            return None
        try:
            return self._check(name, value, dims)
        except ParamError:
            raise
        except ValueError as exc:
            raise ParamError(name, value, str(exc)) from None

    def _check(self, name, value, dims):
        return value

    def describe(self) -> str:
        return f"{self.kind}, default {self.default!r}" + (f": {self.doc}" if self.doc else "")


class Int(Param):
    kind = "integer"

    def __init__(self, default, doc="", *, minimum: int = 1, **kw):
        super().__init__(default, doc, **kw)
        self.minimum = minimum

    def coerce(self, name, value):
        if value is None and self.none:
            return None
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParamError(name, value, f"{name} must be an integer")
        return value

    def _check(self, name, value, dims):
        return check_positive_int(name, value, minimum=self.minimum)

    def describe(self):
        return f"integer >= {self.minimum}, default {self.default!r}"


class Real(Param):
    """A positive number (``allow_zero``: or 0; ``allow_inf``: or +inf)."""

    kind = "number"

    def __init__(self, default, doc="", *, allow_zero=False, allow_inf=False, **kw):
        super().__init__(default, doc, **kw)
        self.allow_zero, self.allow_inf = allow_zero, allow_inf

    def coerce(self, name, value):
        if value is None and self.none:
            return None
        if not _is_number(value):
            raise ParamError(name, value, f"{name} must be a number")
        return float(value)

    def _check(self, name, value, dims):
        return check_positive(name, value, allow_zero=self.allow_zero, allow_inf=self.allow_inf)

    def describe(self):
        return f"number {'>=' if self.allow_zero else '>'} 0, default {self.default!r}"


class Bool(Param):
    kind = "bool"

    def coerce(self, name, value):
        if not isinstance(value, bool):
            raise ParamError(name, value, f"{name} must be true or false")
        return value

    def _check(self, name, value, dims):
        return check_bool(name, value)


class Choice(Param):
    kind = "choice"

    def __init__(self, default, choices, doc="", **kw):
        super().__init__(default, doc, **kw)
        self.choices = tuple(choices)

    def coerce(self, name, value):
        if value is None and self.none:
            return None
        if not isinstance(value, str):
            raise ParamError(name, value, f"{name} must be a string, one of {list(self.choices)}")
        return value

    def _check(self, name, value, dims):
        return check_choice(name, value, set(self.choices))

    def describe(self):
        return f"one of {list(self.choices)}, default {self.default!r}"


class Vector(Param):
    """A positive number or one per dimension of ``size`` (``"context_dim"``/``"param_dim"``)."""

    kind = "vector"

    def __init__(self, default, size: str, doc="", *, allow_inf=False, added_later=False):
        super().__init__(default, doc, added_later=added_later)
        self.size, self.allow_inf = size, allow_inf

    def coerce(self, name, value):
        return None if value is None and self.none else _numbers(name, value)

    def _check(self, name, value, dims):
        size = dims[self.size] if dims else np.size(value)
        return check_positive_vector(name, value, size, allow_inf=self.allow_inf)

    def describe(self):
        return f"positive number or one per {self.size}, default {self.default!r}"


class Box(Param):
    """``None`` or a bound per context dimension (a scalar is broadcast)."""

    kind = "box"

    def __init__(self, doc=""):
        super().__init__(None, doc, none=True)

    def coerce(self, name, value):
        return None if value is None else _numbers(name, value)

    def _check(self, name, value, dims):
        if dims is None:
            return value
        d = dims["context_dim"]
        if np.shape(value) not in ((d,), ()):
            raise ValueError(f"{name} must have {d} entries, got {value!r}")
        return np.broadcast_to(np.asarray(value, float), (d,))


class Start(Param):
    """``None`` or a point of the scaled parameter box ``[0, 1]^param_dim`` (a scalar is
    broadcast): where a learner's search starts (``mean0``)."""

    kind = "start"

    def __init__(self, doc=""):
        super().__init__(None, doc, none=True)

    def coerce(self, name, value):
        return None if value is None else _numbers(name, value)

    def _check(self, name, value, dims):
        self.coerce(name, value)
        x = np.asarray(value, dtype=float)
        if not np.all((x >= 0.0) & (x <= 1.0)):
            raise ValueError(f"{name} must lie in the parameter box [0, 1], got {value!r}")
        if dims is None:
            return value
        d = dims["param_dim"]
        if x.shape not in ((d,), ()):
            raise ValueError(f"{name} must have {d} entries (param_dim), got {x.size}")
        return np.broadcast_to(x, (d,)).copy()


class Features(Param):
    """Context features: ``"linear"``, ``"quadratic"`` or a callable (:mod:`vip.features`)."""

    kind = "features"

    def coerce(self, name, value):
        from vip.features import FEATURES

        if value not in FEATURES:
            raise ParamError(name, value, f"{name} must be one of {list(FEATURES)}")
        return value

    def _check(self, name, value, dims):
        from vip.features import check_features

        return check_features(value)


def resolve(parameters: dict[str, Param], hyper: dict) -> dict:
    """``hyper`` with every declared default filled in, in declaration order."""
    unknown(parameters, hyper)
    return {name: hyper.get(name, p.default) for name, p in parameters.items()}


def unknown(parameters: dict[str, Param], hyper: dict, owner: str = "learner") -> None:
    """Refuse names that are not declared, listing the ones that are."""
    for name in hyper:
        if name not in parameters:
            raise ParamError(
                name,
                hyper[name],
                f"{owner} has no hyperparameter {name!r}; it takes: "
                f"{', '.join(sorted(parameters)) or 'none'}",
            )


def validate_all(parameters: dict[str, Param], values: dict, dims: dict | None = None) -> dict:
    """Every declared value checked; the derived values by name."""
    return {name: p.validate(name, values[name], dims) for name, p in parameters.items()}


def effective(parameters: dict[str, Param], values: dict, max_samples: int) -> dict:
    """The values that can change a run of at most ``max_samples`` samples: parameters whose
    ``only_if`` fails are dropped, windows are capped at ``max_samples``."""
    out = {}
    for name, value in values.items():
        param = parameters.get(name)
        if param is not None and param.only_if is not None:
            other, wanted = param.only_if
            if values.get(other) != wanted:
                continue
        if param is not None and param.window and isinstance(value, int):
            value = min(value, max_samples)
        out[name] = value
    return out
