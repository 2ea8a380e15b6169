"""The inputs of a check: the bridge, the trains and the project file that names them.

``bridge`` (the beam and its exact statics), ``train`` (axles and 10-DOF cars),
``train_library`` (HSLM, the paper's CRH3, real trains from ``standards/trains``), ``project``
(the TOML project file), ``validate`` (the one-line input checks every loader shares).
"""
