"""What the report's pictures must be: real PNGs, not blank, ink across the frame, colour."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.image import imread

__all__ = ["assert_real_png"]


def assert_real_png(path: Path) -> np.ndarray:
    """Not blank, ink across most of the frame (not one small drawing in a white page),
    and in colour (the curves and colour maps, not only black on white); the pixels."""
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    pixels = imread(path)[..., :3]
    assert pixels.shape[0] > 400 and pixels.shape[1] > 400, (path, pixels.shape)
    assert float(pixels.std()) > 0.05, f"{path} is blank"
    rows, cols = np.nonzero((pixels < 0.9).any(axis=-1))
    assert rows.max() - rows.min() > 0.8 * pixels.shape[0], path
    assert cols.max() - cols.min() > 0.8 * pixels.shape[1], path
    spread = pixels.max(axis=-1) - pixels.min(axis=-1)
    assert (spread > 0.3).mean() > 0.001, path
    return np.asarray(pixels)
