"""Side-view rendering of the monopile, wire, gripper, waves and CMG with pygame.

pygame is imported lazily (as Gymnasium's classic-control environments do) and comes with
the ``render`` extra: ``pip install "monopile-cmg[render]"``. The picture is to scale
(3 px/m); as the pile moves by decimetres, two dials magnify what matters: the crane-wire
angle (x 10) and the gimbal angle with its end stops.
"""

from __future__ import annotations

import math

import numpy as np

from gyro_env.physics.dynamics import HALF_PI, P_DG, P_LCG

W, H = 600, 600
PX_PER_M = 3.0
SKY, SEA, SEA_DARK = (205, 225, 240), (40, 100, 170), (25, 70, 130)
STEEL, WIRE, VESSEL, CMG, TEXT = (200, 90, 40), (30, 30, 30), (90, 90, 100), (40, 160, 70), (20, 20, 20)


class Renderer:
    """Draws one episode of an :class:`gyro_env.engine.engine.Engine`; ``mode`` ``"rgb_array"``
    returns an ``(H, W, 3)`` uint8 array, ``"human"`` shows a window at ``fps``."""

    def __init__(self, mode: str, fps: int):
        try:
            import pygame
        except ImportError as e:  # pragma: no cover - depends on the extra
            from gymnasium.error import DependencyNotInstalled

            from gyro_env._util.optional import install_hint
            raise DependencyNotInstalled(
                f"pygame is not installed: {install_hint('pygame')}") from e
        self.pg = pygame
        self.mode, self.fps = mode, fps
        if mode == "human":
            pygame.display.init()
            self.window = pygame.display.set_mode((W, H))
            pygame.display.set_caption("MonopileCMG")
        else:
            self.window = None
        self.surf = pygame.Surface((W, H))
        self.clock = pygame.time.Clock()
        pygame.font.init()
        self.font = pygame.font.Font(None, 20)
        self._xs = np.linspace(-100.0, 100.0, 81)

    def _to_px(self, x_m: float, z_m: float, top_m: float) -> tuple[int, int]:
        """World (x right, z up, metres, crane tip at 0) to screen pixels."""
        return (int(round(W / 2 + x_m * PX_PER_M)), int(round((top_m - z_m) * PX_PER_M + 20)))

    def draw(self, engine, i: int):
        pg = self.pg
        s = engine.state[i]
        p = engine.pvec[i]
        cfg = engine.cfg
        par = cfg.params
        t = engine.time_s(i)
        top = 0.0                                  # crane tip at the top of the picture
        mwl = -par.crane_height_m
        surf = self.surf
        surf.fill(SKY)
        px = lambda x, z: self._to_px(x, z, top)   # noqa: E731
        # sea with the incident elevation along x (linear waves, the ramp applied)
        train = engine.trains[i]
        ramp = float(train.ramp(np.array([t]))[0])
        eta = np.cos(np.outer(self._xs, -train.k) + train.omega * t + train.phase) @ train.amplitude
        # vessel with crane boom and gripper, left of the pile
        deck = mwl + par.gripper_height_m
        hull = [px(-100, mwl - 6), px(-12, mwl - 6), px(-8, deck), px(-100, deck)]
        pg.draw.polygon(surf, VESSEL, hull)
        pg.draw.line(surf, VESSEL, px(-60, deck), px(0, 0), 5)
        # pile geometry from the state
        x, z, th = s[0], s[1], s[2]
        lcg = p[P_LCG]
        hook = (x - lcg * math.sin(th), z + lcg * math.cos(th))
        ax = (math.sin(th), -math.cos(th))             # along the pile, downwards
        L, r = par.pile_length_m, par.pile_diameter_m / 2
        nrm = (-ax[1], ax[0])
        corners = [(hook[0] + nrm[0] * r, hook[1] + nrm[1] * r),
                   (hook[0] - nrm[0] * r, hook[1] - nrm[1] * r),
                   (hook[0] - nrm[0] * r + ax[0] * L, hook[1] - nrm[1] * r + ax[1] * L),
                   (hook[0] + nrm[0] * r + ax[0] * L, hook[1] + nrm[1] * r + ax[1] * L)]
        pg.draw.polygon(surf, STEEL, [px(*c) for c in corners])
        # the sea drawn over the pile, translucent, so that its submerged part shows
        pts = [px(x, mwl + e * ramp) for x, e in zip(self._xs, eta)]
        sea = pg.Surface((W, H), pg.SRCALPHA)
        pg.draw.polygon(sea, SEA + (190,), pts + [(W, H), (0, H)])
        pg.draw.lines(sea, SEA_DARK + (255,), False, pts, 2)
        surf.blit(sea, (0, 0))
        pg.draw.line(surf, WIRE, px(0, 0), px(*hook), 2)
        # gripper arm from the deck to the pile axis at the gripper height
        zg = -p[P_DG]
        xg = x + (p[P_DG] + z) * math.tan(th)          # the pile axis at the gripper
        pg.draw.line(surf, VESSEL, px(-8, zg), px(xg - r, zg), 4)
        # CMG on the pile top: the ring seen edge-on, tilted by the gimbal offset
        off = s[3] - HALF_PI
        c = px(hook[0], hook[1] + 2.5)
        lx, lz = 7.0 * math.cos(off) * PX_PER_M, 7.0 * math.sin(off) * PX_PER_M
        pg.draw.line(surf, CMG, (c[0] - lx, c[1] + lz), (c[0] + lx, c[1] - lz), 6)
        # dials and text
        info = engine.info(i)
        self._dial((W - 70, 70), math.radians(info["wire_angle_deg"]) * 10.0,
                   f"wire {info['wire_angle_deg']:+.2f} deg (x10)", None)
        stop = cfg.end_stop_rad
        self._dial((W - 70, 190), off, f"gimbal {math.degrees(off):+.0f} deg", stop)
        lines = [f"t = {t:6.1f} s   Hs {info['hs_m']:.1f} m  Tp {info['tp_s']:.1f} s",
                 f"submergence {info['submergence_m']:.1f} m",
                 f"gripper {info['gripper_force_kN']:+.0f} kN",
                 f"CMG moment {info['cmg_moment_kNm']:+.0f} kNm",
                 f"gimbal rate {info['gimbal_rate_rad_s']:+.2f} rad/s"
                 + ("  [rate limit]" if info["at_rate_limit"] else "")]
        for j, line in enumerate(lines):
            surf.blit(self.font.render(line, True, TEXT), (10, 10 + 18 * j))
        return self._present()

    def _present(self):
        """Show the drawn surface (``human``) or return it as an ``(H, W, 3)`` array."""
        if self.mode == "human":
            self.window.blit(self.surf, (0, 0))
            self.pg.event.pump()
            self.pg.display.flip()
            self.clock.tick(self.fps)
            return None
        return np.transpose(np.array(self.pg.surfarray.pixels3d(self.surf)), (1, 0, 2)).copy()

    def _dial(self, centre, angle: float, label: str, stop: float | None) -> None:
        pg = self.pg
        r = 45
        pg.draw.circle(self.surf, (245, 245, 245), centre, r)
        pg.draw.circle(self.surf, TEXT, centre, r, 1)
        if stop is not None:
            for sgn in (-1, 1):
                a = sgn * stop
                pg.draw.line(self.surf, (200, 0, 0), centre,
                             (centre[0] + r * math.sin(a), centre[1] - r * math.cos(a)), 2)
        a = max(-math.pi, min(math.pi, angle))
        pg.draw.line(self.surf, TEXT, centre,
                     (centre[0] + r * math.sin(a), centre[1] - r * math.cos(a)), 3)
        img = self.font.render(label, True, TEXT)
        self.surf.blit(img, (centre[0] - img.get_width() // 2, centre[1] + r + 4))

    def close(self) -> None:
        if self.window is not None:
            self.pg.display.quit()
        self.pg.font.quit()


class Renderer3D(Renderer):
    """Two views of ``MonopileCMG3D-v0``: from the side (``x-z``, the vessel's plane) and
    from the front (``y-z``), each to scale (3.2 px/m), and a plan-view dial of the wire's
    direction (angle x 10)."""

    PX = 3.2

    def _view(self, origin_px: tuple[int, int], h: float, z: float) -> tuple[int, int]:
        return (int(round(origin_px[0] + h * self.PX)), int(round(origin_px[1] - z * self.PX)))

    def draw(self, engine, i: int = 0):
        pg = self.pg
        surf = self.surf
        surf.fill(SKY)
        plant = engine.plants[i]
        par = plant.params
        s = engine.state[i]
        x, y, z, th, ch = s[0], s[1], s[2], s[3], s[4]
        lcg = plant.scenario.cg_from_top_m
        a = np.array([-math.sin(th) * math.cos(ch), -math.sin(ch), math.cos(th) * math.cos(ch)])
        r = np.array([x, y, z])
        hook = r + lcg * a
        bottom = hook - par.pile_length_m * a
        mwl = -par.crane_height_m
        info = engine.info(i)
        eta = info["surface_elevation_m"]
        for k, (idx, label) in enumerate(((0, "side (x-z)"), (1, "front (y-z)"))):
            o = (150 + 300 * k, 60)
            sea_top = self._view(o, -45, mwl + eta)[1]
            sea = pg.Surface((280, H - sea_top), pg.SRCALPHA)
            sea.fill(SEA + (150,))
            pg.draw.line(surf, WIRE, self._view(o, 0, 0), self._view(o, hook[idx], hook[2]), 2)
            pg.draw.line(surf, STEEL, self._view(o, hook[idx], hook[2]),
                         self._view(o, bottom[idx], bottom[2]),
                         max(2, int(par.pile_diameter_m * self.PX)))
            zg = -par.gripper_depth_below_tip_m
            pg.draw.line(surf, VESSEL, self._view(o, -40, zg), self._view(o, -6, zg), 4)
            surf.blit(sea, (o[0] - 140, sea_top))
            surf.blit(self.font.render(label, True, TEXT), (o[0] - 40, H - 24))
        wi, wc = math.radians(info["wire_inplane_deg"]), math.radians(info["wire_crossplane_deg"])
        c = (W - 70, 80)
        pg.draw.circle(surf, (245, 245, 245), c, 45)
        pg.draw.circle(surf, TEXT, c, 45, 1)
        pg.draw.line(surf, TEXT, c, (c[0] + 45 * min(1, 10 * wi), c[1] - 45 * min(1, 10 * wc)), 3)
        lines = [f"t = {info['time_s']:6.1f} s  Hs {info['hs_m']:.1f} m  Tp {info['tp_s']:.1f} s"
                 f"  heading {info['heading_deg']:+.0f} deg",
                 f"wire {info['wire_angle_deg']:.2f} deg   yaw {info['yaw_deg']:+.2f} deg",
                 f"gripper {info['gripper_force_kN']:.0f} kN",
                 "gimbals " + " ".join(f"{g:+.0f}" for g in info["gimbal_angle_deg"]) + " deg"]
        for j, line in enumerate(lines):
            surf.blit(self.font.render(line, True, TEXT), (10, 10 + 18 * j))
        return self._present()
