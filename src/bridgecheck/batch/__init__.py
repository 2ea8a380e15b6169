"""Checks of a whole line: an inventory CSV in, one folder of results per bridge out, resumable."""
