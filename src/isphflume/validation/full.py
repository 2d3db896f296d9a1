"""The full validation suite (the paper's resolution, tens of minutes).

The quick suite's still tank, the long still flume (dx = 0.008 m, 20 s), the dam breaks
at dx = 0.01 m, the solitary wave at dx = 0.008 m for 10 s.  Its bands are the README's
measurements (single runs at dx = 0.008 and 0.01 m) with the margins stated.
"""

from __future__ import annotations

from .checks import Check, Study
from .measures import (
    EXACT,
    GRIMSHAW,
    MARTIN_MOYCE,
    RITTER,
    STOKER,
    _celerity_exact,
    _front_martin_moyce,
    _front_speed_ritter,
    _front_stoker,
    _height_at,
    _height_formed,
    _profile_at,
    _speed_over_run,
    _u_error_exact_at,
)
from .quick import QUICK

FULL: tuple[Study, ...] = (
    QUICK[0],
    Study(
        "still flume, 2 m x 0.2 m, dx = 0.008, 20 s",
        "hydrostatic",
        (
            "tank.length=2.0",
            "tank.water_depth=0.2",
            "tank.height=0.304",
            "resolution.dx=0.008",
            "time.end=20.0",
            "output.vtk=false",
            "output.figures=false",
        ),
        (
            Check(
                "largest fluid speed over the run",
                _speed_over_run,
                "m/s",
                "still water: 0",
                "difference",
                0.0,
                5e-3,
                "measured 0.02 mm/s over 20 s (validate --full at 637e9a7); band: issue 12's 5 mm/s",
            ),
        ),  # fmt: skip
        "the long still tank of validation/still_flume.py (6250 fluid particles)",
    ),
    Study(
        "dam break, dry bed, dx = 0.01",
        "dambreak",
        ("resolution.dx=0.01", "output.vtk=false"),
        (
            Check(
                "late front speed / Ritter",
                _front_speed_ritter,
                "-",
                RITTER,
                "difference",
                -0.32,
                -0.18,
                "README: 0.74 of Ritter (the consistent scheme, dx = 0.01 m; eq15 0.75); band"
                " +-0.07",
            ),
            Check(
                "front x/a at t = 0.6 s against the experiment",
                _front_martin_moyce(0.5),
                "a",
                MARTIN_MOYCE,
                "difference",
                0.4,
                1.0,
                "README: leads by 0.70 a at T = 3.8 (the consistent scheme; eq15 0.64 a);"
                " band +-0.3 a, the quick check's",
            ),
        ),  # fmt: skip
        "the built-in dam break at dx = 0.01 m",
    ),
    Study(
        "dam break, wet bed, dx = 0.01",
        "dambreak",
        # eq15: the consistent scheme's bore reads +12 % here (the dam break's toml)
        (
            "resolution.dx=0.01",
            "dambreak.downstream_depth=0.1",
            "sph.scheme=eq15",
            "output.vtk=false",
        ),  # fmt: skip
        (
            Check(
                "late bore speed",
                _front_stoker,
                "m/s",
                STOKER,
                "percent",
                -6.0,
                14.0,
                "README: 1.04 of Stoker (eq15); band +-10 %",
            ),
        ),  # fmt: skip
        "0.1 m of water downstream, dx = 0.01 m, sph.scheme = eq15",
    ),
    Study(
        "solitary wave, the paper's resolution",
        "solitary",
        ("resolution.dx=0.008", "time.end=10.0", "output.vtk=false"),
        (
            Check(
                "celerity",
                _celerity_exact,
                "m/s",
                EXACT,
                "percent",
                -0.75,
                0.25,
                "README: -0.25 % (dx = 0.008 m, 10 s; -0.37 % before the step-end"
                " divergence; -0.23 % with either projection at 524302e); band +-0.5 %",
            ),
            Check(
                "crest height at formation",
                _height_formed,
                "m",
                "target H",
                "percent",
                -2.07,
                -0.07,
                "README: -1.07 % (-1.27 % before the step-end divergence; -1.10 % with the"
                " exact projection, -0.92 % with the approximate one at 524302e); band +-1 %",
            ),
            Check(
                "crest height at t = 5 s",
                _height_at("5"),
                "m",
                "target H",
                "percent",
                -3.03,
                -0.03,
                "README: -1.53 % (-2.02 % before the step-end divergence; -1.60 % with the"
                " exact projection at 524302e, -1.07 % with the approximate one at d2662d7);"
                " band +-1.5 %",
            ),
            Check(
                "profile RMS error at t = 3 s",
                _profile_at("3"),
                "H",
                GRIMSHAW + " profile",
                "difference",
                0.0,
                0.015,
                "README: 0.0086 H (0.0080 H before the step-end divergence); band 0.015 H",
            ),
            Check(
                "profile RMS error at t = 5 s",
                _profile_at("5"),
                "H",
                GRIMSHAW + " profile",
                "difference",
                0.0,
                0.02,
                "README: 0.0100 H (0.0098 H before); band 0.02 H (the issue's target)",
            ),
            Check(
                "u error at x = 2 m against the exact wave",
                _u_error_exact_at("2"),
                "u_max",
                EXACT + " velocity",
                "difference",
                0.0,
                0.03,
                "measured 0.0046 (c826bde's profile read back; 0.031 against Grimshaw,"
                " whose own u is 0.033 off the exact wave's; 0.0061 with the exact"
                " projection at 524302e); band: issue 12's 0.03",
            ),
        ),  # fmt: skip
        "h = 0.2 m, eps = 0.3, dx = 0.008 m (25 particles over h), 10 s, 36 682 particles",
    ),
)
