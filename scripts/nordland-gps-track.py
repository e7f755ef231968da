#!/usr/bin/python3
"""Writes a synthetic GPS track for each season of the Nordland frames (data/nordland-64x32), as a camera log has.

No real GPS log ships with data/nordland-64x32 (its "position" is the frame index), so
this makes one that is true to the data: frame i of summer and frame i of winter are the same
place, so both tracks put frame i at the same point of one made-up railway line, 10 m apart,
starting near Trondheim (63.43 N, 10.40 E) and bending north-east; each fix gets GPS noise
(2 m standard deviation, independent per season), and a time: summer one frame every 1.0 s,
winter every 1.2 s with a 60 s stop at a station before frame 900 (a time gap, where
`seqmatchnet dataset images --gap-seconds 30` starts a new sequence).

Writes OUT/summer.csv and OUT/winter.csv with columns image,lat,lon,t (t as ISO 8601, UTC),
one row per frame, image = the file name scripts/nordland-to-png.py gives the frame (i.png).
Needs Debian's python3-numpy only.

Usage: scripts/nordland-gps-track.py [--frames 1800] [--out runs/nordland-images]
"""
import argparse
import datetime
import math
import os

import numpy as np

EARTH_RADIUS = 6371000.0  # metres (spherical, for laying out the made-up line)


def route_points(frames: int, spacing: float) -> np.ndarray:
    """[frames, 2] latitude, longitude (degrees) of points `spacing` metres apart along the line."""
    lat, lon = math.radians(63.43), math.radians(10.40)
    out = np.empty((frames, 2))
    for i in range(frames):
        out[i] = math.degrees(lat), math.degrees(lon)
        heading = math.radians(20.0 + 25.0 * math.sin(i / 300.0))  # from north, slowly bending
        lat += spacing * math.cos(heading) / EARTH_RADIUS
        lon += spacing * math.sin(heading) / (EARTH_RADIUS * math.cos(lat))
    return out


def write_track(path: str, points: np.ndarray, times: np.ndarray, noise_seed: int) -> None:
    rng = np.random.default_rng(noise_seed)
    north = rng.normal(0.0, 2.0, len(points))
    east = rng.normal(0.0, 2.0, len(points))
    start = datetime.datetime(2021, 3, 5, 10, 0, 0, tzinfo=datetime.timezone.utc)
    with open(path + ".tmp", "w") as f:
        f.write("image,lat,lon,t\n")
        for i, ((lat, lon), t) in enumerate(zip(points, times)):
            lat_n = lat + math.degrees(north[i] / EARTH_RADIUS)
            lon_n = lon + math.degrees(east[i] / (EARTH_RADIUS * math.cos(math.radians(lat))))
            stamp = (start + datetime.timedelta(seconds=float(t))).isoformat(timespec="milliseconds").replace("+00:00", "Z")
            f.write(f"{i}.png,{lat_n:.8f},{lon_n:.8f},{stamp}\n")
    os.replace(path + ".tmp", path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=1800)
    parser.add_argument("--out", default="runs/nordland-images")
    a = parser.parse_args()
    os.makedirs(a.out, exist_ok=True)
    points = route_points(a.frames, 10.0)
    summer = np.arange(a.frames) * 1.0
    winter = np.arange(a.frames) * 1.2 + np.where(np.arange(a.frames) >= min(900, a.frames), 60.0, 0.0)
    write_track(os.path.join(a.out, "summer.csv"), points, summer, 1)
    write_track(os.path.join(a.out, "winter.csv"), points, winter, 2)
    print(f"wrote {a.out}/summer.csv and {a.out}/winter.csv ({a.frames} fixes each)")


if __name__ == "__main__":
    main()
