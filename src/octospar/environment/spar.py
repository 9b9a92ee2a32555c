"""The box spar of the NREL 5-MW blade (Tables B.1-B.2): where the vehicle flies in geometry ``spar``.

Depth ("Length" in the tables) is measured from the blade root [m]. The spar's first section
is at 10.6 m; closer to the root the tables say nothing, and octospar holds the first
section's box there (its side and centre), so a flight that starts at y = 0 flies 10.6 m of
constant 1.23 m box before the spar starts to narrow.
"""

from __future__ import annotations

import numpy as np

#: Table B.2: blade length [m] and inner height H_cs [m] of the square box spar.
SPAR_LENGTH_M = np.array(
    [10.60, 12.72, 14.84, 16.97, 19.09, 21.21, 23.33, 25.45, 27.57, 29.69, 31.81, 33.93,
     36.05, 38.17, 40.29, 42.41, 44.53, 46.66, 48.78, 50.90, 53.02, 55.14, 57.26, 59.38]
)  # fmt: skip
SPAR_HEIGHT_M = np.array(
    [1.23, 1.18, 1.13, 1.08, 1.03, 0.98, 0.93, 0.88, 0.83, 0.78, 0.73, 0.68,
     0.63, 0.58, 0.53, 0.47, 0.42, 0.37, 0.32, 0.27, 0.22, 0.17, 0.12, 0.07]
)  # fmt: skip


#: Table B.1: section centres x, z [m] (at the lengths of Table B.2).
SECTION_X_M = np.array(
    [-0.633, -0.596, -0.593, -0.598, -0.601, -0.572, -0.578, -0.531, -0.485, -0.495, -0.507, -0.492,
     -0.504, -0.514, -0.525, -0.468, -0.481, -0.494, -0.508, -0.521, -0.535, -0.549, -0.568, -0.624]
)  # fmt: skip
SECTION_Z_M = np.array(
    [1.85, 1.84, 1.83, 1.83, 1.82, 1.81, 1.80, 1.85, 1.88, 1.87, 1.88, 1.91,
     1.91, 1.91, 1.91, 1.92, 1.92, 1.91, 1.91, 1.90, 1.90, 1.89, 1.88, 1.87]
)  # fmt: skip
