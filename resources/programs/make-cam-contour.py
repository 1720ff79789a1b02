#!/usr/bin/env python3
"""Writes cam-contour.ngc: a dense CAM-style contour, as a CAM post-processor would.

The curve is a lobed ellipse about the workspace centre (X1150 Y-550, as contour-pocket.ngc):
    x = cx + (A + L cos 6t) cos t,   y = cy + (B + L cos 6t) sin t,   t in [0, 2 pi)
cut into G1 chords the way CAM does: each chord as long as a chord tolerance allows on the
local curvature (sagitta = l^2 / (8 rho)), kept between 0.05 and 0.2 mm.

    python3 resources/programs/make-cam-contour.py > resources/programs/cam-contour.ngc

With --rounds N the contour is cut N times over without a stop (a long program for the
client's memory and throughput: N = 1000 is about 10^6 lines):

    python3 resources/programs/make-cam-contour.py --rounds 1000 > /tmp/cam-contour-1e6.ngc
"""
import argparse
import math

CX, CY = 1150.0, -550.0  # mm: the workspace centre of the default machine
A, B, L = 35.0, 25.0, 3.0  # mm: semi-axes and lobe depth
TOLERANCE = 0.0005  # mm: largest chord sagitta
# mm; the coordinates are written to 1 um, which can lengthen a chord by up to 1.5 um
MIN_CHORD, MAX_CHORD = 0.05, 0.2 - 0.0015
FEED = 1500  # mm/min along the path
STEPS = 200000  # samples of t for the arc length and curvature


def point(t):
    r = L * math.cos(6 * t)
    return CX + (A + r) * math.cos(t), CY + (B + r) * math.sin(t)


def curvature_radius(t, h=1e-5):
    (x0, y0), (x1, y1), (x2, y2) = point(t - h), point(t), point(t + h)
    dx, dy = (x2 - x0) / (2 * h), (y2 - y0) / (2 * h)
    ddx, ddy = (x2 - 2 * x1 + x0) / h**2, (y2 - 2 * y1 + y0) / h**2
    cross = abs(dx * ddy - dy * ddx)
    return math.inf if cross == 0 else (dx * dx + dy * dy) ** 1.5 / cross


def chords():
    """Points along the curve, from t = 0 back to it, chords sized by the tolerance. The last
    two chords share what is left, so that none is shorter than MIN_CHORD."""
    ts = [0.0]
    travelled, target = 0.0, 0.0
    last_t, last = 0.0, point(0.0)
    for k in range(1, STEPS):
        t = 2 * math.pi * k / STEPS
        p = point(t)
        step = math.dist(last, p)
        if target == 0.0:
            rho = curvature_radius(t)
            target = min(MAX_CHORD, max(MIN_CHORD, math.sqrt(8 * rho * TOLERANCE)))
        if travelled + step > target:  # the chord ends at the last sample within it
            ts.append(last_t)
            travelled, target = 0.0, 0.0
        travelled += step
        last_t, last = t, p
    ts.append(2 * math.pi)
    if math.dist(point(ts[-2]), point(ts[-1])) < MIN_CHORD:
        ts[-2] = (ts[-3] + ts[-1]) / 2
    return [point(t) for t in ts[:-1]] + [point(0.0)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=1, help="times round the contour")
    rounds = parser.parse_args().rounds
    points = [(round(x, 3), round(y, 3)) for x, y in chords()]  # as written
    lengths = [math.dist(a, b) for a, b in zip(points, points[1:])]
    print("%")
    print("(ARCHI - cam-contour.ngc: a dense CAM-style contour, written by make-cam-contour.py)")
    print(f"(Lobed ellipse about X{CX:.0f} Y{CY:.0f}: semi-axes {A:g} x {B:g} mm, six {L:g} mm lobes)")
    print(f"({len(lengths)} G1 chords of {min(lengths):.3f} to {max(lengths):.3f} mm, "
          f"tolerance {TOLERANCE * 1000:g} um, {sum(lengths):.1f} mm around)")
    print("(F is the feed along the path, mm/min; the corners blend within the configured tolerance.)")
    n = 10
    # Line numbers N stay within the parser's ±10^6: a long program has none.
    N = (lambda n: f"N{n} ") if rounds == 1 else (lambda n: "")
    print(f"{N(n)}G17 G21 G40 G49 G80 G90 G94")
    n += 10
    x, y = points[0]
    print(f"{N(n)}G0 X{x:.3f} Y{y:.3f} C0 (start of the contour)")
    n += 10
    x, y = points[1]
    print(f"{N(n)}G1 X{x:.3f} Y{y:.3f} F{FEED}")
    for x, y in points[2:] + points[1:] * (rounds - 1):
        n += 10
        print(f"{N(n)}X{x:.3f} Y{y:.3f}")
    n += 10
    print(f"{N(n)}G0 X{CX:.0f} Y{CY:.0f} (back to the centre)")
    n += 10
    print(f"{N(n)}M2")
    print("%")


if __name__ == "__main__":
    main()
