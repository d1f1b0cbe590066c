"""Compile an elementwise model function into one flat function over ``xp``, without SymPy.

The robot's model is written once, elementwise, over an array namespace ``xp`` (the wheel
rows and kernel basis of ``mobile_envs.wheels``, the Cramer solve of ``mobile_envs.wheeled``,
the integrators of ``mobile_envs.robots``). Interpreting it at every call costs dozens of
small calls per wheel; so each robot traces it **once**, at construction:

1. ``trace(function, inputs)`` calls ``function`` with a tracer namespace ``TRACER`` and one
   symbol (``Expr``) per input. Every arithmetic operation and every ``xp`` call builds an
   ``Expr`` node instead of a number, with

   - **constant folding**: an operation on constants (the table's angles and coefficients,
     or lengths that the robot does not scale) is done at once, in float64; a sine or cosine of
     a constant within 1e-15 of 0 or ±1 becomes exactly that (so cos(π/2) is 0, not 6e-17,
     and a fixed wheel's row has no round-off entries);
   - **algebraic identities** that hold for finite values: x + 0, x − 0, x · 1, x / 1 are x,
     x · 0 and 0 / x are 0, −(−x) is x, (x + x) · 0.5 is x; signs (of a negative constant
     factor too: (−c) x = −(c x), exactly) are moved outwards, so that c x − (−c) x is 2 c x and
     c x + (−c) x is 0;
   - **common-subexpression elimination by hashing**: a node is identified by its operation
     and its arguments, so an expression computed twice is one node;
   - **angle addition**: the sine or cosine of an angle plus a constant (a wheel's α + β + γ)
     is written with the sine and cosine of the angle (``_shifted``), so each state angle costs
     one sine and one cosine however many rows use it;
   - **periodicity**: the sine or cosine of a wrapped angle y + 2π ⌊·⌋ is that of y (``_unwrapped``),
     so an angle wrapped after a step costs no sine the step did not already compute.

2. ``emit`` turns the graph that the outputs reach into Python source: one assignment per node
   used more than once, the others inlined, each operation written as the model wrote it
   (``a * b``, ``xp.sin(a)``, ``xp.where(c, a, b)``), in the model's order of operations.

3. ``exec`` makes it a function ``f(xp, *inputs) -> outputs``, cached by a key of the model's
   structure (``compiled``), so a second robot of the same table reuses it.

``compile_groups`` does the same for a function of several groups of inputs (tuples) returning
several groups of outputs (``mobile_envs.step_kernel``: an env's whole step): the generated
function takes each group as one sequence, reads only the entries the outputs need, returns
each output group as a list, and reports which outputs depend on the "dynamic" groups only
through constants and the other (parameter) groups.

The generated code calls the same operations in the same order whatever ``xp`` is, so Python
floats (``mobile_envs.backend.scalar``), numpy arrays and JAX tracers (under ``jax.jit``)
give the same results; in particular the single env and a vector env are bit-identical. The
branches that the hand-written model took on ``isinstance(value, float)`` are taken once, at
trace time, on what is constant in the model, never on the backend. ``source(key)`` returns a
compiled function's text (docs/math.md prints some).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from typing import Any

Number = (int, float, bool)
SNAP_TOLERANCE = 1e-15
"""A constant sine or cosine this close to 0, 1 or −1 is taken as exactly that."""


class Expr:
    """A node of the traced graph: an operation and its arguments (Exprs or Python constants)."""

    __slots__ = ("__weakref__", "args", "index", "inputs", "op")

    def __init__(self, op: str, args: tuple, index: int, inputs: frozenset) -> None:
        self.op, self.args, self.index, self.inputs = op, args, index, inputs

    # arithmetic ---------------------------------------------------------------------------------
    def __add__(self, other: Any) -> Any:
        return _binary("add", self, other)

    def __radd__(self, other: Any) -> Any:
        return _binary("add", other, self)

    def __sub__(self, other: Any) -> Any:
        return _binary("sub", self, other)

    def __rsub__(self, other: Any) -> Any:
        return _binary("sub", other, self)

    def __mul__(self, other: Any) -> Any:
        return _binary("mul", self, other)

    def __rmul__(self, other: Any) -> Any:
        return _binary("mul", other, self)

    def __truediv__(self, other: Any) -> Any:
        return _binary("div", self, other)

    def __rtruediv__(self, other: Any) -> Any:
        return _binary("div", other, self)

    def __pow__(self, other: Any) -> Any:
        if other == 2:
            return _binary("mul", self, self)
        raise TypeError("the tracer only squares (x ** 2)")

    def __neg__(self) -> Any:
        return _node("neg", self)

    def __pos__(self) -> Any:
        return self

    def __eq__(self, other: Any) -> Any:  # type: ignore[override]
        return _binary("eq", self, other)

    def __ne__(self, other: Any) -> Any:  # type: ignore[override]
        return _binary("ne", self, other)

    def __lt__(self, other: Any) -> Any:
        return _binary("lt", self, other)

    def __gt__(self, other: Any) -> Any:
        return _binary("gt", self, other)

    def __le__(self, other: Any) -> Any:
        return _binary("le", self, other)

    def __ge__(self, other: Any) -> Any:
        return _binary("ge", self, other)

    def __or__(self, other: Any) -> Any:
        return _binary("or", self, other)

    def __ror__(self, other: Any) -> Any:
        return _binary("or", other, self)

    def __and__(self, other: Any) -> Any:
        return _binary("and", self, other)

    def __rand__(self, other: Any) -> Any:
        return _binary("and", other, self)

    def __invert__(self) -> Any:
        return _node("not", self)

    def __hash__(self) -> int:
        return self.index

    def __bool__(self) -> bool:
        raise TypeError("a traced value has no truth value: the model must branch with xp.where")

    def __repr__(self) -> str:
        return f"Expr({self.op}, #{self.index})"


class _Graph:
    """The nodes of one trace, hash-consed: (op, argument keys) -> Expr."""

    def __init__(self) -> None:
        self.nodes: dict[tuple, Expr] = {}
        self.order: list[Expr] = []


_GRAPH: _Graph | None = None


def _key(value: Any) -> Any:
    return ("e", value.index) if isinstance(value, Expr) else ("c", type(value).__name__, repr(value))


def _shifted(op: str, x: Any) -> Any:
    """sin or cos of x = y ± c (c a constant) by the angle-addition formulas in sin y and cos y, or ``_NO_FOLD``.

    sin(y + c) = sin y cos c + cos y sin c, cos(y + c) = cos y cos c − sin y sin c: an angle with
    constant offsets (a wheel's α + γ + β) costs one sine and one cosine of the state's angle,
    shared by every row that uses it (CSE); with cos c, sin c snapped, π/2 and π are exact swaps.
    """
    if not isinstance(x, Expr) or x.op not in ("add", "sub"):
        return _NO_FOLD
    a, b = x.args
    if _is_constant(b):
        y, c = a, (b if x.op == "add" else -b)
    elif _is_constant(a) and x.op == "add":
        y, c = b, a
    else:
        return _NO_FOLD
    sin_y, cos_y = _node("sin", y), _node("cos", y)
    sin_c, cos_c = _snap(math.sin(c)), _snap(math.cos(c))
    if op == "sin":
        return _node("add", _node("mul", sin_y, cos_c), _node("mul", cos_y, sin_c))
    return _node("sub", _node("mul", cos_y, cos_c), _node("mul", sin_y, sin_c))


def _unwrapped(x: Any) -> Any:
    """y when x = y + 2π ⌊·⌋ (an angle wrapped by ``kinematics.wrap_angle``), else None.

    sin and cos have period 2π, so sin x = sin y and cos x = cos y: the sine of a wrapped angle is
    that of the unwrapped one, which the model usually computed already (CSE then shares it). The
    two differ in the last bits only where the wrap adds a turn (⌊·⌋ ≠ 0; 2π is rounded).
    """
    if not isinstance(x, Expr) or x.op != "add":
        return None
    for y, turns in (x.args, x.args[::-1]):
        if isinstance(turns, Expr) and turns.op == "mul":
            c, f = turns.args if _is_constant(turns.args[0]) else turns.args[::-1]
            if _is_constant(c) and c == 2.0 * math.pi and isinstance(f, Expr) and f.op == "floor":
                return y
    return None


def _node(op: str, *args: Any) -> Any:
    if op in ("sin", "cos"):
        unwrapped = _unwrapped(args[0])
        if unwrapped is not None:
            return _node(op, unwrapped)
        shifted = _shifted(op, args[0])
        if shifted is not _NO_FOLD:
            return shifted
    folded = _fold(op, args)
    if folded is not _NO_FOLD:
        return folded
    graph = _GRAPH
    if graph is None:
        raise RuntimeError("an Expr was used outside compile.trace")
    key = (op, *(_key(a) for a in args))
    node = graph.nodes.get(key)
    if node is None:
        inputs = frozenset().union(*(a.inputs for a in args if isinstance(a, Expr)))
        node = Expr(op, args, len(graph.order), inputs)
        graph.nodes[key] = node
        graph.order.append(node)
    return node


def _binary(op: str, a: Any, b: Any) -> Any:
    return _node(op, a, b)


_NO_FOLD = object()


def _is_constant(value: Any) -> bool:
    return isinstance(value, Number)


def _snap(value: float) -> float:
    for exact in (0.0, 1.0, -1.0):
        if abs(value - exact) < SNAP_TOLERANCE:
            return exact
    return value


_CONSTANT_OPS: dict[str, Callable[..., Any]] = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "div": lambda a, b: a / b,
    "neg": lambda a: -a,
    "eq": lambda a, b: a == b,
    "ne": lambda a, b: a != b,
    "lt": lambda a, b: a < b,
    "gt": lambda a, b: a > b,
    "le": lambda a, b: a <= b,
    "ge": lambda a, b: a >= b,
    "or": lambda a, b: a or b,
    "sin": lambda a: _snap(math.sin(a)),
    "cos": lambda a: _snap(math.cos(a)),
    "floor": lambda a: float(math.floor(a)),
    "sqrt": math.sqrt,
    "exp": math.exp,
    "atan2": math.atan2,
    "atan": math.atan,
    "sign": lambda a: 1.0 if a > 0 else (-1.0 if a < 0 else 0.0),
    "and": lambda a, b: bool(a and b),
    "not": lambda a: not a,
    "abs": abs,
    "where": lambda c, a, b: a if c else b,
    "clip": lambda x, low, high: low if x < low else (high if x > high else x),
    "minimum": lambda a, b: a if a <= b else b,
    "maximum": lambda a, b: a if a >= b else b,
}


def _is_negative_constant(value: Any) -> bool:
    return _is_constant(value) and not isinstance(value, bool) and value < 0.0 and value != -1.0


def _is_doubled(value: Any) -> bool:
    return isinstance(value, Expr) and value.op == "add" and value.args[0] is value.args[1]


def _fold(op: str, args: tuple) -> Any:
    """The value of ``op(*args)`` if it is known at trace time (constants, identities), else ``_NO_FOLD``."""
    if all(_is_constant(a) for a in args):
        return _CONSTANT_OPS[op](*args)
    if op == "where" and _is_constant(args[0]):
        return args[1] if args[0] else args[2]
    if len(args) != 2:
        if op == "neg" and isinstance(args[0], Expr) and args[0].op == "neg":
            return args[0].args[0]
        return _NO_FOLD
    a, b = args
    neg_a = isinstance(a, Expr) and a.op == "neg"
    neg_b = isinstance(b, Expr) and b.op == "neg"
    # Signs moved outwards (exact in IEEE arithmetic: −(a b) = (−a) b, a + (−b) = a − b), so that
    # a − a and a + (−a) are seen as 0.
    if op in ("mul", "div") and (neg_a or neg_b) and not (neg_a and neg_b):
        return _node("neg", _node(op, a.args[0] if neg_a else a, b.args[0] if neg_b else b))
    if op in ("mul", "div") and neg_a and neg_b:
        return _node(op, a.args[0], b.args[0])
    # A negative constant factor as a sign outside (exact: rounding is symmetric), so that c x − (−c) x
    # and c x + (−c) x are seen as 2 c x and 0.
    if op in ("mul", "div") and _is_negative_constant(a) and isinstance(b, Expr):
        return _node("neg", _node(op, -a, b))
    if op in ("mul", "div") and _is_negative_constant(b) and isinstance(a, Expr):
        return _node("neg", _node(op, a, -b))
    if op == "mul" and (a == 0.5 if _is_constant(a) else False) and _is_doubled(b):
        return b.args[0]  # (x + x) / 2 = x exactly (below overflow)
    if op == "mul" and (b == 0.5 if _is_constant(b) else False) and _is_doubled(a):
        return a.args[0]
    if op == "add" and neg_b:
        return _node("sub", a, b.args[0])
    if op == "add" and neg_a:
        return _node("sub", b, a.args[0])
    if op == "sub" and neg_b:
        return _node("add", a, b.args[0])
    zero_a = _is_constant(a) and not isinstance(a, bool) and a == 0.0
    zero_b = _is_constant(b) and not isinstance(b, bool) and b == 0.0
    if op == "add":
        if zero_a:
            return b
        if zero_b:
            return a
    elif op == "sub":
        if zero_b:
            return a
        if zero_a:
            return _node("neg", b)
        if a is b:
            return 0.0
    elif op == "mul":
        if zero_a or zero_b:
            return 0.0
        if _is_constant(a) and a == 1.0 and not isinstance(a, bool):
            return b
        if _is_constant(b) and b == 1.0 and not isinstance(b, bool):
            return a
        if _is_constant(a) and a == -1.0:
            return _node("neg", b)
        if _is_constant(b) and b == -1.0:
            return _node("neg", a)
    elif op == "div":
        if zero_a:
            return 0.0
        if _is_constant(b) and b == 1.0:
            return a
    return _NO_FOLD


class TracerNamespace:
    """The array namespace of a trace: the functions the model calls, building ``Expr`` nodes.

    ``constant_namespace`` is what ``mobile_envs.wheels`` uses for constant angles (``math``
    elsewhere): here the tracer itself, so that constant sines and cosines are snapped.
    ``is_static(value)``: whether a value depends on no state (only on parameters), which lets
    a solve divide without a guard (a parameter-only determinant was checked at construction).
    """

    pi = math.pi

    def __init__(self) -> None:
        self.constant_namespace = self
        self.state_inputs: frozenset = frozenset()

    def is_static(self, value: Any) -> bool:
        return not isinstance(value, Expr) or not (value.inputs & self.state_inputs)


# The namespace's functions: name -> the node's operation (``_CONSTANT_OPS``' keys); each builds that node.
_TRACED_FUNCTIONS = {
    "sin": "sin", "cos": "cos", "floor": "floor", "sqrt": "sqrt", "exp": "exp", "arctan": "atan", "abs": "abs",
    "sign": "sign", "logical_not": "not", "arctan2": "atan2", "minimum": "minimum", "maximum": "maximum",
    "logical_and": "and", "where": "where", "clip": "clip",
}  # fmt: skip
for _name, _op in _TRACED_FUNCTIONS.items():
    setattr(TracerNamespace, _name, staticmethod(lambda *args, _op=_op: _node(_op, *args)))


TRACER = TracerNamespace()

_INFIX = {"add": "+", "sub": "-", "mul": "*", "div": "/", "eq": "==", "ne": "!=", "lt": "<", "gt": ">", "le": "<=",
          "ge": ">=",
          "or": "|"}  # fmt: skip
_CALLS = {op: f"xp.{name}" for name, op in _TRACED_FUNCTIONS.items()}  # op -> the call the code makes


def trace(
    function: Callable[..., Sequence[Any]], names: Sequence[str], state_names: Sequence[str] = ()
) -> tuple[list[Any], list[str]]:
    """Run ``function(TRACER, *symbols)`` (one symbol per name) and emit its outputs' code.

    Returns (outputs, source lines of the body); ``state_names`` are the inputs that vary
    along a trajectory (``TracerNamespace.is_static``).
    """
    global _GRAPH
    previous, _GRAPH = _GRAPH, _Graph()
    tracer_inputs = TRACER.state_inputs
    try:
        symbols = [_node_input(name) for name in names]
        TRACER.state_inputs = frozenset(state_names)
        outputs = list(function(TRACER, *symbols))
        return outputs, _emit(outputs, names)
    finally:
        _GRAPH = previous
        TRACER.state_inputs = tracer_inputs


def _node_input(name: str) -> Expr:
    graph = _GRAPH
    assert graph is not None
    node = Expr("input", (name,), len(graph.order), frozenset([name]))
    graph.nodes[("input", name)] = node
    graph.order.append(node)
    return node


def _emit(outputs: Sequence[Any], names: Sequence[str]) -> list[str]:
    """The body's lines: reachable nodes in trace order, shared ones assigned, single-use ones inlined."""
    uses: dict[int, int] = {}
    reachable: dict[int, Expr] = {}
    stack = [o for o in outputs if isinstance(o, Expr)]
    while stack:
        node = stack.pop()
        if node.index in reachable:
            continue
        reachable[node.index] = node
        for a in node.args:
            if isinstance(a, Expr):
                uses[a.index] = uses.get(a.index, 0) + 1
                stack.append(a)
    for o in outputs:
        if isinstance(o, Expr):
            uses[o.index] = uses.get(o.index, 0) + 2  # outputs are always assigned
    text: dict[int, str] = {}
    lines: list[str] = []

    def arg(value: Any) -> str:
        if isinstance(value, Expr):
            return text[value.index]
        if isinstance(value, float) and not math.isfinite(value):
            return f"float('{value!r}')"
        return repr(value)

    for index in sorted(reachable):
        node = reachable[index]
        if node.op == "input":
            text[index] = node.args[0]
            continue
        if node.op in _INFIX:
            code = f"({arg(node.args[0])} {_INFIX[node.op]} {arg(node.args[1])})"
        elif node.op == "neg":
            code = _negated_constant_factor(node.args[0], uses, arg) or f"(-{arg(node.args[0])})"
        else:
            code = f"{_CALLS[node.op]}({', '.join(arg(a) for a in node.args)})"
        if uses.get(index, 0) > 1:
            lines.append(f"    t{index} = {code}")
            text[index] = f"t{index}"
        else:
            text[index] = code
    lines.append(f"    return ({', '.join(arg(o) for o in outputs)},)")
    return lines


_TEMPORARY = re.compile(r"\bt\d+\b")


def _free_dead(lines: Sequence[str], returned: Sequence[str]) -> list[str]:
    """``lines`` (assignments ``    tN = code``) with ``del`` of each temporary after the line that reads it last,
    those the return reads (``returned``) kept. On numpy the arrays are then freed as soon as they are dead, so
    their memory is reused by the next ones instead of a new array per line (at N = 4096 rows a step's
    temporaries are megabytes, and fresh pages cost more than the arithmetic); the values are the same."""
    kept = {name for code in returned for name in _TEMPORARY.findall(code)}
    last: dict[str, int] = {}
    for i, line in enumerate(lines):
        target, _, code = line.partition(" = ")
        for name in _TEMPORARY.findall(code):
            last[name] = i
        last.setdefault(target.strip(), i)
    dead: dict[int, list[str]] = {}
    for name, i in last.items():
        if name not in kept:
            dead.setdefault(i, []).append(name)
    out: list[str] = []
    for i, line in enumerate(lines):
        out.append(line)
        if i in dead:
            out.append(f"    del {', '.join(sorted(dead[i], key=lambda n: int(n[1:])))}")
    return out


def _negated_constant_factor(value: Any, uses: dict[int, int], arg: Callable[[Any], str]) -> str | None:
    """−(c x) or −(x / c) written as (−c) x or x / (−c) (the same number, one operation less), when the
    product is used only there; else None. The graph keeps the sign outside (``_fold``) for its cancellations."""
    if not isinstance(value, Expr) or value.op not in ("mul", "div") or uses.get(value.index, 0) != 1:
        return None
    a, b = value.args
    symbol = _INFIX[value.op]
    if _is_constant(a) and not isinstance(a, bool) and value.op == "mul":
        return f"({arg(-a)} {symbol} {arg(b)})"
    if _is_constant(b) and not isinstance(b, bool):
        return f"({arg(a)} {symbol} {arg(-b)})"
    return None


_CACHE: dict[Any, tuple[Callable[..., tuple], str]] = {}


def compiled(key: Any, function: Callable[..., Sequence[Any]], names: Sequence[str],
             state_names: Sequence[str] = ()) -> Callable[..., tuple]:  # fmt: skip
    """``function`` traced over ``names`` and compiled to ``f(xp, *names) -> tuple`` (cached by ``key``)."""
    if key in _CACHE:
        return _CACHE[key][0]
    _, body = trace(function, names, state_names)
    body = [*_free_dead(body[:-1], body[-1:]), body[-1]]
    name = "compiled_model"
    source = f"def {name}(xp, {', '.join(names)}):\n" + "\n".join(body) + "\n"
    namespace: dict[str, Any] = {}
    exec(compile(source, f"<mobile_envs.compile {len(_CACHE)}>", "exec"), namespace)
    _CACHE[key] = (namespace[name], source)
    return namespace[name]


def source(key: Any) -> str:
    """The Python source of the function compiled under ``key``."""
    return _CACHE[key][1]


class Kernel:
    """A function compiled by ``compile_groups``: ``function(xp, *groups) -> list of output groups``.

    Attributes:
        function: the compiled function; each argument a sequence (one group of inputs), each
            result a list (one group of outputs).
        source: its Python source.
        static: per output group, per output, whether it depends on no dynamic input (a constant
            or a function of the parameter groups alone: a Python number where those are).
        used: per input group, the indices the outputs read (the others are never looked at).
    """

    def __init__(self, function: Callable[..., Any], source: str, static: list[list[bool]], used: list[list[int]]):
        self.function, self.source, self.static, self.used = function, source, static, used


def compile_groups(
    function: Callable[..., Sequence[Sequence[Any]]], sizes: Sequence[int], dynamic: Sequence[bool],
    name: str = "kernel", known: Sequence[tuple[str, tuple[int, int], tuple[int, int]]] = (),
) -> Kernel:  # fmt: skip
    """Trace ``function(TRACER, *groups)`` (group g: ``sizes[g]`` symbols) and compile it (module docstring).

    ``dynamic[g]``: whether group g varies along a trajectory (``TracerNamespace.is_static``).
    ``known``: (op, (g, i), (h, j)): the input h_j is op(input g_i) (``"sin"`` or ``"cos"``), given
    by the caller, so that the function reads it where it calls op on g_i instead of computing it.
    Raises what the traced function raises (a model that branches on a traced value: TypeError).
    """
    global _GRAPH
    previous, _GRAPH = _GRAPH, _Graph()
    tracer_inputs = TRACER.state_inputs
    try:
        groups = [tuple(_node_input(f"g{g}_{i}") for i in range(size)) for g, size in enumerate(sizes)]
        for op, (g, i), (h, j) in known:
            _GRAPH.nodes[(op, _key(groups[g][i]))] = groups[h][j]
        TRACER.state_inputs = frozenset(f"g{g}_{i}" for g, size in enumerate(sizes) if dynamic[g] for i in range(size))
        outputs = [list(group) for group in function(TRACER, *groups)]
        flat = [o for group in outputs for o in group]
        lines = _emit(flat, [])
        dynamic_names = TRACER.state_inputs
    finally:
        _GRAPH = previous
        TRACER.state_inputs = tracer_inputs
    # the return line lists every output flat: regroup it
    values = _split_return(lines.pop())
    used_names = {n for line in lines for n in _input_names(line)} | {n for v in values for n in _input_names(v)}
    used = [[i for i in range(size) if f"g{g}_{i}" in used_names] for g, size in enumerate(sizes)]
    prologue = [f"    g{g}_{i} = G{g}[{i}]" for g, indices in enumerate(used) for i in indices]
    returned, start = [], 0
    for group in outputs:
        returned.append("[" + ", ".join(values[start : start + len(group)]) + "]")
        start += len(group)
    args = ", ".join(f"G{g}" for g in range(len(sizes)))
    lines = _free_dead(lines, returned)
    source = f"def {name}(xp, {args}):\n" + "\n".join([*prologue, *lines, f"    return [{', '.join(returned)}]"])
    source += "\n"
    namespace: dict[str, Any] = {}
    exec(compile(source, f"<mobile_envs.compile {name}>", "exec"), namespace)
    static = [[not (isinstance(o, Expr) and o.inputs & dynamic_names) for o in group] for group in outputs]
    return Kernel(namespace[name], source, static, used)


def _split_return(line: str) -> list[str]:
    """The expressions of ``_emit``'s return line ``    return (a, b, ...,)``, split at top-level commas."""
    body = line.strip()[len("return (") : -1]
    parts, depth, current = [], 0, []
    for char in body:
        if char in "([":
            depth += 1
        elif char in ")]":
            depth -= 1
        if char == "," and depth == 0:
            parts.append("".join(current).strip())
            current = []
        else:
            current.append(char)
    if "".join(current).strip():
        parts.append("".join(current).strip())
    return parts


def _input_names(code: str) -> set[str]:
    return set(re.findall(r"\bg\d+_\d+\b", code))
