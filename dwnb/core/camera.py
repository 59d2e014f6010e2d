"""The perspective pinhole camera shared by the renderer and the pose fitting.

Conventions (docs/camera.md has the full statement):

- Image: pixel (u, v) measured from the top-left corner of the image, u to the
  right, v down; the centre of pixel [row, col] is (col + 0.5, row + 0.5).
- Intrinsics K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] in pixels.
- Extrinsics: x_cam = R @ x_world + t (world to camera). The camera frame has x to
  the right, y down and z forward (OpenCV); points in front of the camera have z > 0.
- Depth is z_cam, the distance along the optical axis, not the length of the ray.
- World: metres, y up, the body facing +z. Azimuth 0 looks at the body's front.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Camera"]


def _matrix(value, shape, name) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {a.shape}")
    if not np.isfinite(a).all():
        raise ValueError(f"{name}: must be finite")
    a = a.copy()
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Camera:
    """A pinhole camera: K (3, 3) intrinsics in pixels, R (3, 3) and t (3,) world to
    camera (x_cam = R @ x_world + t; camera x right, y down, z forward), and the
    image size in pixels. Pixel (u, v): origin at the image's top-left corner, u
    right, v down, pixel centres at integer + 0.5. Depth means z_cam."""

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    width: int
    height: int

    def __post_init__(self):
        K = _matrix(self.K, (3, 3), "K")
        if not (K[0, 0] > 0 and K[1, 1] > 0) or K[0, 1] != 0 or K[1, 0] != 0 or list(K[2]) != [0, 0, 1]:
            raise ValueError(f"K: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] with fx, fy > 0, got {K.tolist()}")
        R = _matrix(self.R, (3, 3), "R")
        if not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) <= 0:
            raise ValueError("R: expected a rotation matrix (orthonormal, determinant +1)")
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "t", _matrix(self.t, (3,), "t"))
        for name in ("width", "height"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or value <= 0:
                raise ValueError(f"{name}: expected a positive number of pixels, got {value!r}")
            object.__setattr__(self, name, int(value))

    # --- construction -----------------------------------------------------------
    @classmethod
    def look_at(cls, eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 1.0, 0.0), fov_y_deg: float = 40.0,
                width: int = 512, height: int = 512) -> "Camera":
        """A camera at `eye` (3,) looking at `target` (3,) with `up` (3,) pointing up in
        the image, vertical field of view `fov_y_deg`, square pixels, principal point at
        the image centre."""
        eye = _matrix(eye, (3,), "eye")
        target = _matrix(target, (3,), "target")
        up = _matrix(up, (3,), "up")
        if not 0 < fov_y_deg < 180:
            raise ValueError(f"fov_y_deg: expected a value in (0, 180), got {fov_y_deg!r}")
        forward = target - eye
        if np.linalg.norm(forward) == 0:
            raise ValueError("target: must differ from eye")
        forward = forward / np.linalg.norm(forward)
        right = np.cross(forward, up)
        if np.linalg.norm(right) < 1e-12 * np.linalg.norm(up):
            raise ValueError("up: must not be parallel to the viewing direction")
        right = right / np.linalg.norm(right)
        down = np.cross(forward, right)
        R = np.stack([right, down, forward])  # rows: camera axes in world coordinates
        f = 0.5 * height / np.tan(np.radians(fov_y_deg) / 2)
        K = np.array([[f, 0, width / 2], [0, f, height / 2], [0, 0, 1]])
        return cls(K, R, -R @ eye, width, height)

    @classmethod
    def framing(cls, vertices: ArrayLike, azimuth_deg: float = 0.0, elevation_deg: float = 0.0, fov_y_deg: float = 40.0,
                width: int = 512, height: int = 512, margin: float = 1.1) -> "Camera":
        """A look-at camera that sees all of `vertices` (n, 3): it looks at the centre
        of their bounding box from azimuth `azimuth_deg` about +y (0: from +z, the
        body's front; 90: from +x) and elevation `elevation_deg` (positive: from
        above), far enough that the bounding sphere times `margin` fits the image."""
        V = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        if len(V) == 0 or not np.isfinite(V).all():
            raise ValueError("vertices: expected a non-empty finite (n, 3) array")
        lo, hi = V.min(0), V.max(0)
        centre = 0.5 * (lo + hi)
        radius = max(0.5 * float(np.linalg.norm(hi - lo)), 1e-9) * margin
        half_y = np.radians(fov_y_deg) / 2
        half_x = np.arctan(np.tan(half_y) * width / height)
        distance = radius / np.sin(min(half_x, half_y))
        az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
        direction = np.array([np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
        up = (0.0, 1.0, 0.0) if abs(np.cos(el)) > 1e-6 else (0.0, 0.0, -np.sign(np.sin(el)))
        return cls.look_at(centre + distance * direction, centre, up, fov_y_deg, width, height)

    def resized(self, width: int, height: int) -> "Camera":
        """The same view at another resolution: K scaled by width / self.width and height / self.height."""
        sx, sy = width / self.width, height / self.height
        K = self.K.copy()
        K[0] *= sx
        K[1] *= sy
        return Camera(K, self.R, self.t, width, height)

    # --- geometry ---------------------------------------------------------------
    @property
    def centre(self) -> np.ndarray:
        """(3,) camera centre in world coordinates, -R^T t."""
        return -self.R.T @ self.t

    def to_camera(self, points: ArrayLike) -> np.ndarray:
        """(n, 3) camera-frame coordinates R @ x + t of world `points` (n, 3)."""
        P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        return P @ self.R.T + self.t

    def project(self, points: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Pixels (n, 2) as (u, v) and depth (n,) = z_cam of world `points` (n, 3).
        Points behind the camera (depth <= 0) get NaN pixels."""
        X = self.to_camera(points)
        z = X[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = (X[:, :2] / z[:, None]) * self.K[[0, 1], [0, 1]] + self.K[:2, 2]
        uv[z <= 0] = np.nan
        return uv, z

    def pixel_rays(self, pixels: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Origins (n, 3) and unit directions (n, 3), world frame, of the rays through
        image points `pixels` (n, 2) given as (u, v); a pixel's centre is (col + 0.5, row + 0.5)."""
        uv = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
        d = np.column_stack([(uv[:, 0] - self.K[0, 2]) / self.K[0, 0], (uv[:, 1] - self.K[1, 2]) / self.K[1, 1],
                             np.ones(len(uv))]) @ self.R
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return np.broadcast_to(self.centre, d.shape).copy(), d
