"""An env's whole step, fused into one compiled function of flat inputs: what both shells call.

``TrackingTask``'s functions (``transition``, ``track``, ``observation``, ``reward``,
``terminal``, ``truncated``, ``info_fields``) stay the definition of the task, the JAX env's
code and the shells' reset path. Called one after the other they cost a few dozen Python calls
and tuples per step (the single env) or a few hundred numpy calls and temporaries (the vector
env). ``StepKernel`` traces the sequence once (``mobile_envs.compile.compile_groups``), on the
task's configuration, into one function

    leaves', entries, (r, terminated, truncated), info = kernel(xp, leaves, action, params, noise)

of the state's leaves (``flatten``), the action, the parameters' leaves and the observation's
noise σ z: the operations the functions do, in their order, with each value computed once
(CSE: the step's and the tracking's common sines), the trivial ones (x · 1, x + 0, a zero
plant effect) dropped, and only the entries the outputs read looked at. Python floats
(``backend.scalar``) and numpy arrays run the same code, so the single env and a vector env
stay bit-identical.

The step reads cos and sin of the state's angles (θ, a steering angle β) where the robot's
integrator does: the previous step computed them already, for the tracking and the measured
velocities, so the kernel returns them and takes them back (``trig``; after a reset the shells
compute them from the state).

The numbers are those of the functions called one by one, with two exceptions of the last
bits: the sine and cosine of an angle just wrapped to (−π, π] are those of the angle before
the wrap (``compile``'s periodicity rule; they differ only in the steps where the wrap adds a
turn, by the rounding of 2π), and the trivial operations are dropped (x + 0 keeps the sign
of a zero x, which −0 + 0 would not).

Kernels are cached by what they are traced from (the task's configuration, the parameters'
structure), so a second env of the same configuration does not trace again. The kernel is
rebuilt when the parameters are set (``env.params = ...``): it reads their
structure, not their values, except that an RK4 robot's sub-step count (read from the
actuator limits) is checked to be the one traced. A task whose functions cannot be traced (a
user reference that calls numpy itself, a model that branches on a value) has no kernel
(``build`` returns None) and the shells call the functions one by one.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

from mobile_envs import compile as compiler
from mobile_envs.params import replace_unchecked


def flatten(tree: Any) -> list[Any]:
    """The leaves of a tree of (named) tuples and parameter dataclasses (a ``WheeledParams``' table is not one)."""
    if isinstance(tree, tuple):
        return [leaf for child in tree for leaf in flatten(child)]
    if dataclasses.is_dataclass(tree) and not isinstance(tree, type):
        return [getattr(tree, field.name) for field in dataclasses.fields(tree) if field.name != "table"]
    return [tree]


def unflatten(template: Any, leaves: Iterator[Any]) -> Any:
    """The tree shaped like ``template`` whose leaves are the next values of ``leaves`` (``flatten``'s inverse)."""
    if isinstance(template, tuple):
        children = [unflatten(child, leaves) for child in template]
        return type(template)(*children) if hasattr(template, "_fields") else type(template)(children)
    if dataclasses.is_dataclass(template) and not isinstance(template, type):
        names = [field.name for field in dataclasses.fields(template) if field.name != "table"]
        return replace_unchecked(template, {name: next(leaves) for name in names})
    return next(leaves)


class TreeCode:
    """``flatten`` and ``unflatten`` for trees shaped like ``template``, generated once as straight-line code.

    The shells flatten the state and rebuild it at every step: the generic functions walk the tree
    (a few microseconds of ``isinstance`` calls); these index it directly.
    """

    def __init__(self, template: Any) -> None:
        namespace: dict[str, Any] = {"_replace": replace_unchecked}
        paths: list[str] = []

        def build(node: Any, path: str) -> str:
            if isinstance(node, tuple):
                parts = [build(child, f"{path}[{i}]") for i, child in enumerate(node)]
                if hasattr(node, "_fields"):
                    name = f"_c{len(namespace)}"
                    namespace[name] = type(node)
                    return f"{name}({', '.join(parts)})"
                return f"({''.join(part + ', ' for part in parts)})"
            if dataclasses.is_dataclass(node) and not isinstance(node, type):
                names = [field.name for field in dataclasses.fields(node) if field.name != "table"]
                name = f"_c{len(namespace)}"
                namespace[name] = node
                values = ", ".join(f"{n!r}: {build(getattr(node, n), f'{path}.{n}')}" for n in names)
                return f"_replace({name}, {{{values}}})"
            paths.append(path)
            return f"leaves[{len(paths) - 1}]"

        rebuilt = build(template, "tree")
        source = (
            f"def flatten(tree):\n    return [{', '.join(paths)}]\n\ndef unflatten(leaves):\n    return {rebuilt}\n"
        )
        exec(compile(source, "<mobile_envs.step_kernel tree>", "exec"), namespace)
        self.flatten: Any = namespace["flatten"]
        self.unflatten: Any = namespace["unflatten"]
        self.size = len(paths)


class StepKernel:
    """One env step of ``task`` as a compiled function (module docstring).

    Attributes:
        function: ``function(xp, leaves, action, params, noise, trig) -> [leaves', entries, (r,
            terminated, truncated), info, trig']``, each argument a sequence: the state's leaves
            (``flatten(state)``), the action's entries, ``flatten(params)``, the noise σ z
            (empty without noise) and cos, sin of the state's ``angles`` (``trig``); each result
            a list.
        angles: the indices (among the state's leaves) of the robot's angles (θ, β, ...) whose
            sine and cosine the step reads: the previous step computed them (of the angle after
            the step), so the shells pass them back (``trig`` after a reset).
        state_static: per state leaf, whether the kernel returns it as a number (not of the
            state's shape), to be broadcast by a vector shell.
        info_keys: the info fields' names, in order, with their sizes (None: one value, k: a
            tuple of k values, which the info leaves list one after the other).
        source: the generated code.
    """

    def __init__(self, task: Any, state: Any, params: Any, angles: tuple[int, ...] | None = None) -> None:
        self.task = task
        self.state_template, self.params_template = state, params
        if angles is None:  # first every angle of the robot's state, then those whose sine the step reads
            everything = tuple(range(2, len(task.robot.State._fields)))
            read = StepKernel(task, state, params, everything).used_trig
            angles = tuple(i for k, i in enumerate(everything) if 2 * k in read or 2 * k + 1 in read)
        self.angles = angles
        sizes = [len(flatten(state)), task.robot.n_actions, len(flatten(params)), 0, 2 * len(angles)]
        if task.observation_noise > 0.0:
            sizes[3] = task.noise_size
        info_keys: list[tuple[str, int | None]] = []
        known = [(op, (0, i), (4, 2 * k + m)) for k, i in enumerate(angles) for m, op in enumerate(("cos", "sin"))]

        def step(xp: Any, leaves: tuple, action: tuple, params_leaves: tuple, noise: tuple, trig: tuple) -> list:
            state = unflatten(self.state_template, iter(leaves))
            params = unflatten(self.params_template, iter(params_leaves))
            new = task.transition(xp, params, state, action)
            tracking = task.track(xp, params, new)
            entries = task.observation(xp, params, new, tracking, noise if sizes[3] else None)
            ends = (task.reward(xp, params, new, tracking), task.terminal(xp, params, new, tracking),
                    task.truncated(xp, params, new))  # fmt: skip
            info = task.info_fields(xp, params, new, tracking)
            info_keys[:] = [(key, len(value) if isinstance(value, tuple) else None) for key, value in info.items()]
            new_leaves = flatten(new)
            new_trig = [f(new_leaves[i]) for i in angles for f in (xp.cos, xp.sin)]
            return [new_leaves, list(entries), list(ends), flatten(tuple(info.values())), new_trig]

        kernel = compiler.compile_groups(step, sizes, [True, True, False, True, True], "step_kernel", known)
        self.function = kernel.function
        self.source = kernel.source
        self.tree = TreeCode(state)  # the state's flatten and unflatten, as straight-line code
        self.state_static = kernel.static[0]
        self.entries_static = kernel.static[1] if any(kernel.static[1]) else None
        self.info_static = kernel.static[3] if any(kernel.static[3]) else None
        self.used_trig = set(kernel.used[4])
        self.info_keys = tuple(info_keys)

    def trig(self, xp: Any, leaves: list[Any]) -> list[Any]:
        """cos and sin of the state's angles the step reads them of (``angles``), from the state's leaves: the
        kernel's last argument after a reset (its last result after a step)."""
        return [f(leaves[i]) for i in self.angles for f in (xp.cos, xp.sin)]

    def __reduce__(self) -> tuple:
        """Pickled as what it is traced from (the generated function is made again when unpickled)."""
        return StepKernel, (self.task, self.state_template, self.params_template, self.angles)

    @classmethod
    def build(cls, task: Any, state: Any, params: Any) -> StepKernel | None:
        """The kernel of ``task`` for states like ``state`` and parameters like ``params``; None if the task's
        functions cannot be traced, or if its RK4 sub-step count at ``params`` is not the one a trace sees."""
        robot = task.robot
        if task.integrator_name == "rk4":
            traced = robot.substeps(task.dt, robot.defaults)  # a traced limit reads the defaults
            if robot.substeps(task.dt, params.robot) != traced:
                return None
        key = _cache_key(task, params)
        if key is not None and key in _KERNELS:
            return _KERNELS[key]
        try:
            kernel = cls(task, state, params)
        except (TypeError, ValueError, AttributeError, NotImplementedError, IndexError, KeyError):
            return None
        if key is not None:
            if len(_KERNELS) >= MAX_CACHED:
                _KERNELS.pop(next(iter(_KERNELS)))
            _KERNELS[key] = kernel
        return kernel


MAX_CACHED = 64
_KERNELS: dict[Any, StepKernel] = {}


def _cache_key(task: Any, params: Any) -> Any:
    """What a kernel is traced from: the task's whole configuration (its pickle) and the parameters'
    structure (their leaves' values are arguments); None for a task that does not pickle (no cache)."""
    import pickle

    def structure(tree: Any) -> Any:
        if isinstance(tree, tuple):
            return (type(tree), tuple(structure(child) for child in tree))
        if dataclasses.is_dataclass(tree) and not isinstance(tree, type):
            return (type(tree), tuple(f.name for f in dataclasses.fields(tree)), getattr(tree, "table", None))
        return None

    try:
        config = {k: v for k, v in vars(task).items() if k not in ("action_space", "observation_space")}  # RNGs
        return type(task), pickle.dumps(config), structure(params)
    except Exception:  # a user reference with a closure, ...: traced for this env alone
        return None
