"""The model object: symbolic CasADi (SX) right-hand side with named states, inputs, parameters.

A :class:`Model` is built once by a factory (a model module's ``closed_loop()``, ...) and is then
immutable.  It exposes ``casadi.Function`` objects for the right-hand side ``f(x, u, p)`` and
its Jacobians; parameters are always passed explicitly, as in python-control's
``updfcn(t, x, u, params)``.  Every parameter carries its unit, default, admissible range
and the paper equation or table it comes from.
"""

from __future__ import annotations

import importlib.util
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping, cast

import casadi as ca
import numpy as np

from ..core import InputError, as_float, bad

KINDS = ("real", "int", "flag")
ROLES = ("case", "numerics")


@dataclass(frozen=True)
class Parameter:
    """One named model or problem parameter.

    Attributes
    ----------
    name : str
        ASCII paper symbol (``m1``, ``I1``, ``gamma``, ``k4``, ``sigma``, ...).
    default : float
        Default value (from the paper table cited in ``source``).
    unit : str
        SI unit, ``"-"`` for dimensionless.
    source : str
        Where the value and its meaning come from, e.g. ``"Author 2017, Table 1"``.
    description : str
        One line.
    lower, upper : float or None
        Admissible range; ``lower_strict``/``upper_strict`` make the bound exclusive.
    kind : {"real", "int", "flag"}
        ``"int"`` accepts whole numbers only (``40``, ``40.0``; not ``40.5``); ``"flag"``
        accepts 0 or 1 only.
    role : {"case", "numerics"}
        ``"case"``: an input of the case a paper computes (a mass, a gain, the simulated
        time); overriding it makes the checks against that paper's printed numbers not
        applicable.  ``"numerics"``: a discretisation or search setting (mesh size, search
        interval) that does not change the case, so paper checks still apply.
    """

    name: str
    default: float
    unit: str
    source: str
    description: str = ""
    lower: float | None = None
    upper: float | None = None
    lower_strict: bool = True
    upper_strict: bool = False
    kind: str = "real"
    role: str = "case"

    def __post_init__(self) -> None:
        if self.kind not in KINDS or self.role not in ROLES:
            raise ValueError(f"parameter {self.name}: kind {self.kind!r} / role "
                             f"{self.role!r} not in {KINDS} / {ROLES}")

    def expected(self) -> str:
        """Describe the admissible values (for error messages)."""
        parts = []
        if self.lower is not None:
            parts.append(("> " if self.lower_strict else ">= ") + f"{self.lower:g}")
        if self.upper is not None:
            parts.append(("< " if self.upper_strict else "<= ") + f"{self.upper:g}")
        rng = " and ".join(parts) if parts else "a finite number"
        what = {"real": rng, "int": f"an integer {rng}", "flag": "0 or 1"}[self.kind]
        unit = f" {self.unit}" if self.unit not in ("", "-") else ""
        return f"{what}{unit} ({self.description}; {self.source})"

    def validate(self, value: Any) -> float:
        """Return ``value`` as a number of this parameter's kind inside its range.

        Raises
        ------
        InputError
            Naming the parameter, the value and the admissible range, for a non-number,
            a fraction given to an integer or flag setting, or a value out of range.
        """
        try:
            v = as_float(f"parameter {self.name}", value)
        except InputError:
            raise bad(f"parameter {self.name}", value,
                      "a finite number: " + self.expected()) from None
        if self.kind != "real":
            if not v.is_integer() or (self.kind == "flag" and v not in (0.0, 1.0)):
                raise bad(f"parameter {self.name}", value, self.expected())
            v = int(v)
        lo, hi = self.lower, self.upper
        if lo is not None and (v < lo or (self.lower_strict and v == lo)):
            raise bad(f"parameter {self.name}", value, self.expected())
        if hi is not None and (v > hi or (self.upper_strict and v == hi)):
            raise bad(f"parameter {self.name}", value, self.expected())
        return v


def setting(name: str, default: float, unit: str, source: str, description: str,
            lower: float | None = None, upper: float | None = None, *, kind: str = "real",
            role: str = "numerics", lower_strict: bool = False) -> Parameter:
    """Return a problem setting (mesh size, search interval, flag), by default numerics."""
    return Parameter(name, default, unit, source, description, lower, upper,
                     lower_strict=lower_strict, kind=kind, role=role)


def positive(name: str, default: float, unit: str, source: str, description: str) -> Parameter:
    """Return a strictly positive physical parameter (mass, inertia, length, ...)."""
    return Parameter(name, default, unit, source, description, lower=0.0)


def nonnegative(name: str, default: float, unit: str, source: str,
                description: str) -> Parameter:
    """Return a parameter that may be zero but not negative (friction, bound, ...)."""
    return Parameter(name, default, unit, source, description, lower=0.0, lower_strict=False)


def free(name: str, default: float, unit: str, source: str, description: str) -> Parameter:
    """Return a parameter with no physical range (a gain that may take either sign)."""
    return Parameter(name, default, unit, source, description)


class ParameterSet:
    """An ordered, validated collection of :class:`Parameter` with lookup by name."""

    def __init__(self, params: Iterable[Parameter]):
        self._params = tuple(params)
        self._index = {p.name: i for i, p in enumerate(self._params)}
        if len(self._index) != len(self._params):
            raise ValueError("duplicate parameter names")

    def __iter__(self):
        return iter(self._params)

    def __len__(self) -> int:
        return len(self._params)

    def __contains__(self, name: str) -> bool:
        return name in self._index

    def __getitem__(self, name: str) -> Parameter:
        return self._params[self.index(name)]

    @property
    def names(self) -> tuple[str, ...]:
        """The parameter names, in order."""
        return tuple(p.name for p in self._params)

    def index(self, name: str) -> int:
        """Return the position of parameter ``name`` (InputError naming the valid ones)."""
        try:
            return self._index[name]
        except KeyError:
            raise bad("parameter name", name, "one of " + ", ".join(self.names)) from None

    def defaults(self) -> dict[str, float]:
        """Return the default values by name."""
        return {p.name: (float(p.default) if p.kind == "real" else int(p.default))
                for p in self._params}

    def values(self, overrides: Mapping[str, Any] | None = None) -> dict[str, float]:
        """Defaults with ``overrides`` applied; every value validated against its range."""
        vals = self.defaults()
        for k, v in (overrides or {}).items():
            vals[k] = self[k].validate(v)
        return vals


class Model:
    """An immutable symbolic model ``dx/dt = f(x, u, p)``.

    Parameters
    ----------
    name : str
        Identifier (used in manifests).
    x, u, p : casadi.SX
        Column symbols for states, inputs and parameters.
    rhs : casadi.SX
        Right-hand side, same shape as ``x``.
    states, inputs : sequence of str
        Names of the entries of ``x`` and ``u``.
    parameters : sequence of Parameter
        One per entry of ``p``, in order.
    reference : str
        Paper and equation numbers of the model.
    functions : mapping of str to casadi.Function, optional
        Extra maps that belong to the model (control laws, coordinate changes).
    state_units : sequence of str, optional
        Units of the states (for tables and plots).

    Notes
    -----
    ``f``, ``jac_x``, ``jac_u`` and ``jac_p`` are ``casadi.Function`` objects with inputs
    ``(x, u, p)``.  Use :meth:`p_vector` to turn a dict of parameter values into ``p``.
    """

    _frozen = False

    @classmethod
    def from_expressions(cls, name: str, states: Mapping[str, ca.SX],
                         parameters: Mapping[str, tuple], rhs: Any,
                         inputs: Mapping[str, tuple] | None = None, *,
                         units: Mapping[str, str] | None = None, reference: str = "",
                         description: str = "",
                         functions: Mapping[str, ca.Function] | None = None,
                         constraints: Iterable[Any] = ()) -> "Model":
        """Build a model from scalar CasADi symbols and right-hand-side expressions.

        Parameters
        ----------
        name : str
            Identifier of the model (used in manifests and file names).
        states : dict of str to casadi.SX
            State name to its scalar symbol, in state order.
        parameters : dict of str to tuple
            Parameter name to ``(symbol, default)``, ``(symbol, default, extras)`` with
            ``extras`` a dict of optional ``unit``, ``description``, ``source``,
            ``lower``, ``upper``, ``kind``, ``role``, or ``(symbol, Parameter)``.
        rhs : sequence of casadi.SX or casadi.SX
            dx/dt, one expression per state, in the symbols above only.
        inputs : dict of str to (symbol, default), optional
            Inputs held at their defaults unless a computation is given ``u``.
        units : dict of str to str, optional
            Units of the states.
        reference, description : str
            Where the model comes from (paper and equation numbers) and one line.
        functions : dict of str to casadi.Function, optional
            Extra maps that belong to the model (control laws, coordinate changes).
        constraints : sequence of callables
            Cross-parameter rules ``rule(values) -> message or None``.

        Returns
        -------
        Model

        Raises
        ------
        InputError
            For a symbol that is not a scalar SX symbol, duplicated names, a right-hand
            side of the wrong length or in undeclared symbols, or a bad default.

        Examples
        --------
        >>> import casadi as ca
        >>> x, y, mu = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("mu")
        >>> m = Model.from_expressions(
        ...     name="hopf", states={"x": x, "y": y}, parameters={"mu": (mu, -0.5)},
        ...     rhs=[mu*x - y - x*(x**2 + y**2), x + mu*y - y*(x**2 + y**2)])
        >>> m.parameters.names
        ('mu',)
        """
        where = f"model {name!r}"
        if not isinstance(name, str) or not name.strip():
            raise bad("model name", name, "a non-empty string")

        def scalar(kind: str, key: str, symbol: Any) -> ca.SX:
            if not (isinstance(symbol, ca.SX) and symbol.numel() == 1
                    and symbol.is_symbolic()):
                raise InputError(f"{where}: {kind} {key!r} must be a scalar casadi.SX symbol "
                                 f"(ca.SX.sym({key!r})), got {type(symbol).__name__}")
            return symbol

        if not isinstance(states, Mapping) or not states:
            raise bad(f"{where}: states", states, "a dict of state name to SX symbol")
        xs = [scalar("state", k, v) for k, v in states.items()]
        params, ps = [], []
        for k, spec in (parameters or {}).items():
            if not isinstance(spec, tuple) or len(spec) not in (2, 3):
                raise bad(f"{where}: parameter {k}", spec,
                          "(symbol, default) or (symbol, default, {unit, description, ...})")
            ps.append(scalar("parameter", k, spec[0]))
            if isinstance(spec[1], Parameter):
                par = spec[1]
                if par.name != k:
                    raise bad(f"{where}: parameter {k}", par.name, f"a Parameter named {k}")
            else:
                extras = dict(spec[2]) if len(spec) == 3 else {}
                known = {"unit", "description", "source", "lower", "upper", "kind", "role",
                         "lower_strict", "upper_strict"}
                if set(extras) - known:
                    raise bad(f"{where}: parameter {k} extras", sorted(set(extras) - known),
                              "keys among " + ", ".join(sorted(known)))
                default = as_float(f"{where}: default of parameter {k}", spec[1])
                par = Parameter(k, default, extras.pop("unit", "-"),
                                extras.pop("source", name), extras.pop("description", ""),
                                **extras)
            par.validate(par.default)
            params.append(par)
        us, udef = [], []
        for k, spec in (inputs or {}).items():
            if not isinstance(spec, tuple) or len(spec) != 2:
                raise bad(f"{where}: input {k}", spec, "(symbol, default value)")
            us.append(scalar("input", k, spec[0]))
            udef.append(as_float(f"{where}: default of input {k}", spec[1]))
        names = list(states) + list(parameters or {}) + list(inputs or {})
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise bad(f"{where}: names", dup, "distinct state, parameter and input names")
        syms = xs + ps + us
        if len({str(s_) for s_ in syms}) < len(syms):
            raise InputError(f"{where}: the same symbol (or two symbols with one name) is "
                             "used twice; give every state, parameter and input its own")
        # casadi's stub types vertcat as Sparsity | SX; of SX expressions it is SX
        f = cast(ca.SX, ca.vertcat(*rhs)) if isinstance(rhs, (list, tuple)) else ca.SX(rhs)
        if f.numel() != len(xs) or f.size2() != 1:
            raise bad(f"{where}: rhs", f"{f.numel()} expressions",
                      f"{len(xs)} (one per state: {', '.join(states)})")
        declared = {str(s_) for s_ in syms}
        stray = sorted({str(v) for v in ca.symvar(f)} - declared)
        if stray:
            raise InputError(f"{where}: rhs uses undeclared symbol(s) {', '.join(stray)}; "
                             "declare them as states, parameters or inputs")
        x = ca.vertcat(*xs)
        u = ca.vertcat(*us) if us else ca.SX(0, 1)
        p = ca.vertcat(*ps) if ps else ca.SX(0, 1)
        unit = dict(units or {})
        return cls(name, x, u, p, f, list(states), list(inputs or {}), params, reference,
                   functions, [unit.get(k, "") for k in states], description, constraints,
                   udef)

    def __init__(self, name: str, x: ca.SX, u: ca.SX, p: ca.SX, rhs: ca.SX,
                 states: Iterable[str], inputs: Iterable[str],
                 parameters: Iterable[Parameter], reference: str = "",
                 functions: Mapping[str, ca.Function] | None = None,
                 state_units: Iterable[str] | None = None, description: str = "",
                 constraints: Iterable[Any] = (), input_defaults: Iterable[float] | None = None):
        self.name = name
        self.x, self.u, self.p, self.rhs = x, u, p, rhs
        self.states = tuple(states)
        self.inputs = tuple(inputs)
        self.parameters = ParameterSet(parameters)
        self.reference = reference
        self.description = description
        self.state_units = tuple(state_units) if state_units else ("",) * len(self.states)
        if (len(self.states), len(self.inputs), len(self.parameters)) != (
                x.numel(), u.numel(), p.numel()):
            raise ValueError(f"model {name}: names do not match symbol sizes")
        args, names = [x, u, p], ["x", "u", "p"]
        fn = self._fname = "m_" + re.sub(r"\W", "_", name)   # CasADi wants identifiers
        self.f = ca.Function(f"{fn}_f", args, [rhs], names, ["xdot"])
        self.jac_x = ca.Function(f"{fn}_jac_x", args, [ca.jacobian(rhs, x)], names, ["A"])
        self.jac_u = ca.Function(f"{fn}_jac_u", args, [ca.jacobian(rhs, u)], names, ["B"])
        self.jac_p = ca.Function(f"{fn}_jac_p", args, [ca.jacobian(rhs, p)], names, ["Fp"])
        self.functions = dict(functions or {})
        self.constraints = tuple(constraints)
        self.input_defaults = (np.zeros(self.nu) if input_defaults is None else
                               np.asarray(list(input_defaults), dtype=float))
        self._frozen = True

    def __setattr__(self, key: str, value: Any) -> None:
        if self._frozen:
            raise AttributeError(f"Model {self.name!r} is immutable; build a new one")
        super().__setattr__(key, value)

    def __repr__(self) -> str:
        return (f"Model({self.name!r}, states={self.states}, inputs={self.inputs}, "
                f"parameters={self.parameters.names})")

    @property
    def nx(self) -> int:
        """The number of states."""
        return len(self.states)

    @property
    def nu(self) -> int:
        """The number of inputs."""
        return len(self.inputs)

    def state_index(self, name: str) -> int:
        """Return the position of state ``name`` (InputError naming the valid ones)."""
        try:
            return self.states.index(name)
        except ValueError:
            raise bad("state name", name, "one of " + ", ".join(self.states)) from None

    def param_values(self, overrides: Mapping[str, Any] | None = None) -> dict[str, float]:
        """Return the validated parameter dict: defaults with ``overrides``.

        Unknown names are rejected.

        Cross-parameter constraints (callables returning an error message or None, e.g.
        a positive-definite mass matrix) are checked after the single-parameter ranges.
        """
        vals = self.parameters.values(overrides)
        for rule in self.constraints:
            msg = rule(vals)
            if msg:
                raise InputError(msg)
        return vals

    def subset(self, values: Mapping[str, Any] | None) -> dict[str, Any]:
        """Return the entries of ``values`` that are parameters of this model.

        For a dict that deliberately holds more, such as a problem's settings or a larger
        model's values.
        """
        return {k: v for k, v in (values or {}).items() if k in self.parameters}

    def p_vector(self, values: Mapping[str, Any] | None = None) -> np.ndarray:
        """Parameter vector in model order from a (partial) dict of values.

        Raises
        ------
        InputError
            For a name that is not a parameter of the model (naming the valid ones) or
            a value out of its range.
        """
        vals = self.param_values(values)
        return np.array([vals[n] for n in self.parameters.names], dtype=float)

    def u_vector(self, u: Any = None) -> np.ndarray:
        """Input vector (the inputs' default values if ``u`` is None)."""
        if u is None:
            return self.input_defaults.copy()
        arr = np.atleast_1d(np.asarray(u, dtype=float))
        if arr.shape != (self.nu,):
            raise bad("u", u, f"{self.nu} input values ({', '.join(self.inputs)})")
        return arr

    def rhs_numeric(self, x: Any, u: Any = None, p: Any = None) -> np.ndarray:
        """Evaluate ``f`` at numeric arguments (``p`` a vector or dict)."""
        pv = p if isinstance(p, np.ndarray) else self.p_vector(p)
        return np.asarray(self.f(x, self.u_vector(u), pv)).ravel()

    def vector_field(self, u: Any = None) -> ca.Function:
        """Autonomous field ``F(x, p) = f(x, u0, p)`` with the inputs held at ``u0``."""
        u0 = self.u_vector(u)
        return ca.Function(f"{self._fname}_F", [self.x, self.p],
                           [ca.substitute(self.rhs, self.u, ca.DM(u0))], ["x", "p"], ["xdot"])

    def restrict(self, keep: Iterable[str], name: str | None = None) -> "Model":
        """Return the model on a subset of states, dropping cyclic states.

        A dropped state must not appear in any kept right-hand side (a cyclic coordinate,
        such as the disk angle of an inertia wheel pendulum when the feedback does not
        use it).  The reduced model has isolated equilibria and closed periodic orbits.
        """
        keep = tuple(keep)
        idx = [self.state_index(s) for s in keep]
        drop = [i for i in range(self.nx) if i not in idx]
        rhs = ca.vertcat(*[self.rhs[i] for i in idx])
        for i in drop:
            if ca.depends_on(rhs, self.x[i]):
                raise bad("restrict(keep)", keep,
                          f"states whose dynamics do not depend on dropped {self.states[i]!r}")
        xr = ca.vertcat(*[self.x[i] for i in idx])
        return Model(name or f"{self.name}_reduced", xr, self.u, self.p, rhs, keep,
                     self.inputs, list(self.parameters), self.reference, self.functions,
                     [self.state_units[i] for i in idx], self.description, self.constraints)


def from_symbols(name: str, x: ca.SX, states: Iterable[str], u: ca.SX, inputs: Iterable[str],
                 p: ca.SX, parameters: Iterable[Parameter], rhs: ca.SX, *,
                 units: Iterable[str] | None = None, **kwargs: Any) -> Model:
    """Build a model from vector symbols through :meth:`Model.from_expressions`.

    The paper models are written with vector symbols (``x = SX.sym("x", 4)``); this
    names their entries and goes through the same constructor and checks as a user's
    model.  ``kwargs`` are passed on (reference, description, functions, constraints).
    """
    states, inputs, parameters = tuple(states), tuple(inputs), list(parameters)
    return Model.from_expressions(
        name=name, states={s: x[i] for i, s in enumerate(states)},
        parameters={q.name: (p[i], q) for i, q in enumerate(parameters)}, rhs=rhs,
        inputs={n: (u[i], 0.0) for i, n in enumerate(inputs)},
        units=dict(zip(states, units, strict=True)) if units else None, **kwargs)


def _user_error(path: Path, exc: BaseException) -> str:
    """Describe an exception raised by a user's model file in one line.

    The line names the file, the line of the file it came from, the exception's type
    and its reason.  ``sys.exit()`` is named as such (a model file must not end the run,
    and must never make it exit 0 with nothing written).  A CasADi error carries its
    location on the first line and its reason on the next (``... Function name is not
    valid ... non-consecutive underscores``): the reason is kept, the C++ locations
    dropped.
    """
    tb = exc.__traceback__
    line = None
    names = {str(path), str(path.resolve()), str(path.absolute())}
    while tb is not None:
        if tb.tb_frame.f_code.co_filename in names:
            line = tb.tb_lineno
        tb = tb.tb_next
    at = f" (line {line})" if line else ""
    if isinstance(exc, SystemExit):
        return (f"model file {path.name}{at}: calls sys.exit({exc.code!r}) while it is "
                "loaded; a model file defines model() returning a Model and must not exit")
    text = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    if len(text) > 1 and text[0].endswith(":"):          # a location line, then the reason
        text = [re.sub(r"\s*(at\s+)?(\.\.\.)?/?[\w./-]*\.(cpp|hpp|h|c):\d+:?", "", ln)
                .strip() for ln in text]
        reason = text[0].rstrip(":") + ": " + " ".join(t for t in text[1:] if t)
    else:
        reason = text[0] if text else ""
    return f"model file {path.name}{at}: {type(exc).__name__}: {reason}".rstrip(": ")


def load_model(path: str | Path, *, hybrid: bool = False, **kwargs: Any) -> Model:
    """Import a Python file and return the :class:`Model` its ``model(**kwargs)`` builds.

    Parameters
    ----------
    path : str or Path
        A ``.py`` file defining ``model()`` (see :meth:`Model.from_expressions`).
    hybrid : bool
        Accept a :class:`workbench.hybrid.HybridModel` too (a model with switching
        surfaces, ``examples/relay_first_order.py``); the file's optional ``start()``
        (where its first periodic orbit comes from) is then the model's
        ``file_start`` attribute (None without one).
    **kwargs
        Passed to ``model()``.

    Raises
    ------
    InputError
        For a missing file, a file without ``model()``, an error while importing it or
        building the model (one line naming the file, the error and its line), or a
        ``model()`` that does not return a Model.
    """
    path = Path(path)
    if not path.is_file() or path.suffix != ".py":
        raise bad("model file", str(path), "an existing .py file defining model()")
    modname = f"workbench_user_model_{abs(hash(str(path.resolve())))}"
    spec = importlib.util.spec_from_file_location(modname, path)
    if spec is None or spec.loader is None:
        raise bad("model file", str(path), "a Python file importlib can load")
    mod = importlib.util.module_from_spec(spec)
    try:
        sys.modules[modname] = mod
        spec.loader.exec_module(mod)
        build = getattr(mod, "model", None)
        if not callable(build):
            raise InputError(f"model file {path.name}: defines no function model()")
        m = build(**kwargs)
    except InputError:
        sys.modules.pop(modname, None)
        raise
    except KeyboardInterrupt:
        sys.modules.pop(modname, None)
        raise
    except BaseException as exc:  # the user's code (sys.exit, BaseException): one line
        sys.modules.pop(modname, None)
        raise InputError(_user_error(path, exc)) from None
    if hybrid and type(m).__name__ == "HybridModel":
        from ..hybrid import HybridModel

        if isinstance(m, HybridModel):
            m.file_start = getattr(mod, "start", None)
            return m  # type: ignore[return-value]  # hybrid=True asks for a HybridModel
    if not isinstance(m, Model):
        raise InputError(f"model file {path.name}: model() returned "
                         f"{type(m).__name__}, expected a workbench Model"
                         + (" or HybridModel" if hybrid else ""))
    return m


def numeric(f: ca.Function, *args: Any) -> np.ndarray:
    """Call a casadi.Function and return its first output as a dense numpy array."""
    out = f(*args)
    return np.array(out[0] if isinstance(out, (tuple, list)) else out, dtype=float)


def sym(name: str, n: int = 1) -> ca.SX:
    """Return a column SX symbol."""
    return ca.SX.sym(name, n)


def deg(x: float) -> float:
    """Degrees to radians."""
    return x * math.pi / 180.0
