"""The symbolic model: states, parameters, equations, angles and domain.

A :class:`Model` holds sympy expressions only. Numeric callables (the vector
field, its Jacobians and higher derivative tensors) are generated from them on
first use by :mod:`bifurc.model.codegen` and cached on disk; integrators in
:mod:`bifurc.backends` compile the same expressions into their own form.

sympy costs ~0.3 s to import, and building a model's expressions as much again,
while a run whose generated code is cached needs neither: this module imports
sympy only where expressions are made, and a model loaded from the metadata
cache (:meth:`Model.from_metadata`, used by :func:`bifurc.load_model`) builds its
sympy side on first access of a symbolic attribute.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from .._sha256 import sha256  # not hashlib: see bifurc._sha256
from ..errors import ModelError, ParameterError

__all__ = ["Model", "Parameter", "DomainConstraint"]

#: Version of the code generator; part of every cache key.
CODEGEN_VERSION = "3"


@dataclass(frozen=True)
class Parameter:
    """A named model parameter.

    Parameters
    ----------
    name : str
        Identifier used in expressions and in ``params`` dictionaries.
    default : float
        Value taken when a ``params`` mapping does not name it (may be NaN for
        a parameter that must be supplied when some other one is set).
    bounds : tuple of (float or None, float or None)
        Admissible interval; ``None`` means unbounded on that side.
    strict : tuple of (bool, bool)
        Whether each bound is excluded (``lo < value``) or included.
    description : str
        Meaning and units.
    """

    name: str
    default: float
    bounds: tuple = (None, None)
    strict: tuple = (False, False)
    description: str = ""

    def check(self, value: float) -> None:
        """Raise :class:`ParameterError` if ``value`` is not admissible."""
        lo, hi = self.bounds
        if not math.isfinite(value):
            raise ParameterError(f"parameter {self.name!r} = {value!r}; expected a finite number")
        if lo is not None and (value < lo or (self.strict[0] and value == lo)):
            op = ">" if self.strict[0] else ">="
            raise ParameterError(
                f"parameter {self.name!r} = {value!r} is out of bounds; expected {self.name} {op} {lo}")
        if hi is not None and (value > hi or (self.strict[1] and value == hi)):
            op = "<" if self.strict[1] else "<="
            raise ParameterError(
                f"parameter {self.name!r} = {value!r} is out of bounds; expected {self.name} {op} {hi}")


@dataclass(frozen=True)
class DomainConstraint:
    """The open region ``expr(x, p) > 0`` in which the model is defined.

    Parameters
    ----------
    expr : sympy.Expr
        Function of states and parameters that is positive inside the domain.
    description : str
        Human-readable form, e.g. ``"|alpha| < alpha_max"``.
    """

    expr: "sympy.Expr"
    description: str


@dataclass(frozen=True)
class ParameterCheck:
    """A condition on several parameters at once.

    ``check(values)`` receives the full parameter dictionary and returns an
    error message (str) when the combination is refused, else ``None``.
    """

    check: Callable[[Mapping[str, float]], "str | None"]


class Model:
    """A dynamical system defined by sympy expressions.

    Parameters
    ----------
    name : str
        Model name.
    states : mapping of str to float
        State names in order, with default initial values.
    parameters : mapping of str to float or Parameter
        Parameter names in order, with defaults.
    equations : mapping of str to sympy.Expr
        For a flow, ``d(state)/dt``; for a map (``kind="map"``), the next
        value of the state. One per state.
    kind : {"flow", "map"}
        Continuous-time flow or discrete map.
    angles : mapping of str to float, optional
        Angle states and their period (e.g. ``{"theta": pi}``). Angles are
        integrated as lifts; periods are used for windings and sections.
    constants : mapping of str to float, optional
        Named fixed numbers. They stay symbols in sympy (so that sympy does
        not rewrite, e.g., ``exp(124*(a - a_c))`` into ``1e-21*exp(124*a)``,
        which overflows) and are printed as numbers in generated code.
    domain : sequence of DomainConstraint, optional
        The model is defined where every ``expr > 0``.
    outputs : mapping of str to sympy.Expr, optional
        Named auxiliary outputs (energies, frequencies...).
    parameter_checks : sequence of callables, optional
        Each receives the parameter dict and returns a message or ``None``.
    description, references : str, sequence of str
        Documentation.

    Notes
    -----
    All symbols are created real. Symbols that are neither states,
    parameters nor constants are an error, reported with their names.
    """

    def __init__(self, name: str, states: Mapping[str, float], parameters: Mapping,
                 equations: Mapping[str, "sympy.Expr"], *, kind: str = "flow",
                 angles: Mapping[str, float] | None = None,
                 constants: Mapping[str, float] | None = None,
                 domain: Sequence[DomainConstraint] = (),
                 outputs: Mapping[str, "sympy.Expr"] | None = None,
                 parameter_checks: Sequence[Callable] = (),
                 description: str = "", references: Sequence[str] = (),
                 source: str | None = None):
        import sympy as sp
        if kind not in ("flow", "map"):
            raise ModelError(f"model {name!r}: kind = {kind!r}; expected 'flow' or 'map'")
        self.name = str(name)
        self.kind = kind
        self.description = description
        self.references = tuple(references)
        self.source = source
        self._states = tuple(states)
        if not self._states:
            raise ModelError(f"model {name!r} has no states")
        self._x0 = np.array([float(states[s]) for s in self._states])
        params = []
        for pname, p in parameters.items():
            params.append(p if isinstance(p, Parameter) else Parameter(pname, float(p)))
        self._params = tuple(params)
        for prm in self._params:  # a default outside its own bounds failed only when used, as if given
            if math.isfinite(prm.default):  # (NaN: a value that must be supplied)
                try:
                    prm.check(prm.default)
                except ParameterError as exc:
                    raise ModelError(f"model {name!r}: the default {prm.name} = {prm.default:g} is outside the "
                                     f"parameter's bounds; {str(exc).split('; ', 1)[-1]}") from None
        self._pindex = {p.name: i for i, p in enumerate(self._params)}
        self.constants = {str(k): float(v) for k, v in (constants or {}).items()}
        dup = set(self._states) & set(self._pindex) | (set(self._states) | set(self._pindex)) & set(self.constants)
        if dup:
            raise ModelError(f"model {name!r}: names used twice (states, parameters, constants): {sorted(dup)}")

        self.state_symbols = tuple(sp.Symbol(s, real=True) for s in self._states)
        self.param_symbols = tuple(sp.Symbol(p.name, real=True) for p in self._params)
        self.constant_symbols = tuple(sp.Symbol(c, real=True) for c in self.constants)
        known = {s.name: s for s in self.state_symbols + self.param_symbols + self.constant_symbols}

        missing = [s for s in self._states if s not in equations]
        extra = [s for s in equations if s not in self._states]
        if missing or extra:
            raise ModelError(f"model {name!r}: equations must be given for exactly the states "
                             f"{list(self._states)}; missing {missing}, unknown {extra}")
        self.equations = tuple(self._realify(self._expr(equations[s], known, f"equation of {s}"), known,
                                             f"equation of {s}")
                               for s in self._states)
        self.angles = {}
        for a, period in (angles or {}).items():
            if a not in self._states:
                raise ModelError(f"model {name!r}: angle {a!r} is not a state; states are {list(self._states)}")
            period = float(period)
            if not period > 0:
                raise ModelError(f"model {name!r}: period of angle {a!r} is {period}; expected > 0")
            self.angles[a] = period
        self.domain = tuple(DomainConstraint(self._realify(self._expr(d.expr, known, "domain"), known, "domain"),
                                             d.description)
                            for d in domain)
        clash = sorted(set(outputs or {}) & set(known))
        if clash:  # an expression naming it (a section, an event, --plot-state) would read the state or parameter
            raise ModelError(f"model {name!r}: outputs named like a state, parameter or constant: {clash}; "
                             "expected names of their own")
        self.outputs = {k: self._realify(self._expr(v, known, f"output {k}"), known, f"output {k}")
                        for k, v in (outputs or {}).items()}
        self.parameter_checks = tuple(parameter_checks)
        self._domain_desc = tuple(d.description for d in self.domain)
        self._numeric = None
        self._key = None
        self._build = None

    # ------------------------------------------------------------- metadata
    #: Attributes that hold sympy objects: a model from metadata builds them on first access.
    _SYMBOLIC = ("state_symbols", "param_symbols", "constant_symbols", "equations", "domain", "outputs")

    def metadata(self) -> dict:
        """The model's numeric description as plain data (JSON-able), without its expressions.

        Names, initial states, parameters (defaults, bounds, descriptions), constants,
        angles, domain descriptions, output names and :attr:`key`. With the model's
        parameter checks it is all a run whose generated code is cached needs
        (see :meth:`from_metadata`).
        """
        def num(v):
            return None if v is None else (repr(float(v)) if not math.isfinite(v) else float(v))
        return {"name": self.name, "kind": self.kind, "description": self.description,
                "references": list(self.references), "source": self.source,
                "states": list(self._states), "x0": [float(v) for v in self._x0],
                "parameters": [{"name": p.name, "default": num(p.default), "bounds": [num(b) for b in p.bounds],
                                "strict": [bool(b) for b in p.strict], "description": p.description}
                               for p in self._params],
                "constants": dict(self.constants), "angles": dict(self.angles),
                "domain": list(self._domain_desc), "outputs": list(self.outputs), "key": self.key}

    @classmethod
    def from_metadata(cls, meta: dict, build: Callable[[], "Model"], parameter_checks: Sequence[Callable] = ()):
        """A model from :meth:`metadata` whose sympy side is made by ``build()`` on first access.

        Parameters
        ----------
        meta : dict
            As returned by :meth:`metadata` (e.g. read back from JSON).
        build : callable
            ``build() -> Model``: the full model (parses or executes the model file).
            Called once, the first time a symbolic attribute (``equations``,
            ``state_symbols``, ``domain``, ...) is asked for.
        parameter_checks : sequence of callables
            The model's parameter checks (plain functions, not data).
        """
        def num(v):
            return None if v is None else float(v)
        self = cls.__new__(cls)
        self.name, self.kind = str(meta["name"]), meta["kind"]
        self.description, self.references, self.source = meta["description"], tuple(meta["references"]), meta["source"]
        self._states = tuple(meta["states"])
        self._x0 = np.array(meta["x0"], float)
        self._params = tuple(Parameter(p["name"], float(p["default"]), tuple(num(b) for b in p["bounds"]),
                                       tuple(p["strict"]), p["description"]) for p in meta["parameters"])
        self._pindex = {p.name: i for i, p in enumerate(self._params)}
        self.constants = {str(k): float(v) for k, v in meta["constants"].items()}
        self.angles = {str(k): float(v) for k, v in meta["angles"].items()}
        self.parameter_checks = tuple(parameter_checks)
        self._domain_desc = tuple(meta["domain"])
        self._numeric = None
        self._key = str(meta["key"])
        self._build = build
        return self

    def __getattr__(self, name):
        # Only called for attributes not set: the symbolic ones of a model from metadata.
        build = self.__dict__.get("_build")
        if name not in Model._SYMBOLIC or build is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        full = build()
        if full.key != self._key:
            raise ModelError(f"model {self.name!r}: the cached metadata (key {self._key}) does not match "
                             f"the model file (key {full.key}); remove the cache folder's models/ entries")
        for a in Model._SYMBOLIC:
            setattr(self, a, getattr(full, a))
        self._build = None
        return getattr(self, name)

    # ------------------------------------------------------------------ names
    def _expr(self, value, known, what):
        """A sympy expression from a sympy object, a number, or a string parsed safely.

        Strings go through the whitelisting parser of :mod:`bifurc.model.expr`,
        never through ``sympify`` (which evaluates Python code).
        """
        import sympy as sp
        from .expr import parse_expression
        if isinstance(value, sp.Basic):
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise ModelError(f"model {self.name!r}: {what} is a {type(value).__name__} ({value!r}); "
                             "expected a sympy expression, a number or an expression string")
        if isinstance(value, str):
            return parse_expression(value, known)
        return sp.Integer(value) if isinstance(value, int) else sp.Float(value)

    def _realify(self, expr, known, what):
        """Replace symbols by the model's real symbols; reject unknown names."""
        subs, unknown = {}, []
        for s in expr.free_symbols:
            if s.name in known:
                if s is not known[s.name]:
                    subs[s] = known[s.name]
            else:
                unknown.append(s.name)
        if unknown:
            raise ModelError(f"model {self.name!r}: {what} uses unknown names {sorted(unknown)}; "
                             f"known are {sorted(known)}")
        return expr.xreplace(subs) if subs else expr

    @property
    def state_names(self) -> tuple:
        """Names of the states, in order."""
        return self._states

    @property
    def param_names(self) -> tuple:
        """Names of the parameters, in order."""
        return tuple(p.name for p in self._params)

    @property
    def parameters(self) -> tuple:
        """The :class:`Parameter` objects, in order."""
        return self._params

    @property
    def defaults(self) -> dict:
        """Default parameter values by name."""
        return {p.name: p.default for p in self._params}

    @property
    def x0(self) -> np.ndarray:
        """Default initial state, shape ``(n_states,)``."""
        return self._x0.copy()

    @property
    def n_states(self) -> int:
        return len(self._states)

    @property
    def n_params(self) -> int:
        return len(self._params)

    def state_index(self, name: str) -> int:
        """Index of state ``name``; the error lists valid names."""
        try:
            return self._states.index(name)
        except ValueError:
            raise ModelError(f"unknown state {name!r} for model {self.name!r}; "
                             f"valid states: {', '.join(self._states)}") from None

    def param_index(self, name: str) -> int:
        """Index of parameter ``name``; the error lists valid names."""
        try:
            return self._pindex[name]
        except KeyError:
            raise ParameterError(f"unknown parameter {name!r} for model {self.name!r}; "
                                 f"valid parameters: {', '.join(self.param_names)}") from None

    @property
    def domain_descriptions(self) -> tuple:
        """Descriptions of the domain constraints, in order (no sympy needed)."""
        return self._domain_desc

    @property
    def angle_mask(self) -> np.ndarray:
        """Boolean mask of angle states, shape ``(n_states,)``."""
        return np.array([s in self.angles for s in self._states])

    @property
    def periods(self) -> np.ndarray:
        """Period of each state (``inf`` for non-angles), shape ``(n_states,)``."""
        return np.array([self.angles.get(s, np.inf) for s in self._states])

    # ------------------------------------------------------------- parameters
    def param_vector(self, params: Mapping[str, float] | np.ndarray | None = None) -> np.ndarray:
        """Full, validated parameter vector.

        Parameters
        ----------
        params : mapping or array, optional
            Values by name; missing names take their defaults. An array of
            length ``n_params`` is taken as the full vector (still validated).

        Returns
        -------
        numpy.ndarray, shape (n_params,)
        """
        if params is None:
            params = {}
        if isinstance(params, np.ndarray) or (isinstance(params, (list, tuple))):
            vec = np.asarray(params, dtype=float)
            if vec.shape != (self.n_params,):
                raise ParameterError(f"parameter vector has shape {vec.shape}; expected ({self.n_params},) "
                                     f"for {', '.join(self.param_names)}")
            values = dict(zip(self.param_names, vec.tolist()))
        else:
            values = self.defaults
            for k, v in params.items():
                self.param_index(k)
                try:
                    values[k] = float(v)
                except (TypeError, ValueError):
                    raise ParameterError(f"parameter {k!r} = {v!r} is not a number") from None
            vec = np.array([values[n] for n in self.param_names])
        for p in self._params:
            if math.isnan(values[p.name]) and p.default != p.default:
                continue  # optional parameter left unset; checks below decide
            p.check(values[p.name])
        for chk in self.parameter_checks:
            msg = chk(values)
            if msg:
                raise ParameterError(f"model {self.name!r}: {msg}")
        # A parameter whose default is NaN is optional: once the checks accept
        # the combination it enters the equations as 0 (never as NaN).
        for i, p in enumerate(self._params):
            if math.isnan(vec[i]):
                vec[i] = 0.0
        return vec

    def param_dict(self, params=None) -> dict:
        """Full, validated parameter dictionary (see :meth:`param_vector`)."""
        return dict(zip(self.param_names, self.param_vector(params).tolist()))

    # ------------------------------------------------------------ symbolic
    @property
    def key(self) -> str:
        """Hash of everything that determines generated code."""
        if self._key is None:
            import sympy as sp
            h = sha256()
            for part in (CODEGEN_VERSION, self.kind, self._states, self.param_names,
                         sorted(self.constants.items()), [sp.srepr(e) for e in self.equations],
                         [sp.srepr(d.expr) for d in self.domain],
                         sorted((k, sp.srepr(v)) for k, v in self.outputs.items())):
                h.update(repr(part).encode())
            self._key = h.hexdigest()[:24]
        return self._key

    def symbolic_jacobian(self) -> "sympy.Matrix":
        """``df/dx`` as a sympy matrix, shape (n, n)."""
        import sympy as sp
        from .expr import without_dirac as _clean
        return _clean(sp.Matrix(self.equations).jacobian(self.state_symbols))

    def symbolic_param_jacobian(self) -> "sympy.Matrix":
        """``df/dp`` as a sympy matrix, shape (n, n_params)."""
        import sympy as sp
        from .expr import without_dirac as _clean
        if not self.param_symbols:
            return sp.zeros(self.n_states, 0)
        return _clean(sp.Matrix(self.equations).jacobian(self.param_symbols))

    # ------------------------------------------------------------- numeric
    @property
    def numeric(self):
        """Compiled numeric callables (:class:`~bifurc.model.codegen.NumericModel`)."""
        if self._numeric is None:
            from .codegen import NumericModel
            self._numeric = NumericModel(self)
        return self._numeric

    def _xp(self, x, params):
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_states,):
            raise ModelError(f"state has shape {x.shape}; expected ({self.n_states},) for "
                             f"states {', '.join(self._states)}")
        return x, self.param_vector(params)

    def _evaluate(self, what, x, params):
        """``numeric.<what>(x, p)``, refused outside the domain and where it is not finite.

        The convenience evaluations below never return numbers computed out of the
        model's domain or at a singularity (the capsule's alpha = 0): a
        :class:`ModelError` names the state and the reason. Hot loops use
        ``model.numeric`` directly and check states themselves.
        """
        x, p = self._xp(x, params)
        why = self.domain_violation(x, p)
        if why:
            raise ModelError(f"model {self.name!r}: state {x.tolist()} is outside the model's domain "
                             f"({why}); {what} is not defined there")
        out = getattr(self.numeric, what)(x, p)
        if not np.all(np.isfinite(out)):
            raise ModelError(f"model {self.name!r}: {what} is not finite at state {x.tolist()} with "
                             f"parameters {self.param_dict(p)} (a singularity of the model)")
        return out

    def rhs(self, x, params=None) -> np.ndarray:
        """Vector field ``f(x, p)`` (or next state of a map), shape (n,)."""
        return self._evaluate("f", x, params)

    def jacobian(self, x, params=None) -> np.ndarray:
        """State Jacobian ``df/dx``, shape (n, n)."""
        return self._evaluate("J", x, params)

    def param_jacobian(self, x, params=None) -> np.ndarray:
        """Parameter Jacobian ``df/dp``, shape (n, n_params), columns in ``param_names`` order."""
        return self._evaluate("Jp", x, params)

    def hessian(self, x, params=None) -> np.ndarray:
        """Second derivative tensor ``d2f_i/dx_j dx_k``, shape (n, n, n)."""
        return self._evaluate("d2", x, params)

    def third_derivative(self, x, params=None) -> np.ndarray:
        """Third derivative tensor ``d3f_i/dx_j dx_k dx_l``, shape (n, n, n, n)."""
        return self._evaluate("d3", x, params)

    def output_values(self, x, params=None) -> dict:
        """Auxiliary outputs by name at state ``x``."""
        return dict(zip(self.outputs, self._evaluate("outputs", x, params)))

    def in_domain(self, x, params=None) -> bool:
        """Whether ``x`` is finite and strictly inside every domain constraint."""
        x, p = self._xp(x, params)
        if not np.all(np.isfinite(x)):
            return False
        if not self._domain_desc:
            return True
        g = self.numeric.domain(x, p)
        return bool(np.all(g > 0))

    def domain_violation(self, x, p, *, checked: bool = False) -> "str | None":
        """Description of the first violated domain constraint at ``x`` (p a vector), else None.

        ``checked=True``: the caller passes float arrays of the model's shapes, or lists of
        their floats, validated once where its problem was built (a continuation's corrector
        asks at every point), and the shape checks are skipped.

        Raises
        ------
        ModelError
            If ``x`` does not have shape ``(n_states,)`` (every integrator checks its
            initial state here, so a wrong shape is named before any number is computed).
        """
        if not checked:
            x = np.asarray(x, dtype=float)
            if x.shape != (self.n_states,):
                raise ModelError(f"state has shape {x.shape}; expected ({self.n_states},) for "
                                 f"states {', '.join(self._states)}")
            p = np.asarray(p, dtype=float)
            if p.shape != (self.n_params,):
                raise ParameterError(f"parameter vector has shape {p.shape}; expected ({self.n_params},) "
                                     f"for {', '.join(self.param_names)} (see Model.param_vector)")
        if type(x) is list:  # checked: the floats themselves (no array built to be converted back)
            xl = x
            if not all(map(math.isfinite, xl)):
                return "state is not finite"
        else:
            xl = x.tolist()
            if not (all(map(math.isfinite, xl)) if x.ndim == 1 else np.isfinite(x).all()):
                return "state is not finite"
        if self._domain_desc:
            g = self.numeric.raw("domain")(xl, p if type(p) is list else p.tolist())
            for gi, d in zip(g, self._domain_desc):
                if not gi > 0:
                    return f"left the domain {d}"
        return None

    def __repr__(self):
        return (f"Model({self.name!r}, kind={self.kind!r}, states={list(self._states)}, "
                f"params={self.defaults})")
