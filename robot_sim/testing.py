"""Small synthetic worlds for tests and benchmarks (no files): a walled rectangular room."""
from __future__ import annotations

import numpy as np


def room_mask(width_m: float = 10.0, height_m: float = 8.0, resolution: float = 0.05,
              wall_m: float = 0.2) -> np.ndarray:
    """Bool wall mask of a room: walls `wall_m` thick on all sides, inner faces at
    x = wall_m and x = width_m - wall_m (origin at the outer corner)."""
    w, h, t = int(round(width_m / resolution)), int(round(height_m / resolution)), int(round(wall_m / resolution))
    mask = np.zeros((h, w), dtype=bool)
    mask[:t, :] = mask[-t:, :] = True
    mask[:, :t] = mask[:, -t:] = True
    return mask
