#!/usr/bin/env python3
"""Generates the "real floor" worlds: map_server maps in the style of SLAM maps of real buildings.

Deterministic (one seed per map): re-running rewrites identical files. Run from anywhere:
  /usr/bin/python3 worlds/make_floors.py
What makes them look like SLAM maps (and what a wall follower must cope with):
  - walls 1-3 cells thick with sub-cell jitter and small breaks (the laser sees through them);
  - angled walls; glass facades drawn as mullion dots (0.7 m apart) with unknown space behind;
  - furniture as rough blobs, chairs as clusters of 4-5 leg dots, isolated speckle;
  - islands (cabinets, reception desks, pillars, a building core);
  - doors of 0.9 m (narrower than body + margin: a wall to the planner) and 1.2 m (passable);
  - a 1.6 m corridor section; unknown (grey, 205) outside the building and in unmapped rooms.
Pixel values as map_server expects with negate 0: 0 occupied, 254 free, 205 unknown.
"""
import math
import os

import numpy as np
from PIL import Image, ImageDraw

HERE = os.path.dirname(os.path.abspath(__file__))
FREE, UNKNOWN, OCC = 254, 205, 0


class Floor:
    """A floor drawn in metres (x right, y up) onto a map_server image (row 0 = largest y)."""

    def __init__(self, width_m, height_m, res, seed, margin=1.0):
        self.res = res
        self.xmin, self.ymin = -margin, -margin
        self.w = int(round((width_m + 2 * margin) / res))
        self.h = int(round((height_m + 2 * margin) / res))
        self.img = Image.new("L", (self.w, self.h), UNKNOWN)
        self.draw = ImageDraw.Draw(self.img)
        self.rng = np.random.default_rng(seed)

    def px(self, x, y):
        return ((x - self.xmin) / self.res, (self.ymin + self.h * self.res - y) / self.res)

    def poly(self, pts, value):
        self.draw.polygon([self.px(*p) for p in pts], fill=value)

    def rect(self, x0, y0, x1, y1, value):
        self.poly([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], value)

    def wall(self, p0, p1, doors=(), thick=0.1, breaks=0.03):
        """A noisy wall from p0 to p1; doors: (distance of the centre from p0 [m], width [m])."""
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        length = float(np.linalg.norm(p1 - p0))
        d = (p1 - p0) / length
        n = np.array([-d[1], d[0]])
        gaps = [(c - w / 2.0, c + w / 2.0) for c, w in doors]
        step = 0.25
        s = 0.0
        while s < length - 1e-9:
            e = min(length, s + step)
            mid = 0.5 * (s + e)
            if any(a - 1e-9 <= mid <= b + 1e-9 for a, b in gaps):
                s = e
                continue
            # clip at door edges exactly (door widths are what they say)
            for a, b in gaps:
                if s < a < e:
                    e = a
                if s < b < e:
                    s = b
            if self.rng.random() < breaks:  # a break of about one cell
                s = e
                continue
            t = max(self.res, thick + self.rng.normal(0.0, 0.3 * self.res))
            j0, j1 = self.rng.normal(0.0, 0.25 * self.res, 2)
            a0 = p0 + s * d + j0 * n
            a1 = p0 + e * d + j1 * n
            h = 0.5 * t
            self.poly([a0 + h * n, a1 + h * n, a1 - h * n, a0 - h * n], OCC)
            s = e

    def walls(self, pts, closed=True, **kw):
        k = len(pts) if closed else len(pts) - 1
        for i in range(k):
            self.wall(pts[i], pts[(i + 1) % len(pts)], **kw)

    def dot(self, x, y, r):
        cx, cy = self.px(x, y)
        rp = max(0.5, r / self.res)
        self.draw.ellipse([cx - rp, cy - rp, cx + rp, cy + rp], fill=OCC)

    def glass(self, p0, p1, spacing=0.7):
        """A glass facade: the laser sees the mullions only (dots every spacing metres)."""
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
        length = float(np.linalg.norm(p1 - p0))
        k = max(1, int(round(length / spacing)))
        for i in range(k + 1):
            q = p0 + (p1 - p0) * i / k
            self.dot(q[0], q[1], 0.06)

    def blob(self, x, y, w, h, angle=0.0, rough=0.04):
        """Furniture: a rotated rectangle with a rough outline (desk, sofa, cabinet)."""
        c, s = math.cos(angle), math.sin(angle)
        pts = []
        for u, v in [(-1, -1), (1, -1), (1, 1), (-1, 1)]:
            for f in np.linspace(0.0, 1.0, 4, endpoint=False):
                pts.append((u, v, f))
        corners = [(-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)]
        outline = []
        for i in range(4):
            a, b = np.array(corners[i]), np.array(corners[(i + 1) % 4])
            for f in np.linspace(0.0, 1.0, 5, endpoint=False):
                q = a + f * (b - a) + self.rng.normal(0.0, rough, 2)
                outline.append((x + c * q[0] - s * q[1], y + s * q[0] + c * q[1]))
        self.poly(outline, OCC)

    def chair(self, x, y, angle=None):
        """A chair as the laser sees it at flight height: 4-5 leg dots within ~0.5 m."""
        a0 = self.rng.uniform(0, 2 * math.pi) if angle is None else angle
        legs = 5 if self.rng.random() < 0.5 else 4
        r = 0.25 if legs == 5 else 0.22
        for i in range(legs):
            a = a0 + 2 * math.pi * i / legs
            self.dot(x + r * math.cos(a), y + r * math.sin(a), 0.03)

    def speckle(self, x0, y0, x1, y1, n):
        """Isolated false hits, one cell each."""
        for _ in range(n):
            self.dot(self.rng.uniform(x0, x1), self.rng.uniform(y0, y1), 0.5 * self.res)

    def save(self, name, start, comment, texture="textures/concrete.png"):
        # An image that starts solid unknown is clean outside; speckle only where free.
        arr = np.asarray(self.img, dtype=np.uint8)
        with open(os.path.join(HERE, name + ".pgm"), "wb") as f:
            f.write(b"P5\n%d %d\n255\n" % (self.w, self.h))
            f.write(arr.tobytes())
        with open(os.path.join(HERE, name + ".yaml"), "w") as f:
            f.write("# %s\n# Generated by worlds/make_floors.py (SLAM-style map, see worlds/README.md).\n" % comment)
            f.write("image: %s.pgm\nmode: trinary\nresolution: %.3f\norigin: [%.3f, %.3f, 0.0]\n"
                    % (name, self.res, self.xmin, self.ymin))
            f.write("negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
            f.write("start_pose: [%.3f, %.3f, %.5f]\n" % tuple(start))
            f.write("floor_texture: %s\nfloor_texture_size: 3.00\nwall_height: 3.00\n" % texture)


def lab_ring():
    """University lab ring, 30 x 22 m, 0.05 m cells: a ring corridor (1.6 m south and east, 2.4 m
    north) around a lab with 1.2 m doors, offices off it behind 0.9 m doors, an open bay in the
    west with a cabinet island, benches and chairs."""
    f = Floor(30, 22, 0.05, seed=101)
    f.rect(0, 0, 30, 22, FREE)
    f.walls([(0, 0), (30, 0), (30, 22), (0, 22)])
    # lab block 8..22 x 6..16, doors 1.2 m (south, north), interior benches
    f.wall((8, 6), (22, 6), doors=[(7.0, 1.2)])
    f.wall((22, 6), (22, 16))
    f.wall((22, 16), (8, 16), doors=[(9.0, 1.2)])
    f.wall((8, 16), (8, 6), doors=[(5.0, 0.9)])
    for bx in (11.5, 18.5):
        f.blob(bx, 11.0, 4.0, 1.0, rough=0.03)
    f.chair(11.0, 9.7); f.chair(18.0, 12.3)
    # south offices 8..30 x 0..4.4 behind 0.9 m doors (one 1.2 m door into a furnished office)
    f.wall((8, 4.4), (22, 4.4), doors=[(2.0, 0.9), (6.5, 1.2), (11.0, 0.9)])
    f.wall((22, 4.4), (23.6, 4.4))
    for x in (8, 12.5, 17, 22):
        f.wall((x, 0), (x, 4.4))
    f.blob(15.5, 1.3, 1.6, 0.8, angle=0.1); f.chair(15.0, 2.5)
    # east corridor 22..23.6, offices 23.6..30 behind 0.9 m doors
    f.wall((23.6, 4.4), (23.6, 17.6), doors=[(3.0, 0.9), (8.0, 0.9)])
    f.wall((23.6, 4.4), (30, 4.4))
    f.wall((23.6, 11.0), (30, 11.0))
    f.rect(24.5, 12.0, 29.5, 16.5, UNKNOWN)  # an office never mapped
    f.wall((23.6, 17.6), (23.6, 18.4))
    # north offices 8..30 x 18.4..22 behind 0.9 m doors
    f.wall((8, 18.4), (30, 18.4), doors=[(3.0, 0.9), (10.0, 0.9), (17.0, 0.9)])
    for x in (15, 22):
        f.wall((x, 18.4), (x, 22))
    f.wall((8, 18.4), (8, 22))
    # west bay 0..8: cabinet island, desk, chair clusters, speckle
    f.blob(4.0, 11.0, 1.2, 1.2, rough=0.02)
    f.blob(1.0, 4.0, 0.8, 2.5, rough=0.03)
    for cx, cy in [(3.0, 16.5), (5.0, 17.5), (2.5, 6.5)]:
        f.chair(cx, cy)
    f.speckle(0.5, 0.5, 7.5, 21.5, 12)
    f.save("lab_ring", (10.0, 5.2, 0.0),
           "University lab ring, 30 x 22 m: 1.6 m corridors, lab with 1.2 m doors, 0.9 m office doors, "
           "west bay with a cabinet island; start in the 1.6 m south corridor heading +x.")


def lobby():
    """Lobby, 28 x 20 m, 0.05 m cells: angled walls, a glass facade, a round reception desk
    (island), sofas, chair clusters, an unmapped alcove."""
    f = Floor(28, 20, 0.05, seed=202)
    outline = [(0, 0), (20, 0), (28, 6), (28, 14), (22, 20), (6, 20), (0, 12)]
    f.poly(outline, FREE)
    f.wall((0, 0), (20, 0), doors=[(10.0, 0.9)])
    f.glass((20, 0), (28, 6))          # glass: mullions only, unknown outside
    f.wall((28, 6), (28, 14))
    f.wall((28, 14), (22, 20))
    f.wall((22, 20), (6, 20), doors=[(4.0, 0.9)])
    f.wall((6, 20), (0, 12))
    f.wall((0, 12), (0, 0))
    # angled partition (30 deg) from the north wall into the room, ending free
    f.wall((12, 20), (12 + 5 * math.cos(-1.05), 20 + 5 * math.sin(-1.05)))
    # reception desk: round island radius 1.2 m
    cx, cy = 15.0, 9.0
    f.poly([(cx + 1.2 * math.cos(a), cy + 1.2 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 40)], OCC)
    # seating: sofas and coffee tables with chairs
    f.blob(5.0, 5.0, 2.0, 0.8, angle=0.3)
    f.blob(5.0, 7.5, 0.8, 0.8)
    for a in (0.0, 1.6, 3.1):
        f.chair(5.0 + 1.0 * math.cos(a), 7.5 + 1.0 * math.sin(a))
    f.blob(21.0, 14.0, 1.8, 0.8, angle=-0.8)
    f.chair(19.8, 12.8); f.chair(22.5, 12.0)
    # unmapped alcove in the west (grey directly against free space)
    f.poly([(0.1, 13.5), (2.0, 16.4), (3.5, 15.2), (1.0, 12.6)], UNKNOWN)
    f.speckle(1.0, 1.0, 26.0, 18.0, 15)
    f.save("lobby", (10.0, 18.8, 0.0),
           "Lobby, 28 x 20 m: angled walls, glass facade (mullions 0.7 m apart), round reception desk, "
           "seating and chairs, 0.9 m doors; start heading +x with the north wall 1.2 m on the left.")


def uni_corridor():
    """University corridor, 50 x 14 m, 0.1 m cells: a 2.5 m corridor with a 1.6 m section, rooms
    on both sides behind 0.9 m and 1.2 m doors, a foyer in the west, a stairwell never mapped."""
    f = Floor(50, 14, 0.1, seed=303)
    f.rect(0, 0, 50, 14, FREE)
    f.walls([(0, 0), (50, 0), (50, 14), (0, 14)])
    ys, yn = 5.75, 8.25
    # corridor walls from the foyer (x < 6) to the east end; 1.6 m section at x 24..30
    south_doors = [(3.0, 0.9), (9.0, 1.2), (27.0, 0.9), (33.0, 1.2)]
    north_doors = [(3.0, 1.2), (9.0, 0.9), (27.0, 1.2), (33.0, 0.9)]
    f.wall((6, ys), (24, ys), doors=[(c, w) for c, w in south_doors if c < 18])
    f.wall((30, ys), (50, ys), doors=[(c - 24, w) for c, w in south_doors if c > 24])
    f.wall((6, yn), (24, yn), doors=[(c, w) for c, w in north_doors if c < 18])
    f.wall((30, yn), (50, yn), doors=[(c - 24, w) for c, w in north_doors if c > 24])
    # narrow section: cabinets along the south side leave 1.6 m
    f.wall((24, ys), (24, yn - 1.6 - 0.05)); f.wall((30, ys), (30, yn - 1.6 - 0.05))
    f.rect(24, ys, 30, yn - 1.6, OCC)
    f.wall((24, yn), (30, yn))
    # room walls
    for x in (6, 12, 18, 24, 30, 36, 42):
        f.wall((x, 0), (x, ys)); f.wall((x, yn), (x, 14))
    # foyer 0..6: a pillar, chairs
    f.blob(3.0, 7.0, 0.5, 0.5, rough=0.01)
    f.chair(1.2, 2.0); f.chair(2.0, 11.5)
    # rooms: desks and chairs
    for x0 in (6, 12, 30, 36):
        f.blob(x0 + 3.0, 2.2, 3.0, 1.0); f.chair(x0 + 2.2, 3.4); f.chair(x0 + 3.8, 3.4)
        f.blob(x0 + 3.0, 11.6, 3.0, 1.0); f.chair(x0 + 3.0, 10.4)
    f.rect(42.2, 8.4, 49.9, 13.9, UNKNOWN)  # stairwell never mapped
    f.speckle(0.5, 0.5, 5.5, 13.5, 6)
    f.save("uni_corridor", (4.0, 9.0, 0.0),
           "University corridor, 50 x 14 m: 2.5 m corridor with a 1.6 m section (x 24-30), rooms behind "
           "0.9 m and 1.2 m doors, foyer with a pillar; start in the foyer heading +x.", texture="textures/linoleum.png")


def office():
    """Office floor, 60 x 58 m, 0.1 m cells: a building core (12 x 8 m, closed), columns on a
    7.5 m grid, open-plan desk rows with chairs, meeting rooms on the perimeter (0.9 m and 1.2 m
    doors), a 1.6 m corridor between meeting rooms, an angled corner, unmapped rooms."""
    f = Floor(60, 58, 0.1, seed=404)
    outline = [(0, 0), (52, 0), (60, 8), (60, 58), (0, 58)]
    f.poly(outline, FREE)
    f.walls(outline)
    # core
    f.rect(24, 25, 36, 33, UNKNOWN)
    f.walls([(24, 25), (36, 25), (36, 33), (24, 33)])
    # columns
    for cx in (7.5, 15, 22.5, 37.5, 45, 52.5):
        for cy in (7.5, 15, 22.5, 35.5, 43, 50.5):
            f.blob(cx, cy, 0.5, 0.5, rough=0.01)
    # meeting rooms along the north wall 0..60 x 53..58 with a 1.6 m corridor in front
    # (y 51.4..53) between them and a row of cabinets
    f.wall((0, 53), (40, 53), doors=[(4, 0.9), (12, 1.2), (20, 0.9), (28, 0.9), (36, 1.2)])
    for x in (8, 16, 24, 32, 40):
        f.wall((x, 53), (x, 58))
    f.rect(8.5, 50.6, 39.5, 51.4, OCC)  # cabinets: the corridor y 51.4..53 is 1.6 m
    f.rect(16.5, 53.5, 23.5, 57.5, UNKNOWN)  # a room never mapped
    f.blob(12, 55.5, 3, 1.2); f.blob(36, 55.5, 3, 1.2)
    # meeting rooms along the west wall x 0..5, y 10..40 behind 0.9 m doors
    f.wall((5, 10), (5, 40), doors=[(5, 0.9), (15, 0.9), (25, 1.2)])
    for y in (10, 20, 30, 40):
        f.wall((0, y), (5, y))
    # open plan: desk rows with chairs, east and south
    for x0 in (40, 47):
        for y0 in (14, 20, 40, 46):
            f.blob(x0 + 2.0, y0, 4.0, 1.6, rough=0.03)
            for k in range(3):
                f.chair(x0 + 0.7 + 1.3 * k, y0 - 1.4)
    for x0 in (10, 17, 40):
        f.blob(x0 + 2.0, 4.0, 4.0, 1.6, rough=0.03)
        for k in range(3):
            f.chair(x0 + 0.7 + 1.3 * k, 5.4)
    # kitchen island and sofa in the west open area
    f.blob(14.0, 29.0, 2.4, 1.2); f.chair(14.0, 27.3); f.chair(12.4, 29.0)
    f.blob(12.0, 44.0, 2.2, 0.9, angle=0.5)
    f.speckle(6, 6, 58, 50, 40)
    f.save("office", (30.0, 1.2, np.pi),
           "Office floor, 60 x 58 m: building core, columns on a 7.5 m grid, desk rows with chairs, "
           "meeting rooms with 0.9 m and 1.2 m doors, a 1.6 m corridor (y 51.4-53); start heading -x, "
           "the south wall 1.2 m on the left.", texture="textures/carpet.png")


def main():
    lab_ring()
    lobby()
    uni_corridor()
    office()


if __name__ == "__main__":
    main()
