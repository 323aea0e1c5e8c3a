"""The report's picture of a task's end: the camera's image of the table, cropped to the table,
enlarged, with each object's and position's name written where it is.

Four cubes of the same red are hard to count in a 320x240 image; the names at their tops say
which is which and how high the tower is. Names are placed by projecting the simulator's
object poses through the camera's intrinsics and its pose (TF base -> optical frame).
"""
from __future__ import annotations

from typing import Iterable, Optional, Sequence, Tuple

import numpy as np

Label = Tuple[str, Tuple[float, float, float]]      # text, point in base


def project(points_base: np.ndarray, optical_from_base: np.ndarray,
            k: Sequence[float]) -> np.ndarray:
    """N x 3 points in base -> N x 2 pixels (NaN behind the camera). k = (fx, fy, cx, cy)."""
    pts = np.c_[np.asarray(points_base, float), np.ones(len(points_base))]
    cam = (optical_from_base @ pts.T).T[:, :3]
    fx, fy, cx, cy = k
    out = np.full((len(cam), 2), np.nan)
    front = cam[:, 2] > 1e-6
    out[front, 0] = fx * cam[front, 0] / cam[front, 2] + cx
    out[front, 1] = fy * cam[front, 1] / cam[front, 2] + cy
    return out


def crop_box(pixels: np.ndarray, width: int, height: int, margin: float = 0.08
             ) -> Tuple[int, int, int, int]:
    """x0, y0, x1, y1 around the given pixels, with a margin, inside the image."""
    good = pixels[np.all(np.isfinite(pixels), axis=1)]
    if len(good) == 0:
        return 0, 0, width, height
    x0, y0 = good.min(axis=0)
    x1, y1 = good.max(axis=0)
    mx, my = margin * (x1 - x0 + 1), margin * (y1 - y0 + 1)
    x0, x1 = int(max(0, np.floor(x0 - mx))), int(min(width, np.ceil(x1 + mx)))
    y0, y1 = int(max(0, np.floor(y0 - my))), int(min(height, np.ceil(y1 + my)))
    if x1 - x0 < 8 or y1 - y0 < 8:
        return 0, 0, width, height
    return x0, y0, x1, y1


def annotate(bgr: np.ndarray, optical_from_base: np.ndarray, k: Sequence[float],
             table_corners: Iterable[Sequence[float]], labels: Iterable[Label],
             out_width: int = 800, title: str = "") -> np.ndarray:
    """The cropped, enlarged, labelled picture (BGR)."""
    import cv2
    h, w = bgr.shape[:2]
    labels = list(labels)
    corners = np.asarray(list(table_corners), float)
    box = crop_box(project(corners, optical_from_base, k), w, h) if len(corners) else \
        (0, 0, w, h)
    x0, y0, x1, y1 = box
    scale = out_width / float(x1 - x0)
    img = cv2.resize(bgr[y0:y1, x0:x1], (out_width, int(round((y1 - y0) * scale))),
                     interpolation=cv2.INTER_CUBIC)
    if labels:
        px = project(np.array([p for _, p in labels], float), optical_from_base, k)
        for (text, _), (u, v) in zip(labels, px):
            if not np.isfinite(u) or not np.isfinite(v):
                continue
            x, y = int(round((u - x0) * scale)), int(round((v - y0) * scale))
            if not (0 <= x < img.shape[1] and 0 <= y < img.shape[0]):
                continue
            _text(img, text, x, y)
    if title:
        _text(img, title, 8, 22, centred=False, size=0.6)
    return img


def _text(img, text: str, x: int, y: int, centred: bool = True, size: float = 0.5) -> None:
    import cv2
    font = cv2.FONT_HERSHEY_SIMPLEX
    (tw, th), _ = cv2.getTextSize(text, font, size, 1)
    if centred:
        x -= tw // 2
    cv2.putText(img, text, (x, y), font, size, (0, 0, 0), 3, cv2.LINE_AA)
    cv2.putText(img, text, (x, y), font, size, (255, 255, 255), 1, cv2.LINE_AA)


def table_corners(cell) -> np.ndarray:
    t = cell.table
    cx, cy = t.center
    sx, sy = t.size[0] / 2.0, t.size[1] / 2.0
    return np.array([(cx + dx, cy + dy, t.height) for dx in (-sx, sx) for dy in (-sy, sy)])


def scene_labels(cell, objects, positions: Optional[bool] = True) -> list:
    """Labels: each object's name just above its top, each position's name on its pad's near
    edge (so an object standing there does not hide it)."""
    out = []
    for o in objects:
        out.append((o.name, (o.position[0], o.position[1], o.position[2] + o.size[2] / 2.0 +
                             0.012)))
    if positions:
        pad = cell.pad_size
        for name, (x, y) in cell.positions.items():
            out.append((name, (x - pad[0] / 2.0 - 0.035, y, cell.table.height)))
    return out
