"""The numba ray-casting kernel of the stereo renderer (per-pixel work, compiled).

Everything here works on plain arrays; :mod:`vehicle_model.render` builds
them from world states.  The kernel is parallel over frames and eyes, culls
each shape to the pixels of its projected bounding box, and draws noise from
a counter-based hash so that the image does not depend on the thread
schedule.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

_NEAR = 0.02
#: int8 noise-bank entries hold standard-normal draws times this.
NOISE_BANK_SCALE = 32.0


@nb.njit(cache=True, inline="always")
def _splitmix(x: np.uint64) -> np.uint64:
    x = (x + np.uint64(0x9E3779B97F4A7C15))
    z = x
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@nb.njit(cache=True)
def _project_box(lo, hi, eye, axes, fx, fy, cx, cy, width, height, out):
    """Pixel bounding box ``(u0, u1, v0, v1)`` of the part of an axis-aligned box in front of the eye.

    The box is clipped at the near plane: corners in front are projected, and
    so are the points where the box's edges cross the near plane, which
    bounds the visible part tightly even when the box reaches behind the
    camera.  A box entirely behind gives an empty range (u0 > u1).
    """
    cam = np.empty((8, 3))
    for i in range(8):
        px = lo[0] if (i & 1) == 0 else hi[0]
        py = lo[1] if (i & 2) == 0 else hi[1]
        pz = lo[2] if (i & 4) == 0 else hi[2]
        dx, dy, dz = px - eye[0], py - eye[1], pz - eye[2]
        for k in range(3):
            cam[i, k] = axes[k, 0] * dx + axes[k, 1] * dy + axes[k, 2] * dz
    umin, umax, vmin, vmax = 1e30, -1e30, 1e30, -1e30
    seen = False
    for i in range(8):
        if cam[i, 2] > _NEAR:
            u, v = cx + fx * cam[i, 0] / cam[i, 2], cy + fy * cam[i, 1] / cam[i, 2]
            umin, umax, vmin, vmax = min(umin, u), max(umax, u), min(vmin, v), max(vmax, v)
            seen = True
        for bit in (1, 2, 4):  # the three edges from corner i to corners with one more bit set
            j = i | bit
            if j == i:
                continue
            zi, zj = cam[i, 2], cam[j, 2]
            if (zi > _NEAR) != (zj > _NEAR):
                w = (_NEAR - zi) / (zj - zi)
                x = cam[i, 0] + w * (cam[j, 0] - cam[i, 0])
                y = cam[i, 1] + w * (cam[j, 1] - cam[i, 1])
                u, v = cx + fx * x / _NEAR, cy + fy * y / _NEAR
                umin, umax, vmin, vmax = min(umin, u), max(umax, u), min(vmin, v), max(vmax, v)
    if not seen:
        out[0], out[1], out[2], out[3] = 1, 0, 1, 0
        return
    out[0] = max(int(math.floor(max(umin, -1e6))) - 1, 0)
    out[1] = min(int(math.ceil(min(umax, 1e6))) + 1, width - 1)
    out[2] = max(int(math.floor(max(vmin, -1e6))) - 1, 0)
    out[3] = min(int(math.ceil(min(vmax, 1e6))) + 1, height - 1)


@nb.njit(cache=True, inline="always")
def _capsule(ox, oy, oz, dx, dy, dz, c):
    """Distance along a unit ray to a capsule ``c = (ax, ay, az, bx, by, bz, r)``, or -1."""
    ax, ay, az, r = c[0], c[1], c[2], c[6]
    bax, bay, baz = c[3] - ax, c[4] - ay, c[5] - az
    oax, oay, oaz = ox - ax, oy - ay, oz - az
    baba = bax * bax + bay * bay + baz * baz
    if baba > 1e-12:
        bard = bax * dx + bay * dy + baz * dz
        baoa = bax * oax + bay * oay + baz * oaz
        rdoa = dx * oax + dy * oay + dz * oaz
        oaoa = oax * oax + oay * oay + oaz * oaz
        qa = baba - bard * bard
        qb = baba * rdoa - baoa * bard
        qc = baba * oaoa - baoa * baoa - r * r * baba
        h = qb * qb - qa * qc
        if h >= 0.0 and qa > 1e-12:
            t = (-qb - math.sqrt(h)) / qa
            y = baoa + t * bard
            if 0.0 < y < baba and t > 0.0:
                return t
    # not through the side: the nearer of the two end spheres (the whole shape when a == b)
    best = -1.0
    for e in range(2):
        sx = ox - (c[0] if e == 0 else c[3])
        sy = oy - (c[1] if e == 0 else c[4])
        sz = oz - (c[2] if e == 0 else c[5])
        b = sx * dx + sy * dy + sz * dz
        cc = sx * sx + sy * sy + sz * sz - r * r
        h = b * b - cc
        if h >= 0.0:
            t = -b - math.sqrt(h)
            if t > 0.0 and (best < 0.0 or t < best):
                best = t
    return best


@nb.njit(cache=True, inline="always")
def _capsule_normal(px, py, pz, c):
    ax, ay, az, r = c[0], c[1], c[2], c[6]
    bax, bay, baz = c[3] - ax, c[4] - ay, c[5] - az
    pax, pay, paz = px - ax, py - ay, pz - az
    baba = bax * bax + bay * bay + baz * baz
    h = 0.0
    if baba > 1e-12:
        h = min(max((pax * bax + pay * bay + paz * baz) / baba, 0.0), 1.0)
    return (pax - bax * h) / r, (pay - bay * h) / r, (paz - baz * h) / r


@nb.njit(cache=True, inline="always")
def _cone(ox, oy, oz, dx, dy, dz, c):
    """Distance to an upright cone ``(x, y, base radius, height)`` standing on the ground, or -1."""
    ex, ey = ox - c[0], oy - c[1]
    k = c[2] / c[3]
    w = c[2] - k * oz
    qa = dx * dx + dy * dy - k * k * dz * dz
    qb = 2.0 * (ex * dx + ey * dy + k * dz * w)
    qc = ex * ex + ey * ey - w * w
    if abs(qa) < 1e-12:
        return -1.0
    h = qb * qb - 4.0 * qa * qc
    if h < 0.0:
        return -1.0
    sq = math.sqrt(h)
    best = -1.0
    for t in ((-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)):
        z = oz + t * dz
        if t > 0.0 and 0.0 <= z <= c[3] and (best < 0.0 or t < best):
            best = t
    return best


@nb.njit(cache=True, inline="always")
def _shade(rgb, nx, ny, nz, sun, ambient):
    light = ambient + (1.0 - ambient) * max(nx * sun[0] + ny * sun[1] + nz * sun[2], 0.0)
    return rgb[0] * light, rgb[1] * light, rgb[2] * light


@nb.njit(cache=True)
def ray_table(height, width, fx, fy, cx, cy):
    """Unit ray directions of every pixel in the optical frame, (H, W, 3)."""
    table = np.empty((height, width, 3), dtype=np.float32)
    for v in range(height):
        for u in range(width):
            x, y = (u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy
            n = 1.0 / math.sqrt(x * x + y * y + 1.0)
            table[v, u, 0], table[v, u, 1], table[v, u, 2] = x * n, y * n, n
    return table


@nb.njit(parallel=True, cache=True, fastmath=True)
def render_kernel(eyes, axes, rays, fx, fy, cx, cy, caps, caps_rgb, cones, cones_rgb, walls, walls_rgb,
                  haze, background_transmit, haze_index, haze_rgb, sun, ambient, gain, noise_std, noise_bank,
                  seeds, out):
    """Ray-cast ``F`` stereo frames into ``out`` (F, 6, H, W) uint8.

    Three passes per frame and eye: the ground and sky everywhere (hazed with
    a precomputed transmittance: the camera's height and pitch are fixed, so
    each pixel's ground distance is the same in every frame), then each shape
    over the pixels of its projected bounding box only (depth-tested, hazed
    per pixel), then exposure, noise and quantisation.

    Parameters
    ----------
    eyes
        (F, 2, 3) eye positions (left, right), m.
    axes
        (F, 3, 3) world directions of the optical frame's x (image right),
        y (image down) and z (optical axis).
    rays
        (H, W, 3) unit pixel directions in the optical frame (:func:`ray_table`).
    fx, fy, cx, cy
        Intrinsics at the output resolution, px (for the bounding boxes).
    caps, cones, walls
        (F, n, 7), (F, n, 4), (F, n, 5) shapes (padding rows have radius or
        height 0); ``*_rgb`` their colours (F, n, 3), 0-255.
    haze
        (F,) extinction coefficient, 1/m.
    background_transmit
        (K, H, W) haze transmittance of the ground or sky behind each pixel,
        for each distinct extinction coefficient of the batch.
    haze_index
        (F,) which of those tables each frame uses.
    haze_rgb, sun
        (3,) haze colour and unit sun direction.
    ambient
        Share of light that is not direct sun.
    gain
        (F, 6) per-frame per-channel exposure gain.
    noise_std
        Pixel noise standard deviation, DN.
    noise_bank
        (B, H, W, 3) int8 standard-normal noise times :data:`NOISE_BANK_SCALE`;
        each frame and eye reads one bank entry, cyclically shifted by amounts
        drawn from its seed.
    seeds
        (F,) uint64 noise seeds.
    """
    n_frames, _, height, width = out.shape
    n_caps, n_cones, n_walls = caps.shape[1], cones.shape[1], walls.shape[1]
    ground_light = ambient + (1.0 - ambient) * max(sun[2], 0.0)
    for job in nb.prange(n_frames * 2):
        f, eye = job // 2, job % 2
        ex, ey, ez = eyes[f, eye, 0], eyes[f, eye, 1], eyes[f, eye, 2]
        ax = axes[f]
        k_haze, tables = haze[f], background_transmit[haze_index[f]]
        hr, hg, hb = haze_rgb[0], haze_rgb[1], haze_rgb[2]
        depth = np.empty((height, width), dtype=np.float32)
        colour = np.empty((height, width, 3), dtype=np.float32)
        # pass 1: sky and ground
        for v in range(height):
            for u in range(width):
                rx, ry, rz = rays[v, u, 0], rays[v, u, 1], rays[v, u, 2]
                dx = ax[0, 0] * rx + ax[1, 0] * ry + ax[2, 0] * rz
                dy = ax[0, 1] * rx + ax[1, 1] * ry + ax[2, 1] * rz
                dz = ax[0, 2] * rx + ax[1, 2] * ry + ax[2, 2] * rz
                if dz < -1e-6:
                    t = -ez / dz
                    px, py = ex + t * dx, ey + t * dy
                    fx2, fy2 = math.floor(px * 2.0), math.floor(py * 2.0)
                    shade = 118.0 if ((int(fx2) + int(fy2)) & 1) == 0 else 142.0
                    if px * 0.5 - math.floor(px * 0.5) < 0.015 or py * 0.5 - math.floor(py * 0.5) < 0.015:
                        shade = 72.0
                    shade *= ground_light
                    depth[v, u] = t
                    r, g, b = shade, 0.97 * shade, 0.9 * shade
                else:
                    s = min(max(dz, 0.0), 1.0)
                    depth[v, u] = 1e30
                    r, g, b = 205.0 - 95.0 * s, 218.0 - 68.0 * s, 232.0 - 22.0 * s
                tr = tables[v, u]
                colour[v, u, 0] = r * tr + hr * (1.0 - tr)
                colour[v, u, 1] = g * tr + hg * (1.0 - tr)
                colour[v, u, 2] = b * tr + hb * (1.0 - tr)
        # pass 2: shapes, each over its own bounding box
        box = np.empty(4, dtype=np.int64)
        lo, hi = np.empty(3), np.empty(3)
        for kind in range(3):
            count = n_caps if kind == 0 else (n_cones if kind == 1 else n_walls)
            for i in range(count):
                if kind == 0:
                    c = caps[f, i]
                    if c[6] <= 0.0:
                        continue
                    for d in range(3):
                        lo[d] = min(c[d], c[d + 3]) - c[6]
                        hi[d] = max(c[d], c[d + 3]) + c[6]
                elif kind == 1:
                    c = cones[f, i]
                    if c[3] <= 0.0:
                        continue
                    lo[0], lo[1], lo[2] = c[0] - c[2], c[1] - c[2], 0.0
                    hi[0], hi[1], hi[2] = c[0] + c[2], c[1] + c[2], c[3]
                else:
                    c = walls[f, i]
                    if c[4] <= 0.0:
                        continue
                    lo[0], lo[1], lo[2] = min(c[0], c[2]), min(c[1], c[3]), 0.0
                    hi[0], hi[1], hi[2] = max(c[0], c[2]), max(c[1], c[3]), c[4]
                _project_box(lo, hi, eyes[f, eye], ax, fx, fy, cx, cy, width, height, box)
                if kind == 2:
                    # per-panel constants: t = num / (d . n) on the panel's plane
                    wsx, wsy = c[2] - c[0], c[3] - c[1]
                    wnx, wny = -wsy, wsx
                    wnum = (c[0] - ex) * wnx + (c[1] - ey) * wny
                    winv = 1.0 / (wsx * wsx + wsy * wsy)
                for v in range(box[2], box[3] + 1):
                    for u in range(box[0], box[1] + 1):
                        rx, ry, rz = rays[v, u, 0], rays[v, u, 1], rays[v, u, 2]
                        dx = ax[0, 0] * rx + ax[1, 0] * ry + ax[2, 0] * rz
                        dy = ax[0, 1] * rx + ax[1, 1] * ry + ax[2, 1] * rz
                        dz = ax[0, 2] * rx + ax[1, 2] * ry + ax[2, 2] * rz
                        if kind == 0:
                            t = _capsule(ex, ey, ez, dx, dy, dz, c)
                        elif kind == 1:
                            t = _cone(ex, ey, ez, dx, dy, dz, c)
                        else:
                            den = dx * wnx + dy * wny
                            t = -1.0
                            if den * den > 1e-24:
                                tt = wnum / den
                                if tt > 0.0:
                                    pz = ez + tt * dz
                                    sw = ((ex + tt * dx - c[0]) * wsx + (ey + tt * dy - c[1]) * wsy) * winv
                                    if 0.0 <= sw <= 1.0 and 0.0 <= pz <= c[4]:
                                        t = tt
                        if t <= 0.0 or t >= depth[v, u]:
                            continue
                        depth[v, u] = t
                        px, py, pz = ex + t * dx, ey + t * dy, ez + t * dz
                        if kind == 0:
                            nx, ny, nz = _capsule_normal(px, py, pz, c)
                            r, g, b = _shade(caps_rgb[f, i], nx, ny, nz, sun, ambient)
                        elif kind == 1:
                            qx, qy = px - c[0], py - c[1]
                            qn = math.sqrt(qx * qx + qy * qy) + 1e-12
                            kk = c[2] / c[3]
                            nn = 1.0 / math.sqrt(1.0 + kk * kk)
                            r, g, b = _shade(cones_rgb[f, i], qx / qn * nn, qy / qn * nn, kk * nn, sun, ambient)
                        else:
                            sx, sy = c[2] - c[0], c[3] - c[1]
                            ln = math.sqrt(sx * sx + sy * sy)
                            nx, ny = -sy / ln, sx / ln
                            if nx * dx + ny * dy > 0.0:
                                nx, ny = -nx, -ny
                            r, g, b = _shade(walls_rgb[f, i], nx, ny, 0.0, sun, ambient)
                        if k_haze > 0.0:
                            tr = math.exp(-k_haze * t)
                            r, g, b = r * tr + hr * (1.0 - tr), g * tr + hg * (1.0 - tr), b * tr + hb * (1.0 - tr)
                        colour[v, u, 0], colour[v, u, 1], colour[v, u, 2] = r, g, b
        # pass 3: exposure, noise, quantisation
        g0, g1, g2 = gain[f, 3 * eye], gain[f, 3 * eye + 1], gain[f, 3 * eye + 2]
        z = _splitmix(np.uint64(seeds[f]) * np.uint64(2) + np.uint64(eye))
        bank = noise_bank[int(z % np.uint64(noise_bank.shape[0]))]
        shift_v = int((z >> np.uint64(20)) % np.uint64(height))
        shift_u = int((z >> np.uint64(40)) % np.uint64(width))
        scale = noise_std / NOISE_BANK_SCALE
        for v in range(height):
            vv = v + shift_v
            if vv >= height:
                vv -= height
            for u in range(width):
                uu = u + shift_u
                if uu >= width:
                    uu -= width
                r = colour[v, u, 0] * g0 + 0.5 + scale * bank[vv, uu, 0]
                g = colour[v, u, 1] * g1 + 0.5 + scale * bank[vv, uu, 1]
                b = colour[v, u, 2] * g2 + 0.5 + scale * bank[vv, uu, 2]
                out[f, 3 * eye, v, u] = np.uint8(min(max(r, 0.0), 255.0))
                out[f, 3 * eye + 1, v, u] = np.uint8(min(max(g, 0.0), 255.0))
                out[f, 3 * eye + 2, v, u] = np.uint8(min(max(b, 0.0), 255.0))
