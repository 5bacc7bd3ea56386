"""The symptom memory of the diagnosis: per spool direction, the most deflected residuals since detection.

With the open-edge models of :mod:`.parity`, a fault shows in a residual only
if it enters the model that residual uses in the current spool direction, so
the fault-symptom table holds one pattern per direction (docs/core.md,
"Direction-resolved table"). Once a fault is detected, the memory keeps per
direction (0 extending, 1 retracting) the most deflected normalised value of
each residual (signed) seen while the spool has kept that direction for at
least ``settle`` samples:

* ``memS[d]`` of the short window, and ``mem[d]`` its copy at the last change
  (what the rules read);
* ``memL[d]`` of the long window, only while the long window lies wholly in
  that direction (``seenL[d]``).

The memberships of a memory (:func:`~faultmanager.symptoms.memberships5` of
each value) change only when the memory changes, so they are kept beside it
(``mus``, ``musL``: per direction the five memberships of each residual, or
None for a direction not yet seen), and so is whether a seen direction
raised a symptom at all (``hit``, ``hitL``: some |z| > 1). A seen direction
without a symptom shows the fault too weakly for the table's strong entries
(the rules relax them there).
"""

from .symptoms import N_RES, memberships5

Mus = tuple[
    list[tuple[float, float, float, float, float]] | None, list[tuple[float, float, float, float, float]] | None
]


class DirectionMemory:
    """Per-direction extremes of the short and the long window (see the module docstring)."""

    def __init__(self, w: float) -> None:
        self.w = float(w)
        self.reset()

    def reset(self) -> None:
        """Forget everything (a detection that cleared, without latch)."""
        self.mem = [[0.0] * N_RES, [0.0] * N_RES]
        self.memS = [[0.0] * N_RES, [0.0] * N_RES]
        self.memL = [[0.0] * N_RES, [0.0] * N_RES]
        self.seen = [False, False]
        self.seenL = [False, False]
        self.mus: Mus | None = None  # None: never computed (the first detected sample does)
        self.hit = [False, False]
        self.musL: Mus = (None, None)
        self.hitL = [False, False]
        #: counts the changes of the memberships above (and resets): whatever is derived from them
        #: only (the rule degrees of the memory) is valid while it stays the same
        self.version = getattr(self, "version", 0) + 1

    @property
    def any_seen(self) -> bool:
        return self.seen[0] or self.seen[1]

    def update(self, direction: int, zm: list[float], zL: list[float] | None, long_patterns: bool) -> bool:
        """Memorise one detected sample. ``direction``: 0/1, or -1 (none: nothing memorised);
        ``zm``: the short window's normalised residuals; ``zL``: the long window's, or None
        when the long window does not lie wholly in this direction. ``long_patterns``: the long
        memory is read against a table of its own (its memberships are kept). Returns whether
        the short memory's memberships changed."""
        changed = self.mus is None
        if direction >= 0:
            mem = self.memS[direction]
            for i in range(N_RES):
                if abs(zm[i]) > abs(mem[i]):
                    mem[i] = zm[i]
                    changed = True
            if zL is not None:
                self._update_long(direction, zL, long_patterns)
            if not self.seen[direction]:
                self.seen[direction] = True
                changed = True
            if changed:
                self.mem[direction] = self.memS[direction][:]
        if changed:
            w = self.w
            self.mus = tuple([memberships5(v, w) for v in self.mem[dd]] if self.seen[dd] else None for dd in (0, 1))  # type: ignore[assignment]
            self.hit = [self.seen[dd] and max(abs(v) for v in self.mem[dd]) > 1.0 for dd in (0, 1)]
            self.version += 1
        return changed

    def _update_long(self, direction: int, zL: list[float], long_patterns: bool) -> None:
        mem = self.memL[direction]
        changed = not self.seenL[direction]
        self.seenL[direction] = True
        for i in range(N_RES):
            if abs(zL[i]) > abs(mem[i]):
                mem[i] = zL[i]
                changed = True
        if changed and long_patterns:
            w = self.w
            self.musL = tuple([memberships5(v, w) for v in self.memL[dd]] if self.seenL[dd] else None for dd in (0, 1))  # type: ignore[assignment]
            self.hitL = [self.seenL[dd] and max(abs(v) for v in self.memL[dd]) > 1.0 for dd in (0, 1)]
            self.version += 1
