"""Hypothesis strategies for property tests of workflows built on bridgecheck.

``from bridgecheck.testing import bridges, trains, speeds_m_s, speeds_kmh`` (see
:mod:`bridgecheck.testing.strategies`). Rule-pack authors have their own harness in
:mod:`bridgecheck.rules.testing`.
"""

from bridgecheck.testing.strategies import bridges, speeds_kmh, speeds_m_s, trains

__all__ = ["bridges", "speeds_kmh", "speeds_m_s", "trains"]
