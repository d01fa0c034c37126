#!/usr/bin/env python3
"""An independent reader of smokebench's MCAP recordings.

Usage: check_mcap.py RECORDING.mcap RENDER_DIR

RECORDING.mcap is `smokebench render SCENE --mcap REC --from 0 --to 0 --step 5` and RENDER_DIR
is `smokebench render SCENE --time 0 --out RENDER_DIR` of the same scene and seed (the same
frame, written as PNG, PLY and sensors.toml). With the Python `mcap` and `mcap-ros2-support`
packages (not smokebench's code), this decodes every message of the recording and checks the
message counts per topic, the PointCloud2 field names, CameraInfo against sensors.toml, a known
pixel of each LWIR image and truth depth against the PNGs, and a known LIDAR point against the
PLY after applying /tf_static. Exits 1 with a message on the first failure.
"""

import math
import struct
import sys
import tomllib
from pathlib import Path

import png
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


def fail(msg):
    print(f"check_mcap: FAIL: {msg}")
    sys.exit(1)


def quat_rotate(q, v):
    """Rotates v by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    # t = 2 q_vec x v; v' = v + w t + q_vec x t
    tx = 2 * (y * v[2] - z * v[1])
    ty = 2 * (z * v[0] - x * v[2])
    tz = 2 * (x * v[1] - y * v[0])
    return (
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    )


def read_png(path):
    w, h, rows, _ = png.Reader(filename=str(path)).read()
    return w, h, [list(r) for r in rows]


def ply_first_vertex(path):
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    props = [l.split() for l in header.splitlines() if l.startswith("property")]
    fmt = {"float": "f", "double": "d", "uchar": "B", "int": "i", "uint": "I", "short": "h", "ushort": "H"}
    layout = "<" + "".join(fmt[p[1]] for p in props)
    values = struct.unpack_from(layout, data, end)
    return dict(zip((p[2] for p in props), values))


def main():
    if len(sys.argv) != 3:
        fail(__doc__)
    rec_path, render = Path(sys.argv[1]), Path(sys.argv[2])
    sensors = tomllib.loads((render / "sensors.toml").read_text())
    counts, messages = {}, {}
    with rec_path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        if summary is None or not summary.chunk_indexes:
            fail("no summary section with chunk indexes")
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            messages.setdefault(channel.topic, (schema.name, decoded))
    expected = {"/tf_static": 1}
    for c in sensors.get("cameras", []):
        expected[f"/{c['name']}/camera_info"] = 1
        expected[f"/{c['name']}/truth_depth"] = 1
        if c["kind"] in ("lwir", "visual", "depth"):
            expected[f"/{c['name']}/image_raw"] = 1
    for l in sensors.get("lidars", []):
        expected[f"/{l['name']}/points"] = 1
    if counts != expected:
        fail(f"message counts {counts} != expected {expected}")

    # Transforms: world -> every sensor frame.
    _, tf = messages["/tf_static"]
    tfs = {t.child_frame_id: t for t in tf.transforms}
    for t in tf.transforms:
        if t.header.frame_id != "world":
            fail(f"/tf_static parent {t.header.frame_id} is not world")

    # Cameras: CameraInfo as sensors.toml says; a known pixel of each LWIR image and truth depth.
    for c in sensors.get("cameras", []):
        name = c["name"]
        _, info = messages[f"/{name}/camera_info"]
        got = (info.width, info.height, info.k[0], info.k[2], info.k[4], info.k[5], info.d[0], info.d[1])
        want = (c["width"], c["height"], c["fx"], c["cx"], c["fy"], c["cy"], c["k1"], c["k2"])
        if any(abs(a - b) > 1e-9 for a, b in zip(got, want)):
            fail(f"{name} CameraInfo {got} != sensors.toml {want}")
        if info.header.frame_id != f"{name}_optical" or f"{name}_optical" not in tfs:
            fail(f"{name}: CameraInfo frame {info.header.frame_id} has no /tf_static entry")
        u, v = c["height"] // 2, c["width"] // 3
        if c["kind"] == "lwir":
            _, img = messages[f"/{name}/image_raw"]
            if img.encoding != "mono16" or img.is_bigendian:
                fail(f"{name}: encoding {img.encoding}")
            px = struct.unpack_from("<H", bytes(img.data), u * img.step + 2 * v)[0]
            w, h, rows = read_png(render / f"{name}_lwir_raw.png")
            if (w, h) != (img.width, img.height) or rows[u][v] != px:
                fail(f"{name}: pixel ({u},{v}) {px} != PNG {rows[u][v]}")
        _, depth = messages[f"/{name}/truth_depth"]
        if depth.encoding != "32FC1":
            fail(f"{name}: truth depth encoding {depth.encoding}")
        z = struct.unpack_from("<f", bytes(depth.data), u * depth.step + 4 * v)[0]
        _, _, mm = read_png(render / f"{name}_truth_depth_mm.png")
        want_mm = mm[u][v]
        got_mm = 0 if not math.isfinite(z) else min(max(round(z * 1000), 1), 65535)
        if got_mm != want_mm:
            fail(f"{name}: truth depth ({u},{v}) {z} m != PNG {want_mm} mm")

    # LIDARs: fields, and the first point placed in the world by /tf_static equals the PLY's.
    for l in sensors.get("lidars", []):
        name = l["name"]
        schema, cloud = messages[f"/{name}/points"]
        if schema != "sensor_msgs/msg/PointCloud2":
            fail(f"/{name}/points is {schema}")
        names = [f.name for f in cloud.fields]
        if names[:5] != ["x", "y", "z", "intensity", "echo"]:
            fail(f"{name}: fields {names}")
        off = {f.name: f.offset for f in cloud.fields}
        data = bytes(cloud.data)
        if cloud.width * cloud.height * cloud.point_step != len(data):
            fail(f"{name}: {cloud.width} x {cloud.height} points of {cloud.point_step} bytes != {len(data)}")
        p = [struct.unpack_from("<f", data, off[a])[0] for a in "xyz"]
        intensity = struct.unpack_from("<f", data, off["intensity"])[0]
        t = tfs[name].transform
        q = (t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w)
        r = quat_rotate(q, p)
        world = (r[0] + t.translation.x, r[1] + t.translation.y, r[2] + t.translation.z)
        ply = ply_first_vertex(render / f"{name}_lidar.ply")
        if max(abs(world[i] - ply["xyz"[i]]) for i in range(3)) > 1e-4 or abs(intensity - ply["intensity"]) > 1e-3:
            fail(f"{name}: first point {world} (intensity {intensity}) != PLY {ply}")
        print(f"check_mcap: {name}: {cloud.width} points, first at {tuple(round(x, 4) for x in world)} m")
    print(f"check_mcap: ok: {sum(counts.values())} messages on {len(counts)} topics decoded")


main()
