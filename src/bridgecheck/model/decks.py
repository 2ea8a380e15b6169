"""Which structure the deck checks of a bridge of several spans run on.

A viaduct of simple spans (``continuity = "simple"``) is a row of structurally independent decks:
a moving-load analysis of one deck is exact for that deck, so when every deck is the same
(length, EI, mass) the deck checks run once, on one deck (:func:`deck_for_checks`). Vehicle
responses (VBI, sprung mass) still need the train run over every span in a row.
"""

from __future__ import annotations

import numpy as np

from bridgecheck.model.bridge import Bridge

__all__ = ["deck_for_checks", "identical_decks"]


def identical_decks(bridge: Bridge) -> bool:
    """True for a viaduct of simple spans that are all the same (length, EI, mass)."""
    if bridge.n_spans < 2 or bridge.continuity != "simple":
        return False
    spans = np.asarray(bridge.spans, dtype=float)
    ei, m = bridge.ei_per_span_nm2, bridge.mass_per_span_kg_per_m
    return bool(np.all(spans == spans[0]) and np.all(ei == ei[0]) and np.all(m == m[0]))


def deck_for_checks(bridge: Bridge) -> Bridge:
    """One deck of a viaduct of identical simple spans, otherwise ``bridge`` itself."""
    return bridge.decks()[0] if identical_decks(bridge) else bridge
