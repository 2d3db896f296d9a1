"""The quick validation suite (CI, about a minute on 2 cores): the built-in cases at
their coarse resolution.

Still tank (dx = 0.01 m, 1 s), dam break on a dry and a wet bed (dx = 0.02 m, 0.6 s),
the solitary wave (h = 0.2 m, eps = 0.3, dx = 0.02 m, 5 s).  Each band is the value this
code measured at the commit that set it (the row's ``measured ...``), widened by the
stated margin.
"""

from __future__ import annotations

from .checks import Check, Study
from .measures import (
    EXACT,
    GRIMSHAW,
    HYDROSTATIC,
    MARTIN_MOYCE,
    RITTER,
    STOKER,
    _celerity_exact,
    _celerity_grimshaw,
    _front_martin_moyce,
    _front_speed_ritter,
    _front_stoker,
    _height_at,
    _height_formed,
    _pressure,
    _profile_at,
    _speed,
    _volume,
)

_COARSE = "measured at dx = 0.02 m, commit ae95325"

QUICK: tuple[Study, ...] = (
    Study(
        "still tank",
        "hydrostatic",
        ("output.vtk=false", "output.figures=false"),
        (
            Check(
                "pressure error, relative L2",
                _pressure,
                "%",
                HYDROSTATIC,
                "difference",
                0.0,
                0.05,
                "measured 0.0094 % (dx = 0.01 m, 1 s); band 5x",
            ),
            Check(
                "largest fluid speed",
                _speed,
                "m/s",
                "still water: 0",
                "difference",
                0.0,
                1e-4,
                "measured 2.6e-6 m/s; band 1e-4 m/s (0.05 % of sqrt(g h))",
            ),
        ),  # fmt: skip
        "0.6 x 0.5 m tank, 0.4 m of water, dx = 0.01 m, 1 s",
    ),
    Study(
        "dam break, dry bed",
        "dambreak",
        ("output.vtk=false", "output.figures=false"),
        (
            Check(
                "late front speed / Ritter",
                _front_speed_ritter,
                "-",
                RITTER,
                "difference",
                -0.35,
                -0.20,
                "measured 0.728 (dx = 0.02 m, the consistent scheme; eq15 0.725); band +-0.075",
            ),
            Check(
                "front x/a at t = 0.6 s against the experiment",
                _front_martin_moyce(0.5),
                "a",
                MARTIN_MOYCE,
                "difference",
                0.2,
                0.8,
                "measured +0.57 a ahead (T = 3.76; eq15 +0.50 a); band +-0.3 a",
            ),
        ),  # fmt: skip
        "a = 0.5 m, H = 1 m column, 3 m tank, dx = 0.02 m, 0.6 s, the consistent scheme",
    ),
    Study(
        "dam break, wet bed",
        "dambreak",
        # eq15: the consistent scheme's bore reads +23 % here (the dam break's toml)
        (
            "dambreak.downstream_depth=0.1",
            "sph.scheme=eq15",
            "output.vtk=false",
            "output.figures=false",
        ),  # fmt: skip
        (
            Check(
                "late bore speed",
                _front_stoker,
                "m/s",
                STOKER,
                "percent",
                2.5,
                12.5,
                "measured +7.7 % (dx = 0.02 m, eq15); band +-5 %",
            ),
        ),  # fmt: skip
        "as the dry bed, with 0.1 m of water downstream, sph.scheme = eq15",
    ),
    Study(
        "solitary wave, coarse",
        "solitary",
        ("output.vtk=false", "output.figures=false"),
        (
            Check(
                "celerity",
                _celerity_exact,
                "m/s",
                EXACT,
                "percent",
                -1.46,
                0.54,
                "measured -0.46 % with the exact projection (-0.50 % with the approximate"
                " one; -0.73 % before the step-end divergence and the wet-wall surface"
                " test); band +-1 %",
            ),
            Check(
                "celerity",
                _celerity_grimshaw,
                "m/s",
                GRIMSHAW,
                "percent",
                -1.47,
                0.53,
                "measured -0.47 % with the exact projection (-0.51 % with the approximate"
                " one, -0.75 % before); band +-1 %",
            ),
            Check(
                "crest height at formation",
                _height_formed,
                "m",
                "target H",
                "percent",
                -2.86,
                0.14,
                "measured -1.36 % at 2.45 s with the exact projection (-1.11 % with the"
                " approximate one, -1.79 % before the step-end divergence); band +-1.5 %",
            ),
            Check(
                "crest height at t = 3 s",
                _height_at("3"),
                "m",
                "target H",
                "percent",
                -3.40,
                -0.40,
                "measured -1.90 % with the exact projection (-1.34 % with the approximate"
                " one, -2.33 % before the step-end divergence); band +-1.5 %",
            ),
            Check(
                "crest height at t = 5 s",
                _height_at("5"),
                "m",
                "target H",
                "percent",
                -4.24,
                -1.24,
                "measured -2.74 % with the exact projection, -1.4 % of H since formation"
                " (the approximate one: -1.62 %, -0.5 % of H since formation, its temporal"
                " error offsetting the spatial decay; -3.29 % before the step-end"
                " divergence, and before that the crest grew to +1.25 %); band +-1.5 %",
            ),
            Check(
                "profile RMS error at t = 3 s",
                _profile_at("3"),
                "H",
                GRIMSHAW + " profile",
                "difference",
                0.0,
                0.035,
                "measured 0.021 H with either projection (0.019 H before the step-end"
                " divergence, 0.026 H before the walls' rows and the corrected divergence);"
                " band 0.035 H",
            ),
            Check(
                "fluid volume change at 5 s",
                _volume,
                "%",
                "incompressible: 0",
                "difference",
                -0.5,
                0.5,
                "measured -0.036 % with the exact projection (-0.016 % with the approximate"
                " one, -0.002 % before the step-end divergence); band +-0.5 %",
            ),
        ),  # fmt: skip
        "h = 0.2 m, eps = 0.3, 10 m channel, dx = 0.02 m (10 particles over h), 5 s",
    ),
)
