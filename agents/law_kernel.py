"""A controller's ``act``, traced once into one straight-line function: what ``predict`` calls.

``Controller.act`` (``agents.base``) stays the definition of every law, and the code that runs
under ``jax.jit``. Interpreted at every call it costs a few hundred Python operations (the
nominal table's view, the IKM's rows per wheel, the law's named tuples): on one observation
several times the env's step. ``LawKernel`` traces it **once** per controller
and parameter structure with ``mobile_envs.compile.compile_groups`` (the tracer of the robot
models: constants folded, the gains and the table's angles among them, common subexpressions
shared, trivial operations dropped) into

    actions, state' = kernel(xp, fields, params, state)

of three flat groups: the observation's entries in layout order (saturated inside, as ``act``
does: ``xp.clip(entry, −bound, bound)``, and only the entries the law reads are looked at), the
nominal parameters' leaves (``mobile_envs.step_kernel.flatten``: the fields of the parameter
dataclass but its table, so per-row values, the benchmark's ε per row, need no new trace), and
the law's state leaves. Python floats (``mobile_envs.backend.scalar``) and numpy arrays run the
same generated code, in the same order, so the float path (one observation) and the numpy path
(a batch) still give the same bits.

The gains, the bounds and dt are constants of the kernel, read at the first ``predict``: a
controller's gains are set at construction (``configure``), and new gains mean a new controller
(as ``mobile-envs tune`` makes one per trial).

The numbers are ``act``'s but for the exceptions ``mobile_envs.compile`` names (the sign of a
zero that x + 0 would have set; a sine of a wrapped angle). A law the tracer cannot follow (a
Python branch on a traced value, a function the tracer lacks) has no kernel (``build`` returns
None) and ``predict`` interprets ``act`` as before.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mobile_envs import compile as compiler
from mobile_envs.backend import scalar
from mobile_envs.step_kernel import TreeCode, flatten, unflatten


class LawKernel:
    """``controller.act`` compiled for the parameters and state shaped like ``params`` and ``state``.

    Attributes:
        function: ``function(xp, fields, param_leaves, state_leaves) -> [actions, state_leaves]``.
        source: its Python source (``print(kernel.source)`` shows what a law computes).
        state_template: the state tree the leaves are put back into.
        constant_state: per state leaf, whether it is a constant (a Python value on every backend).
    """

    def __init__(self, controller: Any, params: Any, state: Any) -> None:
        self.state_template = state
        param_leaves, state_leaves = flatten(params), flatten(state)
        names, bounds = controller.layout.names, controller._bounds
        m = controller.n_actions

        def traced(xp: Any, fields: Any, param_values: Any, state_values: Any) -> list[list[Any]]:
            model = unflatten(params, iter(param_values))
            own = unflatten(state, iter(state_values))
            bounded = {name: xp.clip(value, -bound, bound) for name, value, bound in zip(names, fields, bounds,
                                                                                           strict=True)}  # fmt: skip
            *actions, after = controller._act_bounded(xp, model, bounded, own)
            return [list(actions), flatten(after)]

        kernel = compiler.compile_groups(
            traced, [len(names), len(param_leaves), len(state_leaves)], [True, False, True], name="law_kernel"
        )
        if len(kernel.static[0]) != m:
            raise ValueError(f"the law returned {len(kernel.static[0])} actions, the robot has {m}")
        self.function, self.source = kernel.function, kernel.source
        self.constant_state = kernel.static[1]
        self._state_code, self._params_code = TreeCode(state), TreeCode(params)
        self._params_leaves: tuple[Any, list[Any]] = (None, [])  # (params, its leaves): the last call's

    @classmethod
    def build(cls, controller: Any, params: Any, state: Any) -> LawKernel | None:
        """The kernel, or None when the law cannot be traced (module docstring)."""
        try:
            return cls(controller, params, state)
        except (TypeError, AttributeError, KeyError, IndexError, ValueError):
            return None

    def __call__(self, xp: Any, fields: Any, params: Any, state: Any, rows: int | None = None) -> tuple[list, Any]:
        """(actions, state) of one call: ``fields`` the observation's entries in layout order (floats, or the
        rows of a (k, N) array), ``rows`` N for the numpy path (constant state leaves are broadcast to it)."""
        actions, leaves = self.function(xp, fields, self._leaves_of(params), self._state_code.flatten(state))
        if rows is not None:
            leaves = [np.full(rows, leaf) if constant else leaf
                      for leaf, constant in zip(leaves, self.constant_state, strict=True)]  # fmt: skip
        return actions, self._state_code.unflatten(leaves)

    def _leaves_of(self, params: Any) -> list[Any]:
        """``params``' leaves, kept while the object is the same (as a rule from call to call)."""
        if self._params_leaves[0] is not params:
            self._params_leaves = (params, self._params_code.flatten(params))
        return self._params_leaves[1]

    def over_rows(self, rows: list[list[float]], params: Any, state: Any) -> tuple[Any, Any]:
        """(actions (N, m) float64, state) of a small batch, each row on Python floats (the numpy path's bits:
        ``mobile_envs.backend.scalar``), for ``params`` whose fields are floats or (N,) arrays (one value per row:
        the benchmark's ε per row) and a state of (N,) arrays."""
        param_leaves, n = self._leaves_of(params), len(rows)
        per_row = [j for j, leaf in enumerate(param_leaves) if type(leaf) is not float]
        param_columns = [np.broadcast_to(param_leaves[j], (n,)).tolist() for j in per_row]
        columns = [np.broadcast_to(leaf, (n,)).tolist() for leaf in self._state_code.flatten(state)]
        actions, after = [], []
        for j, values in enumerate(rows):
            row_params = param_leaves
            if per_row:
                row_params = list(param_leaves)
                for k, column in zip(per_row, param_columns, strict=True):
                    row_params[k] = column[j]
            action, leaves = self.function(scalar, values, row_params, [column[j] for column in columns])
            actions.append(action)
            after.append(leaves)
        stacked = [np.array(column) for column in zip(*after, strict=True)] if columns else []
        return np.array(actions, dtype=np.float64), self._state_code.unflatten(stacked)
