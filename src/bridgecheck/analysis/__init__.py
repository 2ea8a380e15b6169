"""From a project to check results: resonance speeds, speed sweeps, the corrected moving-load
model, the VBI cross-check and the check pipeline that strings them together.

``resonance`` (paper eq. (15)), ``sweeps`` (one row per train and speed, on any executor),
``corrected_model`` (the paper's correction of the moving-load DAF), ``cross_check`` (VBI near each
resonance, eq. (16)), ``pipeline`` (``check(project) -> CheckReport``), ``report`` (CheckReport).
"""
