#!/usr/bin/python3
"""Writes one season of the Nordland frames (data/nordland-64x32) as a ROS 1 bag, the way a robot records a drive.

A robot's drive comes as a bag: a camera topic and a GPS topic. This writes OUT/<season>.bag with
the season's frames (data/nordland-64x32/<season>_pixels.npy, uint8 [1800, 32, 64]) as
sensor_msgs/Image (mono8) on /camera/image_raw, and the positions of the synthetic GPS track
scripts/nordland-gps-track.py writes (OUT/<season>.csv: image,lat,lon,t; run it first) as
sensor_msgs/NavSatFix on /gps/fix. Each message is stamped in its header and recorded at that
time; the GPS fix of frame i is stamped 0.3 s before the frame (a GPS and a camera do not tick
together; one more follows the last frame), and one fix in fifty is a NO_FIX with no position,
as receivers report.

Needs Debian's python3-numpy, python3-rosbag and python3-sensor-msgs (scripts/install-deps.sh).

Usage: scripts/nordland-to-bag.py [--season winter] [--data data/nordland-64x32]
                                  [--out runs/nordland-images]
"""
import argparse
import csv
import datetime
import os
import sys

import numpy as np


def seconds_of(iso: str) -> float:
    return datetime.datetime.fromisoformat(iso.replace("Z", "+00:00")).timestamp()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--season", default="winter", choices=["summer", "winter"])
    parser.add_argument("--data", default="data/nordland-64x32")
    parser.add_argument("--out", default="runs/nordland-images")
    a = parser.parse_args()
    pixels_file = os.path.join(a.data, f"{a.season}_pixels.npy")
    track_file = os.path.join(a.out, f"{a.season}.csv")
    for needed, what in ((pixels_file, "the Nordland frames of data/nordland-64x32"), (track_file, "run scripts/nordland-gps-track.py first")):
        if not os.path.exists(needed):
            print(f"scripts/nordland-to-bag.py: {needed}: not found ({what})", file=sys.stderr)
            return 2
    import genpy
    import rosbag
    from sensor_msgs.msg import Image, NavSatFix, NavSatStatus

    pixels = np.load(pixels_file)
    with open(track_file) as f:
        rows = list(csv.DictReader(f))
    if len(rows) != len(pixels):
        print(f"scripts/nordland-to-bag.py: {track_file} has {len(rows)} rows, expected {len(pixels)}", file=sys.stderr)
        return 2
    out = os.path.join(a.out, f"{a.season}.bag")
    with rosbag.Bag(out + ".tmp", "w") as bag:
        for i, (frame, row) in enumerate(zip(pixels, rows)):
            t = seconds_of(row["t"])
            fix = NavSatFix()
            fix.header.stamp = genpy.Time.from_sec(t - 0.3)
            fix.header.frame_id = "gps"
            if i % 50 == 25:
                fix.status.status = NavSatStatus.STATUS_NO_FIX
                fix.latitude = fix.longitude = float("nan")
            else:
                fix.status.status = NavSatStatus.STATUS_FIX
                fix.latitude, fix.longitude = float(row["lat"]), float(row["lon"])
            fix.altitude = 20.0
            bag.write("/gps/fix", fix, fix.header.stamp)
            image = Image()
            image.header.stamp = genpy.Time.from_sec(t)
            image.header.frame_id = "camera"
            image.height, image.width = frame.shape
            image.encoding = "mono8"
            image.step = image.width
            image.data = np.ascontiguousarray(frame, dtype=np.uint8).tobytes()
            bag.write("/camera/image_raw", image, image.header.stamp)
        last = NavSatFix()  # the receiver's next tick, so that the last frame lies inside the track
        last.header.stamp = genpy.Time.from_sec(seconds_of(rows[-1]["t"]) + 0.7)
        last.status.status = NavSatStatus.STATUS_FIX
        last.latitude, last.longitude, last.altitude = float(rows[-1]["lat"]), float(rows[-1]["lon"]), 20.0
        bag.write("/gps/fix", last, last.header.stamp)
    os.replace(out + ".tmp", out)
    no_fix = sum(1 for i in range(len(rows)) if i % 50 == 25)
    print(f"{out}: {len(pixels)} frames on /camera/image_raw, {len(rows) + 1} NavSatFix messages on /gps/fix "
          f"({no_fix} of them NO_FIX)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
