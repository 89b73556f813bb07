"""Planning in the abstract belief space (dissertation §6.3.1, eq. 6.1–6.2).

An abstract belief is x_S = (s, L): an abstract state and the set of its contaminated
components, here a bitmask over the labels of s. A transition (s → s′, ρ) stored in M moves
L to L′ = {j | ∃ i ∈ L, (i, j) ∈ ρ} (eq. 6.1); every ρ stored for (s, s′) is tried, as the
text requires. Labels are defined up to the monodromy group H_s (see :mod:`.abstraction`):
inside s the pursuers can turn L into any g(L), g ∈ H_s, without crossing a boundary, so a
belief is kept as the smallest member of its H_s-orbit and transitions are tried from every
member. Breadth-first search returns a plan with the fewest abstract transitions, or None
when every reachable abstract belief has been expanded without reaching L = ∅ — a proof
that N pursuers do not suffice.

>>> import networkx as nx
>>> from coordinator.pursuit.graph import PursuitGraph
>>> from coordinator.pursuit.partition import partition_forward_search
>>> ab = partition_forward_search(PursuitGraph.from_networkx(nx.cycle_graph(5)), 2)
>>> plan = plan_abstract(ab, (0, 0))
>>> plan is not None and plan.steps[-1].post == 0
True
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from .abstraction import Abstraction
from .graph import bits

__all__ = ["AbstractPlan", "AbstractStep", "Orbits", "apply_rho", "plan_abstract"]


@dataclass(frozen=True)
class AbstractStep:
    """One abstract transition: from (state, pre) through ρ ``rho`` to (target, post)."""

    state: int
    pre: int
    target: int
    rho: int
    post: int


@dataclass(frozen=True)
class AbstractPlan:
    """π_S: start belief and the transitions to L = ∅; ``beliefs`` counts the search."""

    start_state: int
    start_labels: int
    steps: tuple[AbstractStep, ...]
    beliefs: int


def apply_rho(rho: Sequence[int], labels: int) -> int:
    """Eq. 6.1: image of a label set under ρ given as per-label target masks."""
    out = 0
    while labels:
        low = labels & -labels
        out |= rho[low.bit_length() - 1]
        labels ^= low
    return out


class Orbits:
    """H_s-orbits of label sets, memoised; trivial groups cost nothing."""

    def __init__(self, ab: Abstraction) -> None:
        self.gens = ab.generators
        self.memo: dict[tuple[int, int], tuple[int, ...]] = {}

    def orbit(self, state: int, labels: int) -> tuple[int, ...]:
        gens = self.gens.get(state)
        if not gens:
            return (labels,)
        key = (state, labels)
        got = self.memo.get(key)
        if got is not None:
            return got
        seen = {labels}
        todo = [labels]
        while todo:
            cur = todo.pop()
            for g in gens:
                img = 0
                for i in bits(cur):
                    img |= 1 << g[i]
                if img not in seen:
                    seen.add(img)
                    todo.append(img)
        out = tuple(sorted(seen))
        for m in out:
            self.memo[(state, m)] = out
        return out

    def canon(self, state: int, labels: int) -> int:
        return self.orbit(state, labels)[0] if self.gens.get(state) else labels


def plan_abstract(ab: Abstraction, start: Sequence[int], *, max_beliefs: int | None = None) -> AbstractPlan | None:
    """Breadth-first search over abstract beliefs from p_I = ``start`` (all contaminated).

    Parameters
    ----------
    ab : Abstraction
    start : sequence of int
        Initial configuration p_I.
    max_beliefs : int, optional
        Give up (return None) after this many abstract beliefs.

    Returns
    -------
    AbstractPlan or None
        None when no abstract belief with L = ∅ is reachable (N too small).
    """
    s0 = ab.state_of(tuple(start))
    k0 = int(ab.k[s0])
    l0 = (1 << k0) - 1
    orbits = Orbits(ab)
    start_key = (s0, orbits.canon(s0, l0))
    parent: dict[tuple[int, int], tuple[tuple[int, int], AbstractStep] | None] = {start_key: None}
    goal = start_key if l0 == 0 else None
    queue = deque([start_key])
    rhos, trans = ab.rhos, ab.transitions
    while queue and goal is None:
        key = queue.popleft()
        s, lab = key
        for pre in orbits.orbit(s, lab):
            for s2, r in trans[s]:
                post = apply_rho(rhos[r], pre)
                k2 = (s2, orbits.canon(s2, post))
                if k2 in parent:
                    continue
                parent[k2] = (key, AbstractStep(s, pre, s2, r, post))
                if post == 0:
                    goal = k2
                    break
                queue.append(k2)
            if goal is not None:
                break
        if max_beliefs is not None and len(parent) > max_beliefs:
            return None
    if goal is None:
        return None
    steps = []
    cur = parent[goal]
    while cur is not None:
        prev, step = cur
        steps.append(step)
        cur = parent[prev]
    return AbstractPlan(s0, l0, tuple(reversed(steps)), len(parent))
