"""Shared test support: hand-built cases, small projects, stand-ins. Not a test module."""
