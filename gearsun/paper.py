"""What the paper ("Modelling of the gear backlash") reports, in one place:
its study frequency, the coefficients of its eq. (12), its chaotic zones and
its computing times. The analyses, the report and the figures read these
values from here, to compare with; nothing here is computed."""

from __future__ import annotations

from typing import Any

import numpy as np

#: The dimensionless mesh frequency of the paper's single-point figures.
OMEGA = 1.05

#: Eq. (12), omega1(a1) = p a1 / (q a1 + r), and what the paper derives
#: from it: the asymptote p / q and the a1 it gives for 1 % and 0.1 %.
EQ12 = {"p": 0.17, "q": 0.364, "r": 5.451, "asymptote": 0.467, "a1_1pct": 685.0, "a1_01pct": 6980.0}

#: Chaotic zones in omega at F_e = 0.1, read from the paper's Fig. 3 (map)
#: and Fig. 4 (bifurcation diagram) of the dead zone.
ZONES = {"map": [(0.9, 1.1), (1.2, 1.6)], "bifurcation": [(0.9, 1.15), (1.25, 1.645)]}

#: Seconds for one 500 x 500 Lyapunov map (Mathematica), per model family.
SECONDS = {"deadzone": 41000.0, "cubic": 5000.0, "modcubic": 5000.0, "log": 10000.0}


def eq12(a1: Any) -> np.ndarray:
    """The paper's eq. (12), omega1 = 0.17 a1 / (0.364 a1 + 5.451)."""
    a = np.asarray(a1, dtype=float)
    return EQ12["p"] * a / (EQ12["q"] * a + EQ12["r"])
