"""Composition of equation terms (plugins of the ``term`` family) for the engine's pair loop.

``compose_terms(terms, ctx, w, grad_factor)`` checks the chosen terms, lays out the per-particle
fields they own, calls each term's ``build`` and folds the results into one :class:`TermChain` of
``@njit(inline="always")`` functions: two closures are combined into one that calls both, and that
one with the next, so that numba inlines the whole chain into the engine's loop.  Constants stay
frozen in each term's closures; a term that is not chosen leaves nothing in the compiled code, and
with no term at all the engine's flags (``active``, ``finish``, ``prepass``) are False and its
branches on them fold away.

Accumulation, per fluid particle i (what makes a term bit-identical to the same formula written in
the loop by hand):

* a term without ``finish`` adds its pair contributions straight into the loop's running sums
  ``(drho, ax, ay, az, ux, uy, uz)``, after the built-in pair terms of the same pair;
* a term with ``finish`` sums its pair contributions into 7 private floats; after the pair loop its
  ``finish`` turns them into contributions that are added to drho, to the acceleration after
  gravity, and to the position correction (the first position contribution is assigned, not added
  to 0, when no term adds to the running sum).

The state passed along the chain is one flat tuple of floats, ``st = (drho, ax, ay, az, ux, uy, uz)
+ private sums``: numba's parfor array analysis rejects tuples of tuples inside prange loops, so
every link slices the flat tuple with constant bounds instead of nesting.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import reduce
from typing import Callable

from numba import njit

from sphframe.interfaces import RATES, FieldSpec, PrePass, Term, TermEnv, TermFunctions
from sphframe.core.particles import FLUID
from sphframe.registry import plugin_code

#: snapshot datasets a term-owned field may not be named after
RESERVED_FIELDS = frozenset({"pos", "vel", "rho", "pressure", "pid", "kind", "mass"})


@dataclass(frozen=True)
class FieldSlot:
    """Where a term-owned field lives: rows ``row .. row + components - 1`` of ``fields``."""

    name: str
    row: int
    components: int
    initial: float
    save: bool


@dataclass(frozen=True)
class TermChain:
    """The chosen terms, folded (see the module docstring).  ``st`` is the flat state
    ``(drho, ax, ay, az, ux, uy, uz) + ts``, ``ts = init()`` the private sums; ``ps`` the pre-pass
    accumulator."""

    pair: Callable  # (st, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields) -> st
    init: Callable  # () -> ts
    finish: Callable  # (st, i, P, fields) -> st; st[:7] enter as (drho, ax + gx, ..., ux, uy, uz)
    pre_pair: Callable  # (ps, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields) -> ps
    pre_init: Callable  # () -> ps
    pre_store: Callable  # (i, ps, P, fields) -> None
    active: bool  # some term has pair functions
    on_walls: bool  # ... acting on pairs with wall and paddle particles
    finishing: bool  # some term has a finish
    prepass: bool  # some term has a pre-pass
    prepass_on_walls: bool
    position: bool  # some term contributes to ``position`` (the integrators add sim.rates.xsph)
    fields: tuple[FieldSlot, ...]

    @property
    def n_rows(self) -> int:
        return sum(f.components for f in self.fields)


# ---- placeholders (type-consistent, so that unused branches compile whether pruned or not) ------
@njit(inline="always")
def _no_pair(st, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
    return st


@njit(inline="always")
def _no_state():
    return ()


@njit(inline="always")
def _no_finish(st, i, P, fields):
    return st


@njit(inline="always")
def _no_pre_pair(ps, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
    return ps


@njit(inline="always")
def _no_store(i, ps, P, fields):
    pass


@njit(inline="always")
def _zero1(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
    return 0.0


@njit(inline="always")
def _zero3(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
    return 0.0, 0.0, 0.0


# ---- layout and checks ----------------------------------------------------------------------------
def field_layout(terms, dim: int, registry=None) -> tuple[FieldSlot, ...]:
    """The rows of the ``fields`` array, in the order of the terms and of their FieldSpecs."""
    slots, row, owner = [], 0, {}
    for term in terms:
        with plugin_code(term, "fields()", registry):
            specs = tuple(term.fields(dim))
            for spec in specs:
                if not isinstance(spec, FieldSpec):
                    raise TypeError(f"fields() must return FieldSpec items, got {spec!r}")
                if not spec.name.isidentifier() or spec.name in RESERVED_FIELDS:
                    raise ValueError(f"field name {spec.name!r} must be an identifier other than "
                                     f"{', '.join(sorted(RESERVED_FIELDS))}")
                if spec.name in owner:
                    raise ValueError(f"field {spec.name!r} is owned by term {owner[spec.name]!r} already")
                if not (isinstance(spec.components, int) and 1 <= spec.components <= 64):
                    raise ValueError(f"field {spec.name!r}: components must be an int in 1..64")
        for spec in specs:
            owner[spec.name] = term.type_name
            slots.append(FieldSlot(spec.name, row, spec.components, float(spec.initial), bool(spec.save)))
            row += spec.components
    return tuple(slots)


def _check(term, fns) -> tuple[bool, bool, bool]:
    """The declared rates as flags (continuity, momentum, position); raise if the term's pieces do
    not match what it declares."""
    rates = tuple(term.rates)
    unknown = [r for r in rates if r not in RATES]
    if unknown:
        raise ValueError(f"rates {unknown} unknown: use {', '.join(RATES)}")
    if term.pairs not in ("fluid", "all"):
        raise ValueError(f"pairs = {term.pairs!r}: use 'fluid' or 'all'")
    if not isinstance(fns, TermFunctions):
        raise TypeError(f"build() must return a TermFunctions, got {type(fns).__name__}")
    for rate in RATES:
        given = getattr(fns, rate) is not None
        if given and rate not in rates:
            raise ValueError(f"build() gives a {rate} pair function but rates = {rates} does not name it")
        if rate in rates and not given and fns.finish is None:
            raise ValueError(f"rates names {rate} but build() gives neither a {rate} pair function nor a finish")
    if fns.prepass is not None and not isinstance(fns.prepass, PrePass):
        raise TypeError("prepass must be a PrePass")
    return tuple(r in rates for r in RATES)


# ---- one term --------------------------------------------------------------------------------------
def _wrap_pair(fns, on_walls: bool, private: int | None):
    """The term's pair functions as a chain link ``st -> st``: they add to the shared sums
    ``st[0:7]``, or, for a term with a finish, to its private sums ``st[7 + private:14 + private]``."""
    C, M, U = fns.continuity is not None, fns.momentum is not None, fns.position is not None
    cont = fns.continuity or _zero1
    mom = fns.momentum or _zero3
    adv = fns.position or _zero3
    ALL = on_walls
    LO = 0 if private is None else 7 + private
    HI = LO + 7

    @njit(inline="always")
    def pair(st, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
        if not ALL and kj != FLUID:
            return st
        dr, ax, ay, az, ux, uy, uz = st[LO:HI]
        if C:
            dr += cont(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields)
        if M:
            fx, fy, fz = mom(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields)
            ax += fx
            ay += fy
            az += fz
        if U:
            px, py, pz = adv(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields)
            ux += px
            uy += py
            uz += pz
        return st[:LO] + (dr, ax, ay, az, ux, uy, uz) + st[HI:]

    return pair


def _wrap_finish(fns, declared, private: int | None, assign_position: bool):
    """The term's finish as a chain link ``st -> st``: its private sums are ``st[7 + private:14 +
    private]`` (zeros for a term without pair functions); what it returns for its declared rates is
    added to ``st[0:7]``."""
    C, M, U = declared
    HAS_SUMS = private is not None
    LO = 7 + (private or 0)
    HI = LO + 7
    ASSIGN = assign_position
    fin = fns.finish

    @njit(inline="always")
    def finish(st, i, P, fields):
        if HAS_SUMS:
            s = st[LO:HI]
            out = fin(i, s[0], s[1], s[2], s[3], s[4], s[5], s[6], P, fields)
        else:
            out = fin(i, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, P, fields)
        dr, ax, ay, az, ux, uy, uz = st[:7]
        if C:
            dr += out[0]
        if M:
            ax += out[1]
            ay += out[2]
            az += out[3]
        if U:
            if ASSIGN:
                ux = out[4]
                uy = out[5]
                uz = out[6]
            else:
                ux += out[4]
                uy += out[5]
                uz += out[6]
        return (dr, ax, ay, az, ux, uy, uz) + st[7:]

    return finish


def _wrap_prepass(pre: PrePass, on_walls: bool, offset: int):
    try:
        INIT = tuple(float(v) for v in pre.init)
    except (TypeError, ValueError):
        raise TypeError(f"PrePass.init must be a tuple of floats, got {pre.init!r}") from None
    K = len(INIT)
    if K == 0:
        raise TypeError("PrePass.init must hold at least one float")
    LO, HI = offset, offset + K
    ALL = on_walls
    user_pair, user_store = pre.pair, pre.store

    @njit(inline="always")
    def pair(ps, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
        if not ALL and kj != FLUID:
            return ps
        mine = user_pair(ps[LO:HI], i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields)
        return ps[:LO] + mine + ps[HI:]

    @njit(inline="always")
    def init():
        return INIT

    @njit(inline="always")
    def store(i, ps, P, fields):
        user_store(i, ps[LO:HI], P, fields)

    return pair, init, store, K


# ---- folding ---------------------------------------------------------------------------------------
def _fold_pairs(a, b):
    @njit(inline="always")
    def pair(st, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
        st = a(st, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields)
        return b(st, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields)

    return pair


def _fold_finish(a, b):
    @njit(inline="always")
    def finish(st, i, P, fields):
        return b(a(st, i, P, fields), i, P, fields)

    return finish


def _zeros(k: int):
    ZEROS = (0.0,) * k

    @njit(inline="always")
    def init():
        return ZEROS

    return init


def _fold_prepass(a, b):
    """Pre-pass links update their own slice of the one accumulator tuple; folding runs both."""
    (pa, ia, sa), (pb, ib, sb) = a, b

    @njit(inline="always")
    def pair(ps, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields):
        return pb(pa(ps, i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields),
                  i, j, kj, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields)

    @njit(inline="always")
    def init():
        return ia() + ib()

    @njit(inline="always")
    def store(i, ps, P, fields):
        sa(i, ps, P, fields)
        sb(i, ps, P, fields)

    return pair, init, store


# ---- the chain ---------------------------------------------------------------------------------------
def compose_terms(terms, ctx, w, grad_factor, registry=None) -> TermChain:
    """Build every term (its exceptions become PluginBuildError) and fold them into a TermChain."""
    terms = list(terms)
    for term in terms:
        if not isinstance(term, Term):
            raise TypeError(f"{term!r} is not a Term plugin")
    slots = field_layout(terms, ctx.dim, registry)
    rows = {s.name: s.row for s in slots}
    links, finishes, prepasses = [], [], []
    private = pre_offset = 0
    shared_position = any_position = False
    on_walls = pre_on_walls = False
    built = []
    for term in terms:
        env = TermEnv(w=w, grad_factor=grad_factor, rows=dict(rows))
        with plugin_code(term, "build", registry):
            fns = term.build(ctx, env)
            declared = _check(term, fns)
        built.append((term, fns, declared, any(getattr(fns, r) is not None for r in RATES)))
        shared_position |= declared[2] and fns.finish is None
    for term, fns, declared, has_pairs in built:
        slot = None
        if fns.finish is not None and has_pairs:
            slot = private
            private += 7
        if has_pairs:
            links.append(_wrap_pair(fns, term.pairs == "all", slot))
            on_walls |= term.pairs == "all"
        if fns.finish is not None:
            assign = declared[2] and not shared_position and not any_position
            finishes.append(_wrap_finish(fns, declared, slot, assign))
        any_position |= declared[2]
        if fns.prepass is not None:
            with plugin_code(term, "build (prepass)", registry):
                pair, init, store, k = _wrap_prepass(fns.prepass, term.pairs == "all", pre_offset)
            prepasses.append((pair, init, store))
            pre_offset += k
            pre_on_walls |= term.pairs == "all"
    pre_pair, pre_init, pre_store = (reduce(_fold_prepass, prepasses) if prepasses
                                     else (_no_pre_pair, _no_state, _no_store))
    return TermChain(pair=reduce(_fold_pairs, links) if links else _no_pair,
                     init=_zeros(private) if private else _no_state,
                     finish=reduce(_fold_finish, finishes) if finishes else _no_finish,
                     pre_pair=pre_pair, pre_init=pre_init, pre_store=pre_store, active=bool(links),
                     on_walls=on_walls, finishing=bool(finishes), prepass=bool(prepasses),
                     prepass_on_walls=pre_on_walls, position=any_position, fields=slots)
